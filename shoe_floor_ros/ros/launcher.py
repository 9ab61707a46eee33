"""``shoe-floor graph``: start the whole graph from one ROS 2 params file (no ros2 launch wheel).

The params file holds, besides each node's ``ros__parameters``, a pseudo-node entry
``/shoe_floor_graph`` that lists what to start::

    /shoe_floor_graph:
      ros__parameters:
        nodes: ["ft_driver:/left/ft_driver", "rcof_monitor:/left/rcof_monitor"]
        devices: ["emulate ft --protocol shoe --port 50100"]   # shoe-floor subcommands, optional
        background_nodes: ["/left/contour_extractor"]         # optional: run these niced
        background_nice: 10                                   # their nice increment (1..19)
        background_cpus: [0]                                  # optional: and pinned to these CPUs
        remaps: ["/left/rcof_monitor rcof/state:=/exo/left/rcof"]  # optional: "<fqn> <from>:=<to>"

``nodes`` entries are ``<type>:<fully qualified name>[@<group>]``; ``<type>`` is a module of
:mod:`shoe_floor_ros.nodes` exposing ``NODE_CLASS`` and ``main``. Nodes that name the same
``@group`` share one process and one SingleThreadedExecutor (like a component container: a
message between them needs no cross-process wake-up), e.g. a foot's pressure estimator and slip
predictor. By default each node runs in its
own process (``--ros-args -r __node:=… -r __ns:=… --params-file FILE``); ``--single-process`` runs
them all on one SingleThreadedExecutor (the stock MultiThreadedExecutor of rclpy 7.1 starves).
Ctrl-C (SIGINT) or SIGTERM stops every child; children die with the launcher (PR_SET_PDEATHSIG);
a node that exits on its own stops the graph with a clear message and a non-zero exit code; a
device that ends with code 0 has streamed all it had, and when every device has, the graph stops.
``background_nodes`` start with ``background_nice`` (the kernel then prefers the alert chain when
the cores are short, e.g. the 112 fps camera pipeline on 2 cores; ``shoe-floor bench latency
--camera-nice``); a group is niced only if all its members are. ``background_cpus`` also pins
those processes to the listed CPUs (e.g. the camera on CPU 0, the fused ``alert_chain``'s reader
thread on CPU 1 by its ``rt_cpus``: config/graph_fast_camera.yaml). ``remaps`` remap a node's
topics (``-r <from>:=<to>`` on its command line; relative names resolve in its namespace) for a
node in a process of its own (not in a ``@group`` nor with ``--single-process``: rules are per
process); the fused ``alert_chain`` hands its rules on to its model process.
"""

from __future__ import annotations

import ctypes
import importlib
import os
import shlex
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from shoe_floor_ros.config import ConfigError, load_params_file
from shoe_floor_ros.ros.remaps import NAME_RULES, split_rule

GRAPH_KEY = "/shoe_floor_graph"
_PR_SET_PDEATHSIG = 1


@dataclass(frozen=True)
class NodeSpec:
    node_type: str
    namespace: str
    name: str
    group: str = ""

    @property
    def fqn(self) -> str:
        return f"{self.namespace.rstrip('/')}/{self.name}"


@dataclass(frozen=True)
class GraphSpec:
    params_file: Path
    nodes: tuple[NodeSpec, ...]
    devices: tuple[tuple[str, ...], ...]
    niceness: dict[str, int] = field(default_factory=dict)   # fqn -> nice increment
    background_cpus: tuple[int, ...] = ()                    # CPUs of the background processes
    #: fqn -> the node's ROS remap rules (``from:=to``), from the graph entry's ``remaps``
    remaps: dict[str, tuple[str, ...]] = field(default_factory=dict)

    def nice_of(self, fqns: list[str]) -> int:
        """Nice increment of a process running ``fqns``: 0 unless every one is in the background."""
        return min((self.niceness.get(f, 0) for f in fqns), default=0)


