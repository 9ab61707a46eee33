"""The live graph of one foot on emulated devices: used by ``shoe-floor demo`` and
``shoe-floor bench latency`` (and tests). Every node is its own process; the device emulators
start only once every node is on the DDS graph, so no datagram is sent to a closed port.
"""

from __future__ import annotations

import socket
import time
from pathlib import Path
from types import TracebackType
from typing import Any

import yaml

from shoe_floor_ros.config import ConfigError
from shoe_floor_ros.core.friction.floors import floor_overrides
from shoe_floor_ros.resources import config_file
from shoe_floor_ros.ros.fastgraph import fused_entry
from shoe_floor_ros.ros.launcher import (
    NodeSpec,
    Supervisor,
    device_command,
    group_command,
    load_graph,
    node_command,
    wait_for_nodes,
)

PIPELINE = ("ft_driver", "psecr_reader", "pressure_estimator", "slip_predictor", "rcof_monitor")
MODELS = ("pressure_estimator", "slip_predictor")


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def cpu_s(pid: int) -> float:
    """User + system CPU seconds of a process (``/proc/<pid>/stat``)."""
    import os

    try:
        f = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK")
    except (FileNotFoundError, IndexError, ValueError):
        return float("nan")


def child_pids(pid: int) -> list[int]:
    """The live child processes of ``pid`` (``/proc/<pid>/task/*/children``)."""
    out: list[int] = []
    for children in Path(f"/proc/{pid}/task").glob("*/children"):
        try:
            out += [int(c) for c in children.read_text().split()]
        except (FileNotFoundError, ValueError):
            continue
    return sorted(set(out))