def parse_node(entry: str, source: Path) -> NodeSpec:
    entry, _, group = entry.partition("@")
    try:
        node_type, fqn = entry.split(":", 1)
    except ValueError:
        raise ConfigError(f"{source}: node entry {entry!r} is not '<type>:/<ns>/<name>'") from None
    fqn = fqn if fqn.startswith("/") else "/" + fqn
    ns, _, name = fqn.rpartition("/")
    if not name:
        raise ConfigError(f"{source}: node entry {entry!r} has an empty node name")
    try:
        mod = importlib.import_module(f"shoe_floor_ros.nodes.{node_type}")
    except ImportError as exc:
        raise ConfigError(f"{source}: unknown node type {node_type!r} ({exc})") from None
    if not hasattr(mod, "NODE_CLASS"):
        raise ConfigError(f"{source}: shoe_floor_ros.nodes.{node_type} has no NODE_CLASS")
    return NodeSpec(node_type, ns or "/", name, group)


def load_graph(path: str | Path) -> GraphSpec:
    path = Path(path)
    params = load_params_file(path)
    graph = params.get(GRAPH_KEY)
    if graph is None:
        raise ConfigError(f"{path}: no '{GRAPH_KEY}' entry listing the nodes to start")
    nodes = graph.get("nodes") or []
    if not isinstance(nodes, list) or not all(isinstance(n, str) for n in nodes):
        raise ConfigError(f"{path}: {GRAPH_KEY}.nodes must be a list of '<type>:<fqn>' strings")
    devices = graph.get("devices") or []
    if not isinstance(devices, list) or not all(isinstance(d, str) for d in devices):
        raise ConfigError(f"{path}: {GRAPH_KEY}.devices must be a list of command strings")
    specs = tuple(parse_node(n, path) for n in nodes)
    fqns = [s.fqn for s in specs]
    dup = {f for f in fqns if fqns.count(f) > 1}
    if dup:
        raise ConfigError(f"{path}: node names used twice: {sorted(dup)}")
    return GraphSpec(path, specs, tuple(tuple(shlex.split(d)) for d in devices),
                     parse_niceness(graph, fqns, path), parse_cpus(graph, path),
                     parse_remaps(graph, specs, path))


def parse_remaps(graph: dict, specs: tuple[NodeSpec, ...], path: Path) -> dict[str, tuple[str, ...]]:
    """``remaps``: entries ``"<fqn> <from>:=<to>"`` (a node's topic remapped, as ``--ros-args -r``
    would; e.g. ``"/left/alert_chain slip/alerts:=/exo/left/slip_alerts"``) -> {fqn: rules}.
    Only for a node in a process of its own: remap rules are per process."""
    entries = graph.get("remaps") or []
    if not isinstance(entries, list) or not all(isinstance(e, str) for e in entries):
        raise ConfigError(f"{path}: {GRAPH_KEY}.remaps must be a list of '<fqn> <from>:=<to>' strings")
    by_fqn = {s.fqn: s for s in specs}
    out: dict[str, list[str]] = {}
    for e in entries:
        parts = e.split(maxsplit=1)
        fqn, rule = (parts[0], parts[1].strip()) if len(parts) == 2 else (e.strip(), "")
        _node, lhs, rhs = split_rule(rule)
        if not lhs or not rhs or ":=" in rhs or any(c.isspace() for c in rule):
            raise ConfigError(f"{path}: {GRAPH_KEY}.remaps entry {e!r} is not '<fqn> <from>:=<to>'")
        if lhs in NAME_RULES:
            raise ConfigError(f"{path}: {GRAPH_KEY}.remaps entry {e!r}: the node's name and "
                              "namespace come from 'nodes'")
        spec = by_fqn.get(fqn)
        if spec is None:
            raise ConfigError(f"{path}: {GRAPH_KEY}.remaps entry {e!r} names a node not in 'nodes'")
        if spec.group:
            raise ConfigError(f"{path}: {GRAPH_KEY}.remaps entry {e!r}: {fqn} shares process "
                              f"group {spec.group!r}, and remap rules apply to a whole process")
        out.setdefault(fqn, []).append(rule)
    return {k: tuple(v) for k, v in out.items()}


def parse_cpus(graph: dict, path: Path) -> tuple[int, ...]:
    """``background_cpus``: CPUs the background nodes are pinned to (the camera
    pipeline off the alert chain's core); CPUs this machine lacks are dropped with a warning."""
    cpus = graph.get("background_cpus") or []
    if not isinstance(cpus, list) or not all(isinstance(c, int) and not isinstance(c, bool)
                                             and c >= 0 for c in cpus):
        raise ConfigError(f"{path}: {GRAPH_KEY}.background_cpus must be a list of CPU numbers >= 0")
    avail = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else set(cpus)
    use = tuple(c for c in cpus if c in avail)
    if len(use) < len(cpus):
        print(f"[graph] warning: background_cpus {cpus}: only {list(use)} available here"
              + ("" if use else "; background nodes not pinned"), file=sys.stderr, flush=True)
    return use