class LiveGraph:
    """Nodes of one foot (+ optional camera) from the default params, on free loopback ports."""

    def __init__(self, workdir: Path, foot: str = "left", floor: str = "soap", camera: bool = False,
                 extra_nodes: tuple[NodeSpec, ...] = (), base_config: Path | None = None,
                 single_process: bool = False, group_models: bool = False,
                 camera_nice: int = 0, fused: bool = False,
                 camera_cpus: tuple[int, ...] = (), camera_decimation: int = 1,
                 chain_params: dict[str, Any] | None = None,
                 remaps: tuple[str, ...] = ()) -> None:
        self.workdir = workdir
        self.foot = foot
        self.ft_port, self.psecr_port = free_udp_port(), free_udp_port()
        # the entries added below come after the file's wildcard ones: they win (rcl, node_params)
        params: dict[str, Any] = yaml.safe_load((base_config or config_file("graph.yaml")).read_text())
        params.pop("/shoe_floor_graph", None)
        if fused:  # the fused alert chain (config/graph_fast.yaml), from the same base entries
            params[f"/{foot}/alert_chain"] = {"ros__parameters": fused_entry(params, foot)}

        def entry(fqn: str) -> dict[str, Any]:
            return params.setdefault(fqn, {}).setdefault("ros__parameters", {})

        entry(f"/{foot}/ft_driver").update(listen_port=self.ft_port, foot=foot)
        entry(f"/{foot}/psecr_reader").update(listen_port=self.psecr_port, foot=foot)
        for fqn, values in floor_overrides(floor, (foot,)).items():
            entry(fqn).update(values)
        if fused:
            chain = entry(f"/{foot}/alert_chain")
            chain["ft"]["listen_port"], chain["psecr"]["listen_port"] = self.ft_port, self.psecr_port
            over = floor_overrides(floor, (foot,))
            chain["chain"]["slip"].update(over.get(f"/{foot}/slip_predictor", {}))
            chain["chain"]["rcof"].update(over.get(f"/{foot}/rcof_monitor", {}))
            chain.update(chain_params or {})     # e.g. model_process (nodes/alert_chain.py)
            self.nodes = [NodeSpec("alert_chain", f"/{foot}", "alert_chain")]
        else:
            # group_models: the foot's pressure estimator and slip predictor share one process
            self.nodes = [NodeSpec(t, f"/{foot}", t,
                                   f"{foot}_models" if group_models and t in MODELS else "")
                          for t in PIPELINE]
        if camera:
            entry("/camera_source").update(source="synthetic:56", rate_hz=112.0, loop=True)
            entry(f"/{foot}/contour_extractor").update(frame_decimation=camera_decimation)
            self.nodes += [NodeSpec("camera_source", "/", "camera_source"),
                           NodeSpec("contour_extractor", f"/{foot}", "contour_extractor")]
        self.nodes += list(extra_nodes)
        self.single_process = single_process
        # camera_nice: the camera pipeline in the background (launcher ``background_nodes``)
        self.niceness = ({n.fqn: camera_nice for n in self.nodes
                          if n.node_type in ("camera_source", "contour_extractor")}
                         if camera and camera_nice else {})
        graph: dict[str, Any] = {"nodes": [f"{n.node_type}:{n.fqn}" + (f"@{n.group}" if n.group else "")
                                           for n in self.nodes]}
        self.camera_cpus = tuple(camera_cpus) if camera else ()
        if self.niceness:
            graph.update(background_nodes=sorted(self.niceness), background_nice=camera_nice)
        if self.camera_cpus:
            graph.update(background_cpus=list(self.camera_cpus))
        if remaps:      # "<fqn> <from>:=<to>" (launcher ``remaps``)
            graph.update(remaps=list(remaps))
        params["/shoe_floor_graph"] = {"ros__parameters": graph}
        self.params_file = workdir / "params.yaml"
        self.params_file.write_text(yaml.safe_dump(params, sort_keys=False))
        # as the launcher reads the graph entry's remaps (validated there; per process)
        self.remaps = load_graph(self.params_file).remaps if remaps else {}
        if self.remaps and single_process:
            raise ConfigError(f"{self.params_file}: remaps need a process per node, not "
                              "single_process")
        self.sup = Supervisor()
        self.procs: dict[str, Any] = {}
        self.devices: list[Any] = []

    def start(self, timeout_s: float = 60.0) -> None:
        if self.single_process:  # every node on one SingleThreadedExecutor (no DDS hop between them)
            self.procs["all nodes"] = self.sup.start(
                "all nodes", group_command(self.params_file), log=self.workdir / "all_nodes.log")
        groups = [] if self.single_process else sorted({n.group for n in self.nodes if n.group})
        for g in groups:
            self.procs[g] = self.sup.start(f"group {g}", group_command(self.params_file, g),
                                           log=self.workdir / f"{g}.log")
        for n in [] if self.single_process else [n for n in self.nodes if not n.group]:
            camera = n.node_type in ("camera_source", "contour_extractor")
            cmd = node_command(n, self.params_file, self.remaps.get(n.fqn, ()))
            self.procs[n.fqn] = self.sup.start(f"node {n.fqn}", cmd,
                                               log=self.workdir / f"{n.name}.log",
                                               nice=self.niceness.get(n.fqn, 0),
                                               cpus=self.camera_cpus if camera else ())
        if not wait_for_nodes([n.fqn for n in self.nodes], timeout_s, self.sup):
            raise RuntimeError(f"graph did not come up in {timeout_s} s; logs in {self.workdir}")
        self.check_alive()

    def stream(self, source: str, rate_hz: float, duration_s: float) -> None:
        """Start the F/T (shoe protocol) and PSECR emulators on ``source`` (e.g. ``bag:PATH``)."""
        common = ("--source", source, "--rate-hz", str(rate_hz), "--duration-s", str(duration_s),
                  "--params-file", str(self.params_file), "--foot", self.foot)
        self.devices = [
            self.sup.start("ft emulator", device_command(
                ("emulate", "ft", "--protocol", "shoe", "--dest-port", str(self.ft_port), *common)),
                log=self.workdir / "emu_ft.log"),
            self.sup.start("psecr emulator", device_command(
                ("emulate", "psecr", "--dest-port", str(self.psecr_port), *common)),
                log=self.workdir / "emu_psecr.log")]

    def replay(self, source: str, rate_hz: float, duration_s: float, spin_once: Any,
               last_ns: Any, quiet_s: float = 1.2) -> None:
        """:meth:`stream` ``source``, spin (``spin_once``) until the emulators are done, then
        until nothing has arrived for ``quiet_s`` (``last_ns``: the newest arrival, :func:`wait_quiet`)."""
        self.stream(source, rate_hz, duration_s)
        while self.streaming():
            spin_once()
        wait_quiet(spin_once, last_ns, quiet_s)

    def streaming(self) -> bool:
        return any(d.poll() is None for d in self.devices)

    def triggers_sent(self) -> int:
        log = (self.workdir / "emu_ft.log").read_text()
        return int(log.split("done: ")[1].split()[0]) if "done: " in log else 0

    def check_alive(self) -> None:
        dead = {k: p.returncode for k, p in self.procs.items() if p.poll() is not None}
        if dead:
            names = ", ".join(f"{k} (exit {rc}, log {self.workdir / (k.rsplit('/', 1)[1] + '.log')})"
                              for k, rc in dead.items())
            raise RuntimeError(f"nodes died: {names}")

    def cpu(self) -> dict[str, float]:
        """CPU seconds per node process, and of the processes a node started itself (the alert
        chain's model process) as ``<node> children``."""
        out: dict[str, float] = {}
        for k, p in self.procs.items():
            out[k] = cpu_s(p.pid)
            children = child_pids(p.pid)
            if children:
                out[f"{k} children"] = sum(cpu_s(c) for c in children)
        return out

    def stop(self) -> None:
        self.sup.stop()

    def __enter__(self) -> LiveGraph:
        self.start()
        return self

    def __exit__(self, et: type[BaseException] | None, ev: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.stop()


def wait_quiet(spin_once: Any, last_ns: Any, quiet_s: float = 0.5, timeout_s: float = 10.0) -> None:
    """Spin until nothing has arrived for ``quiet_s`` (messages in flight are drained)."""
    deadline = time.monotonic() + timeout_s
    while time.time_ns() - last_ns() < quiet_s * 1e9 and time.monotonic() < deadline:
        spin_once()