def parse_niceness(graph: dict, fqns: list[str], path: Path) -> dict[str, int]:
    """``background_nodes`` / ``background_nice`` of the graph entry -> {fqn: nice}."""
    names = graph.get("background_nodes") or []
    nice = graph.get("background_nice", 10)
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise ConfigError(f"{path}: {GRAPH_KEY}.background_nodes must be a list of node names")
    unknown = sorted(set(names) - set(fqns))
    if unknown:
        raise ConfigError(f"{path}: {GRAPH_KEY}.background_nodes names nodes not in 'nodes': {unknown}")
    if isinstance(nice, bool) or not isinstance(nice, int) or not 1 <= nice <= 19:
        raise ConfigError(f"{path}: {GRAPH_KEY}.background_nice must be an integer 1..19, got {nice!r}")
    return dict.fromkeys(names, nice)


def _die_with_parent() -> None:
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
    except OSError:
        pass


def _child_setup(nice: int, cpus: tuple[int, ...] = ()) -> Callable[[], None]:
    def setup() -> None:
        _die_with_parent()
        if nice:
            os.nice(nice)
        if cpus:
            os.sched_setaffinity(0, cpus)
    return setup


def node_command(spec: NodeSpec, params_file: Path, remaps: tuple[str, ...] = ()) -> list[str]:
    return [sys.executable, "-m", f"shoe_floor_ros.nodes.{spec.node_type}", "--ros-args",
            "-r", f"__node:={spec.name}", "-r", f"__ns:={spec.namespace}",
            *(a for rule in remaps for a in ("-r", rule)), "--params-file", str(params_file)]


def device_command(argv: tuple[str, ...]) -> list[str]:
    return [sys.executable, "-m", "shoe_floor_ros.cli.main", *argv]


class Supervisor:
    """Start child processes, watch them, stop them all."""

    def __init__(self) -> None:
        self.children: list[tuple[str, subprocess.Popen]] = []  # type: ignore[type-arg]

    def start(self, label: str, cmd: list[str], log: Path | None = None,
              env: dict[str, str] | None = None, nice: int = 0,
              cpus: tuple[int, ...] = ()) -> subprocess.Popen:  # type: ignore[type-arg]
        """Start ``cmd`` (niced by ``nice``, pinned to ``cpus`` if given); its output goes to
        ``log`` (a file) when given, else to ours."""
        out = None if log is None else log.open("w")
        proc = subprocess.Popen(cmd, preexec_fn=_child_setup(nice, cpus), stdout=out,  # noqa: PLW1509
                                stderr=subprocess.STDOUT if out else None,
                                env=None if env is None else {**os.environ, **env})
        self.children.append((label, proc))
        print(f"[graph] started {label} (pid {proc.pid}{f', nice +{nice}' if nice else ''}"
              f"{f', cpus {list(cpus)}' if cpus else ''})", flush=True)
        return proc

    def first_exited(self, ignore: set[str] = frozenset()) -> tuple[str, int] | None:  # type: ignore[assignment]
        for label, proc in self.children:
            if label in ignore:
                continue
            rc = proc.poll()
            if rc is not None:
                return label, rc
        return None

    def stop(self, timeout_s: float = 5.0) -> None:
        for _, proc in self.children:
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
        deadline = time.monotonic() + timeout_s
        for _, proc in self.children:
            try:
                proc.wait(max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()


def start_nodes(sup: Supervisor, spec: GraphSpec, params_file: Path, single_process: bool) -> None:
    """One process per node, one per ``@group``, or (``single_process``) one for all."""
    if single_process:
        if spec.remaps:
            raise ConfigError(f"{spec.params_file}: {GRAPH_KEY}.remaps needs a process per node "
                              f"(remapped: {sorted(spec.remaps)}); not with --single-process")
        sup.start("all nodes (single process)", group_command(params_file))
        return
    started: set[str] = set()
    for node in spec.nodes:
        if not node.group:
            nice = spec.nice_of([node.fqn])
            sup.start(f"node {node.fqn} ({node.node_type})",
                      node_command(node, params_file, spec.remaps.get(node.fqn, ())),
                      nice=nice, cpus=spec.background_cpus if nice else ())
        elif node.group not in started:
            started.add(node.group)
            members = [n.fqn for n in spec.nodes if n.group == node.group]
            nice = spec.nice_of(members)
            sup.start(f"group {node.group} ({', '.join(members)})",
                      group_command(params_file, node.group), nice=nice,
                      cpus=spec.background_cpus if nice else ())


def group_command(params_file: Path, group: str | None = None) -> list[str]:
    return [sys.executable, "-m", "shoe_floor_ros.ros.single_process", str(params_file),
            *([group] if group else [])]


def wait_for_nodes(fqns: list[str], timeout_s: float, sup: Supervisor | None = None) -> bool:
    """Wait until every node in ``fqns`` is discovered on the DDS graph (or a child has died)."""
    import rclpy
    from rclpy.context import Context

    ctx = Context()
    rclpy.init(args=[], context=ctx)
    try:
        probe = rclpy.create_node("shoe_floor_graph_probe", context=ctx,
                                  enable_rosout=False, start_parameter_services=False)
        deadline = time.monotonic() + timeout_s
        want = set(fqns)
        while time.monotonic() < deadline:
            seen = {f"{ns.rstrip('/')}/{n}" for n, ns in probe.get_node_names_and_namespaces()}
            if want <= seen:
                return True
            if sup is not None and sup.first_exited() is not None:
                return True  # the main loop reports the dead child
            time.sleep(0.02)
        return False
    finally:
        rclpy.try_shutdown(context=ctx)


def run_graph(path: str | Path, single_process: bool = False, duration_s: float | None = None) -> int:
    """Start the graph of ``path``; return 0 on a requested stop, non-zero if a child died."""
    spec = load_graph(path)
    params_file = spec.params_file.resolve()
    sup = Supervisor()
    stop_requested = False

    def _request_stop(*_: object) -> None:
        nonlocal stop_requested
        stop_requested = True

    signal.signal(signal.SIGINT, _request_stop)
    signal.signal(signal.SIGTERM, _request_stop)
    try:
        start_nodes(sup, spec, params_file, single_process)
        if spec.devices:
            # devices stream at once: start them when every node is on the graph
            if spec.nodes and not wait_for_nodes([n.fqn for n in spec.nodes], 30.0, sup):
                print("[graph] ERROR: nodes did not appear on the graph within 30 s",
                      file=sys.stderr, flush=True)
                return 1
            for argv in spec.devices:
                sup.start(f"device '{' '.join(argv)}'", device_command(argv))
        t_end = None if duration_s is None else time.monotonic() + duration_s
        devices = {label for label, _ in sup.children if label.startswith("device")}
        finished: set[str] = set()
        while not stop_requested:
            exited = sup.first_exited(ignore=finished)
            if exited is not None:
                label, rc = exited
                if label in devices and rc == 0:
                    # a device that has streamed its whole recording ends the run when all have
                    print(f"[graph] {label} finished", flush=True)
                    finished.add(label)
                    if finished == devices:
                        print("[graph] all devices finished", flush=True)
                        break
                    continue
                print(f"[graph] ERROR: {label} exited with code {rc}; stopping the graph",
                      file=sys.stderr, flush=True)
                return rc or 1
            if t_end is not None and time.monotonic() >= t_end:
                break
            time.sleep(0.05)
        print("[graph] stopping", flush=True)
        return 0
    finally:
        sup.stop()


def spin_all(path: str | Path, group: str | None = None) -> int:
    """Every node of the graph (or of one ``@group``) on one SingleThreadedExecutor."""
    from functools import partial

    from shoe_floor_ros.ros.runner import spin_nodes

    spec = load_graph(path)
    factories = [
        partial(importlib.import_module(f"shoe_floor_ros.nodes.{n.node_type}").NODE_CLASS,
                node_name=n.name, namespace=n.namespace)
        for n in spec.nodes if group is None or n.group == group
    ]
    return spin_nodes(factories, ["--ros-args", "--params-file", str(Path(path).resolve())])


if __name__ == "__main__":  # pragma: no cover
    os.environ.setdefault("PYTHONUNBUFFERED", "1")
    sys.exit(run_graph(sys.argv[1]))
