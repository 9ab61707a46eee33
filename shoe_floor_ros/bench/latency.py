"""``shoe-floor bench latency``: the whole graph live on this machine.

Emulators stream the delayed-slip bag over UDP (shoe protocol, both F/T sensors, and PSECR) into
the fused ``alert_chain`` (``--graph fast``, the default; docs/latency.md) or into ft_driver,
psecr_reader -> pressure_estimator -> slip_predictor, rcof_monitor, one process per node
(``--graph nodes``); with the camera on, camera_source publishes 1024x1024 mono8 frames at 112 fps
to contour_extractor at the same time (niced, pinned to ``--camera-cpus``). A probe subscriber in
this process records receive times. Protocol: configurations 100 Hz, 100 Hz + camera
and 1 kHz, each ``--runs`` 5 runs of ``--duration-s`` 20 s; every figure is the median over the
runs of each run's percentile. The fused chain runs at 100 Hz with the models inline in the
reader thread (``graph_fast.yaml`` as shipped), at 1 kHz with ``model_process`` on (the models in
a process of their own, as a lab sets it in the graph file for a 1 kHz stream): ``--model-process
auto``; ``on`` / ``off`` force one way for an A/B. The model process's stages are reported as
``alert_chain_models``.

Latencies (host clock, docs/topics.md "Clocks"):

- **alert** = ``SlipAlert.header.stamp`` (publish time) - ``decision_stamp`` (the stamp of the
  sample whose arrival made the alert). A sample stamp is the device time mapped onto the host
  clock by the driver's offset estimate, which on loopback equals the datagram's scheduled send
  time plus the minimum one-way delay; an emulator running late makes the figure larger, never
  smaller. "since first evidence" uses ``trigger_stamp`` instead (adds the debounce).
- **arrival** variants start at the kernel receive time of the sample's *last* datagram (its
  PSECR frame or the F/T pair of the same trigger, whichever came later; ``receive_stamp``):
  the graph's own share, without the sender's scheduling. A fused-detector alert
  (``SOURCE_FUSED``, decided on the total wrench alone) starts at its F/T pair's arrival.
- **per-stage breakdown**: what the nodes report on ``/diagnostics`` (``stage_*``,
  core/latency.StageStats; docs/latency.md lists the stages), in path order; the fused chain's
  ``arrival_to_*`` stages are the same arrival-based figures measured in-process, per sample.
- **platform idle**: a child process that only sleeps on a 1 ms grid, run alone for ``--idle-s``
  before and after each run (and once under SCHED_FIFO); **platform loaded**: the same beside the
  graph. Every figure is also given as a ratio to the idle p99 of the same runs.
- **alert path** = receive time of ``friction/field`` at the probe - its stamp / last arrival:
  every modelled sample (the alerts are decided in the same call), so the percentiles rest on
  thousands of samples, not on the few alerts a step produces.
- **rcof** = receive time of ``rcof/state`` at the probe - its stamp (100 Hz); at 1 kHz
  ``rcof_p99_ms_1khz`` is the fused chain's in-process arrival -> RCOF state published (the
  separate graph: rcof_monitor's publish - stamp).
- **loss** = 1 - rcof states published / triggers the emulator sent (every trigger is one total
  wrench, hence one RCOF state); the median over the runs, to 7 decimals (one trigger of a 20 s
  run at 1 kHz is 5e-5), beside each run's loss and count of triggers lost (``loss_runs_*``,
  ``lost_triggers_runs_*``).
- **camera frames processed** = contour_extractor's frames / the frames due: (frames + frames
  missed by stamp + frames skipped by the explicit ``--camera-decimation`` N + frames skipped as
  stale, ``max_frame_lag_s``) / N, i.e. of the nominal 112 fps; beside it the rate the camera
  node itself published at (``camera_rate_hz``: the emulated camera falls behind its 112 fps
  when its core is short; a hardware camera does not).
- **CPU per node** = user+system time of each process over the run / wall time (100 % = one core).

Last stdout line: JSON with ``alert_arrival_p50_ms_100hz``, ``alert_arrival_p99_ms_100hz``,
``alert_arrival_p99_ms_100hz_camera``, ``camera_frames_processed``, ``loss_1khz``,
``rcof_p99_ms_1khz``, ``platform_idle_p99_ms``, and per configuration every figure, its ratio to
the idle platform and the per-stage breakdown.
"""

from __future__ import annotations

import argparse
import bisect
import json
import os
import random
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from shoe_floor_ros.core.friction.alerts import SOURCE_FUSED, SOURCE_MODEL
from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.resources import bags_dir
from shoe_floor_ros.ros.fastgraph import MODEL_RATE_HZ
from shoe_floor_ros.ros.livegraph import LiveGraph, wait_quiet

DEFAULT_BAG = "delayed_slip_soap"   # in the installed bags/


def pct(a: list[float], q: float) -> float:
    return float(np.percentile(a, q)) if a else float("nan")


ROWS = (("alert", "alert published, sample"), ("alert_arrival", "alert published, arrival"),
        ("alert_since_trigger", "alert, since first evidence"),
        ("alert_path", "alert path, sample"), ("alert_path_arrival", "alert path, arrival"),
        ("rcof", "rcof received, sample"), ("rcof_arrival", "rcof received, arrival"))


# contour_extractor's /diagnostics
CAMERA_COUNTERS = ("frames", "missing_frames_by_stamp", "decimated_frames",
                   "stale_frames_skipped")


def _camera_counts(diags: list[tuple[int, dict[str, dict[str, float]]]]) -> dict[str, float]:
    """The contour extractor's :data:`CAMERA_COUNTERS` while the probe listened (their change
    between its first and last report; empty without the camera)."""
    series = [(t, v) for t, d in diags for name, v in d.items()
              if "contour_extractor" in name and all(k in v for k in CAMERA_COUNTERS)]
    if len(series) < 2:
        return {}
    (ta, a), (tb, b) = series[0], series[-1]
    cam = [(t, v["published"]) for t, d in diags for name, v in d.items()
           if "camera_source" in name and "published" in v]
    out = {**{k: b[k] - a[k] for k in CAMERA_COUNTERS},
           "frame_decimation": max(b.get("frame_decimation", 1.0), 1.0)}
    if len(cam) >= 2 and cam[-1][0] > cam[0][0] and tb > ta:
        # the camera's own rate (the emulated camera falls behind its 112 fps when its core is
        # short; a hardware camera does not); a share of its frames would need the two nodes'
        # counters over the same window, which their reports are not
        out["camera_published"] = cam[-1][1] - cam[0][1]
        out["camera_rate_hz"] = out["camera_published"] / ((cam[-1][0] - cam[0][0]) / 1e9)
    return out


def _camera_missed(counts: dict[str, float]) -> float:
    """Share of the camera frames due for processing (after the explicit ``frame_decimation``)
    that the contour extractor did not process (nan without the camera)."""
    if not counts:
        return float("nan")
    due = sum(counts[k] for k in CAMERA_COUNTERS) / counts["frame_decimation"]
    return 1.0 - counts["frames"] / due if due > 0 else float("nan")


def _latency_values(m: Any) -> dict[str, dict[str, float]]:
    """Latency key/values the nodes report on /diagnostics (core/latency.py)."""
    out = {}
    for st in m.status:
        vals = {kv.key: float(kv.value) for kv in st.values
                if "latency" in kv.key or kv.key.startswith(("stage_", "model_inputs_"))
                or kv.key in CAMERA_COUNTERS or kv.key == "frame_decimation"
                or (kv.key == "published" and "camera_source" in st.name)}
        if vals:
            out[st.name] = vals
    return out


def _stamp(m: Any) -> int:
    return stamp_to_ns(m.header.stamp)


def idle_probe(seconds: float, fifo: int = 0) -> dict[str, Any]:
    """The platform with no graph running: the pacing probe alone (``fifo`` > 0: under
    SCHED_FIFO, the floor of the fused chain's reader thread)."""
    out = subprocess.run([sys.executable, "-m", "shoe_floor_ros.bench._pacing_probe", str(seconds),
                          "1000", str(fifo)], capture_output=True, text=True, timeout=seconds + 60)
    return dict(json.loads(out.stdout.strip().splitlines()[-1]))


def run_once(rate_hz: float, duration_s: float, camera: bool, bag: Path,
             foot: str = "left", single_process: bool = False,
             group_models: bool = False, camera_nice: int = 0, fused: bool = False,
             camera_cpus: tuple[int, ...] = (), idle_s: float = 3.0,
             camera_decimation: int = 1, model_process: bool = False) -> dict[str, Any]:
    idle_before = idle_probe(idle_s)
    idle_fifo = idle_probe(idle_s, fifo=20)
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from shoe_floor_ros.ros.probe import Probe

    rclpy.init(args=[])
    p = f"/{foot}/"
    topics: dict[str, Callable[[Any], Any]] = {
        p + "slip/alerts": lambda m: (_stamp(m), stamp_to_ns(m.decision_stamp), m.source,
                                      stamp_to_ns(m.trigger_stamp)),
        "/diagnostics": _latency_values,
    }
    if rate_hz <= 200:  # at 1 kHz a Python subscriber of every stream would be the bottleneck
        topics.update({
            p + "rcof/state": _stamp,
            p + "friction/field": _stamp,
            p + "psecr/readings": lambda m: (_stamp(m), stamp_to_ns(m.receive_stamp)),
            p + "ft/forefoot/sample": lambda m: (_stamp(m), stamp_to_ns(m.receive_stamp), m.sequence),
            p + "ft/hindfoot/sample": lambda m: (_stamp(m), stamp_to_ns(m.receive_stamp), m.sequence),
        })
    probe = Probe(topics)
    ex = SingleThreadedExecutor()
    ex.add_node(probe)
    try:
        with tempfile.TemporaryDirectory() as tmp, LiveGraph(Path(tmp), foot, "soap", camera,
                                                           single_process=single_process,
                                                           group_models=group_models,
                                                           camera_nice=camera_nice, fused=fused,
                                                           camera_cpus=camera_cpus,
                                                           camera_decimation=camera_decimation,
                                                           chain_params={"model_process": model_process}
                                                           if fused else None) as g:
            deadline = time.monotonic() + 30
            while not probe.matched() and time.monotonic() < deadline:
                ex.spin_once(timeout_sec=0.02)
            baseline = subprocess.Popen(
                [sys.executable, "-m", "shoe_floor_ros.bench._pacing_probe", str(duration_s), "1000"],
                stdout=subprocess.PIPE, text=True)
            cpu0 = g.cpu()
            t0 = time.monotonic()
            g.stream(f"bag:{bag}", rate_hz, duration_s)
            while g.streaming():
                ex.spin_once(timeout_sec=0.01)
            wall = time.monotonic() - t0
            cpu1 = g.cpu()
            wait_quiet(lambda: ex.spin_once(timeout_sec=0.05), lambda: probe.last_ns)
            g.check_alive()
            triggers = g.triggers_sent()
            base = json.loads(baseline.communicate(timeout=60)[0].strip().splitlines()[-1])
    finally:
        ex.shutdown()
        probe.destroy_node()
        rclpy.try_shutdown()
    out = _figures(probe.records, p, rate_hz, camera, triggers, base,
                   {k: round(100 * (cpu1.get(k, float("nan")) - cpu0[k]) / wall, 1) for k in cpu0})
    out["platform_idle"] = [idle_before, idle_probe(idle_s)]
    out["platform_idle_fifo"] = idle_fifo
    return out


def _figures(rec: dict, p: str, rate_hz: float, camera: bool, triggers: int, base: dict,
             cpu: dict) -> dict[str, Any]:
    """Latency figures from the probe's records (see the module docstring)."""
    # datagram arrival (kernel receive time at the driver) per sample stamp
    psecr_arrival = dict(v for _, v in rec[p + "psecr/readings"])
    reported: dict[str, dict[str, float]] = {}
    for _, d in rec["/diagnostics"]:
        reported.update(d)
    fore = {seq: (st, rx) for _, (st, rx, seq) in rec[p + "ft/forefoot/sample"]}
    hind = {seq: (st, rx) for _, (st, rx, seq) in rec[p + "ft/hindfoot/sample"]}
    ft_arrival = {(fore[q][0] + hind[q][0]) // 2: max(fore[q][1], hind[q][1]) for q in fore if q in hind}

    def lat(items: list[tuple[int, int]]) -> list[float]:
        return [(a - b) / 1e6 for a, b in items]

    # a modelled sample needs its PSECR frame and both F/T datagrams: its arrival is the later
    # of the PSECR arrival and that of the F/T pair nearest in stamp (within 5 ms)
    ft_stamps = sorted(ft_arrival)

    def ft_pair_arrival(stamp: int) -> int | None:
        i = bisect.bisect_left(ft_stamps, stamp)
        near = [ft_stamps[j] for j in (i - 1, i) if 0 <= j < len(ft_stamps)
                and abs(ft_stamps[j] - stamp) <= 5_000_000]
        return ft_arrival[min(near, key=lambda s: abs(s - stamp))] if near else None

    def last_arrival(stamp: int, source: int = SOURCE_MODEL) -> int | None:
        """Arrival of the last datagram the decision needed: the F/T pair for the fused
        detector (wrench only), else the later of the PSECR frame and that pair."""
        ft = ft_pair_arrival(stamp)
        if source == SOURCE_FUSED:
            return ft
        if stamp not in psecr_arrival:
            return None
        return max(psecr_arrival[stamp], ft if ft is not None else psecr_arrival[stamp])

    alerts = rec[p + "slip/alerts"]
    friction = rec[p + "friction/field"]
    rcof = rec[p + "rcof/state"]
    out: dict[str, Any] = {
        "rate_hz": rate_hz, "camera": camera, "triggers": triggers, "alerts": len(alerts),
        "alert": lat([(pub, dec) for _, (pub, dec, _, _) in alerts]),
        "alert_since_trigger": lat([(pub, trig) for _, (pub, _, _, trig) in alerts]),
        "alert_arrival": lat([(pub, a) for _, (pub, dec, src, _) in alerts
                              if (a := last_arrival(dec, src)) is not None]),
        "alert_path": lat([(rx, st) for rx, st in friction]),
        "alert_path_arrival": lat([(rx, a) for rx, st in friction if (a := last_arrival(st)) is not None]),
        "rcof": lat([(rx, st) for rx, st in rcof]),
        "rcof_arrival": lat([(rx, ft_arrival[st]) for rx, st in rcof if st in ft_arrival]),
        "reported": reported,
        "platform": base, "cpu_percent": cpu, "camera_counts": _camera_counts(rec["/diagnostics"]),
    }
    n_rcof = max((v.get("state_latency_n", 0.0) for k, v in reported.items()
                  if k.startswith(p.strip("/") + "/") and ("rcof" in k or "alert chain" in k)),
                 default=0.0)
    out["loss"] = (1.0 - n_rcof / triggers) if triggers else float("nan")
    out["lost"] = float(triggers - n_rcof) if triggers else float("nan")
    return out


def _json_safe(v: Any) -> Any:
    """NaN (no sample of that kind) as null: the last line stays strict JSON."""
    if isinstance(v, dict):
        return {k: _json_safe(x) for k, x in v.items()}
    if isinstance(v, float) and not np.isfinite(v):
        return None
    return v


def _node(run: dict, node: str, key: str) -> float:
    """A value the first status of node ``node`` reported (nan if none)."""
    for name, vals in run["reported"].items():
        if _is_node(name, node) and key in vals:
            return vals[key]
    return float("nan")


def _first(run: dict, nodes: tuple[str, ...], key: str) -> float:
    """The value of the first of ``nodes`` that reported ``key`` (nan if none did)."""
    for node in nodes:
        v = _node(run, node, key)
        if np.isfinite(v):
            return v
    return float("nan")


def _is_node(status_name: str, node: str) -> bool:
    """``left/alert_chain: alert chain`` is a status of node ``alert_chain``."""
    return status_name.split(":", 1)[0].rsplit("/", 1)[-1] == node


# the alert path's nodes in path order (node names), per graph; alert_chain_models: the fused
# chain's model process (model_process); then the camera pipeline's, whose contour feeds the
# pressure model (with the camera: frame transport, conversion, the vision pipeline per frame)
CAMERA_NODES = ("camera_source", "contour_extractor")
PATH_NODES = {"nodes": ("psecr_reader", "ft_driver", "pressure_estimator", "slip_predictor",
                        "rcof_monitor", *CAMERA_NODES),
              "fast": ("alert_chain", "alert_chain_models", *CAMERA_NODES)}
CONFIGS = (("100hz", 100.0, False), ("100hz_camera", 100.0, True), ("1khz", 1000.0, False))


def _stages(run: dict, graph: str) -> list[tuple[str, str, float, float, float]]:
    """(node, stage, n, p50, p99) in path order from the run's last /diagnostics reports."""
    rows = []
    for node in PATH_NODES[graph]:
        for name, vals in run["reported"].items():
            if not _is_node(name, node):
                continue
            for k in vals:
                if k.startswith("stage_") and k.endswith("_p50_ms"):
                    st = k[len("stage_"):-len("_p50_ms")]
                    rows.append((node, st, vals.get(f"stage_{st}_n", 0.0), vals[k],
                                 vals.get(f"stage_{st}_p99_ms", float("nan"))))
    return rows


def _med(values: list[float]) -> float:
    v = [x for x in values if np.isfinite(x)]
    return float(np.median(v)) if v else float("nan")


def summarise(runs: list[dict], graph: str) -> dict[str, Any]:
    """Median over the runs of each run's figures (median of 5 runs)."""
    idle = [b["p99_ms"] for r in runs for b in r["platform_idle"]]
    idle50 = [b["p50_ms"] for r in runs for b in r["platform_idle"]]
    before = [r["platform_idle"][0]["p99_ms"] for r in runs]
    after = [r["platform_idle"][1]["p99_ms"] for r in runs]
    s: dict[str, Any] = {"runs": len(runs), "platform_idle_p99_ms": _med(idle),
                         "platform_idle_p50_ms": _med(idle50),
                         "platform_idle_before_p99_ms": _med(before),
                         "platform_idle_after_p99_ms": _med(after),
                         "platform_idle_fifo_p99_ms": _med([r["platform_idle_fifo"]["p99_ms"] for r in runs
                                                            if r["platform_idle_fifo"].get("fifo")]),
                         "platform_loaded_p99_ms": _med([r["platform"]["p99_ms"] for r in runs]),
                         "loss": _med([r["loss"] for r in runs]),
                         "loss_runs": [r["loss"] for r in runs],
                         "lost_runs": [r["lost"] for r in runs],
                         "alerts": _med([float(len(r["alert"])) for r in runs]),
                         "camera_frames_processed": _med([1.0 - _camera_missed(r["camera_counts"])
                                                          for r in runs]),
                         "camera_rate_hz": _med([r["camera_counts"].get("camera_rate_hz",
                                                                        float("nan"))
                                                 for r in runs]),
                         # the last run's frames: processed, missing by stamp, decimated, stale
                         "camera_counts": runs[-1]["camera_counts"],
                         "cpu_percent": runs[-1]["cpu_percent"],
                         "model_inputs_dropped": _med([_node(r, "alert_chain", "model_inputs_dropped")
                                                       for r in runs])}
    for key, _ in ROWS:
        s[key] = {q: _med([pct(r[key], q) for r in runs]) for q in (50, 99)}
        s[key]["max"] = _med([max(r[key], default=float("nan")) for r in runs])
        s[key]["n"] = sum(len(r[key]) for r in runs)
    # node-reported publish time - sample stamp (every sample; no subscriber that could fall behind)
    # (with model_process the friction field comes from the model process: first that, else the
    # reader's)
    for what, nodes in (("rcof_state", ("rcof_monitor",) if graph == "nodes" else ("alert_chain",)),
                        ("friction_field", ("slip_predictor",) if graph == "nodes"
                         else ("alert_chain_models", "alert_chain"))):
        key = what.split("_")[1]
        for q in ("p50", "p99"):
            s[f"{what}_node_{q}_ms"] = _med([_first(r, nodes, f"{key}_latency_{q}_ms") for r in runs])
    s["rcof_arrival_node_p99_ms"] = _med([_node(r, "alert_chain", "stage_arrival_to_rcof_state_p99_ms")
                                          for r in runs])
    stages: dict[tuple[str, str], list[tuple[float, float, float]]] = {}
    for r in runs:
        for node, st, n, p50, p99 in _stages(r, graph):
            stages.setdefault((node, st), []).append((n, p50, p99))
    s["stages"] = [(node, st, sum(v[0] for v in vals), _med([v[1] for v in vals]),
                    _med([v[2] for v in vals])) for (node, st), vals in stages.items()]
    return s


def _print(label: str, s: dict[str, Any]) -> None:
    idle = s["platform_idle_p99_ms"]
    print(f"\n== {label}: median of {s['runs']} run(s); x idle = figure / idle platform p99 "
          f"({idle:.2f} ms) of the same runs"
          + ("; models in a process of their own (model_process)" if s.get("model_process") else ""))
    print(f"{'what':<30} {'n':>7} {'p50':>8} {'p99':>8} {'max':>8} {'p99 x idle':>11}")
    for key, name in ROWS:
        v = s[key]
        if v["n"]:
            print(f"{name:<30} {v['n']:>7} {v[50]:>8.2f} {v[99]:>8.2f} {v['max']:>8.2f} "
                  f"{v[99] / idle:>11.1f}")
    print("per-stage breakdown of the alert path (node-reported, ms; DDS hop = take - source stamp):")
    for node, st, n, p50, p99 in s["stages"]:
        print(f"  {node + ' ' + st:<40} {n:>7.0f} {p50:>8.3f} {p99:>8.3f} {p99 / idle:>11.2f}")
    print(f"platform: idle p50 {s['platform_idle_p50_ms']:.2f} / p99 {idle:.2f} ms (before "
          f"{s['platform_idle_before_p99_ms']:.2f}, after {s['platform_idle_after_p99_ms']:.2f}); "
          f"idle under SCHED_FIFO p99 {s['platform_idle_fifo_p99_ms']:.2f}; during the graph p99 "
          f"{s['platform_loaded_p99_ms']:.2f} ms")
    lost = ", ".join("?" if not np.isfinite(x) else f"{x:.0f}" for x in s["lost_runs"])
    print(f"loss {s['loss']:.7f} (median; triggers lost per run: {lost}); alerts per run "
          f"{s['alerts']:.0f}; camera frames processed "
          f"{100 * s['camera_frames_processed']:.1f} %"
          + (f" (the camera itself at {s['camera_rate_hz']:.1f} fps; last run: "
             + ", ".join(f"{k} {v:.0f}" for k, v in s["camera_counts"].items()
                         if k not in ("frame_decimation", "camera_rate_hz")) + ")"
             if s.get("camera_counts") else "") + "; "
          + (f"model inputs dropped {s['model_inputs_dropped']:.0f}; " if s.get("model_process")
             else "") + "CPU % (last run): "
          + ", ".join(f"{k} {v}" for k, v in s["cpu_percent"].items()))


def main(argv: list[str] | None = None, prog: str = "shoe-floor bench latency") -> int:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bag", type=Path, default=None, help=f"bag (default: bags/{DEFAULT_BAG})")
    ap.add_argument("--graph", choices=("fast", "nodes"), default="fast",
                    help="fast = the fused alert_chain (config/graph_fast.yaml); nodes = one process "
                         "per node (config/graph.yaml)")
    ap.add_argument("--runs", type=int, default=5, help="runs per configuration (median reported)")
    ap.add_argument("--duration-s", type=float, default=20.0, help="seconds streamed per run")
    ap.add_argument("--idle-s", type=float, default=5.0,
                    help="seconds of the idle platform probe before and after each run")
    ap.add_argument("--configs", default="100hz,100hz_camera,1khz",
                    help="comma-separated subset of " + ",".join(c[0] for c in CONFIGS))
    ap.add_argument("--single-process", action="store_true",
                    help="--graph nodes: all nodes in one process (shoe-floor graph --single-process)")
    ap.add_argument("--group-models", action="store_true",
                    help="--graph nodes: pressure_estimator and slip_predictor in one process (@group)")
    ap.add_argument("--camera-nice", type=int, default=10, choices=range(20), metavar="0..19",
                    help="camera_source and contour_extractor niced, as config/graph_camera.yaml "
                         "runs them (launcher background_nodes; 0 = same priority as the rest)")
    ap.add_argument("--camera-cpus", default="0",
                    help="CPUs the camera pipeline is pinned to (launcher background_cpus; '' = any)")
    ap.add_argument("--camera-decimation", type=int, default=1, metavar="N",
                    help="contour_extractor frame_decimation: process 1 camera frame in N "
                         "(explicit, reported; 'camera frames processed' is then of the due ones)")
    ap.add_argument("--with-viewer", type=int, default=0, metavar="PAIRS",
                    help="comparison mode: PAIRS x (a run of the first of --configs without, then "
                         "with shoe-floor view and a client subscribed to everything); bench/_viewer.py")
    ap.add_argument("--model-process", choices=("auto", "off", "on"), default="auto",
                    help="fused graph: the pressure and friction models in a process of their own "
                         "(alert_chain model_process; nodes/alert_chain_models.py); auto (default): "
                         "on where the F/T rate exceeds the models' 100 Hz (the 1 kHz configuration)")
    args = ap.parse_args(argv)
    args.bag = args.bag or bags_dir() / DEFAULT_BAG
    # a DDS domain of its own (unless one is set): another graph on the machine must not answer
    # the probe (its alerts, its camera diagnostics)
    os.environ.setdefault("ROS_DOMAIN_ID", str(random.SystemRandom().randint(120, 200)))
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    wanted = [c for c in CONFIGS if c[0] in args.configs.split(",")]
    fused = args.graph == "fast"
    cpus = tuple(int(c) for c in args.camera_cpus.split(",") if c.strip())
    mode = {"single_process": args.single_process, "group_models": args.group_models,
            "camera_nice": args.camera_nice, "fused": fused, "camera_cpus": cpus,
            "camera_decimation": args.camera_decimation}

    def model_process(rate_hz: float) -> bool:
        """``--model-process auto``: on where the F/T stream outruns the models' rate (1 kHz)."""
        return fused and (args.model_process == "on" or (args.model_process == "auto"
                                                          and rate_hz > MODEL_RATE_HZ))

    if args.with_viewer:
        from shoe_floor_ros.bench._viewer import compare

        label, rate, camera = wanted[0]
        return compare(lambda: run_once(rate, args.duration_s, camera, args.bag,
                                        idle_s=args.idle_s, model_process=model_process(rate),
                                        **mode),
                       args.with_viewer, f"{label}, graph {args.graph}")
    results = {}
    for label, rate, camera in wanted:
        runs = [run_once(rate, args.duration_s, camera, args.bag, idle_s=args.idle_s,
                         model_process=model_process(rate), **mode)
                for _ in range(args.runs)]
        results[label] = summarise(runs, args.graph)
        results[label]["model_process"] = model_process(rate)
    print(f"machine: {os.cpu_count()} cores; ROS_DOMAIN_ID {os.environ['ROS_DOMAIN_ID']}; graph {args.graph} "
          f"({'fused alert_chain' if fused else 'one process per node'}); {args.runs} run(s) x "
          f"{args.duration_s:g} s per configuration; camera 112 fps 1024x1024 at nice "
          f"+{args.camera_nice} on cpus {list(cpus) or 'any'}, decimation 1 in {args.camera_decimation}")
    print("'sample' = from the sample's stamp (scheduled trigger time); 'arrival' = from the "
          "datagram's kernel receive time at the driver")
    for label, s in results.items():
        _print(label, s)

    def r3(x: float) -> float | None:
        return round(x, 3) if np.isfinite(x) else None

    def r_loss(x: float) -> float | None:        # one trigger of a 20 s run at 1 kHz is 5e-5
        return round(x, 7) if np.isfinite(x) else None

    out: dict[str, Any] = {"graph": args.graph, "runs": args.runs, "duration_s": args.duration_s}
    for label, s in results.items():
        idle = s["platform_idle_p99_ms"]
        out[f"platform_idle_p99_ms_{label}"] = r3(idle)
        out[f"platform_idle_fifo_p99_ms_{label}"] = r3(s["platform_idle_fifo_p99_ms"])
        out[f"platform_loaded_p99_ms_{label}"] = r3(s["platform_loaded_p99_ms"])
        for key in ("alert", "alert_arrival", "alert_path_arrival", "rcof"):
            for q in (50, 99):
                out[f"{key}_p{q}_ms_{label}"] = r3(s[key][q])
            out[f"{key}_p99_x_idle_{label}"] = r3(s[key][99] / idle)
        out[f"loss_{label}"] = r_loss(s["loss"])      # a fraction: not to 3 decimals
        out[f"loss_runs_{label}"] = [r_loss(x) for x in s["loss_runs"]]
        out[f"lost_triggers_runs_{label}"] = [x if np.isfinite(x) else None for x in s["lost_runs"]]
        out[f"alerts_{label}"] = s["alerts"]
        out[f"rcof_node_p99_ms_{label}"] = r3(s["rcof_state_node_p99_ms"])
        out[f"rcof_arrival_node_p99_ms_{label}"] = r3(s["rcof_arrival_node_p99_ms"])
        out[f"stages_{label}"] = {f"{n}.{st}": [r3(p50), r3(p99)] for n, st, _, p50, p99 in s["stages"]}
        out[f"cpu_percent_{label}"] = s["cpu_percent"]
        out[f"model_inputs_dropped_{label}"] = r3(s["model_inputs_dropped"])
        out[f"model_process_{label}"] = s["model_process"]
    a, c, k = results.get("100hz"), results.get("100hz_camera"), results.get("1khz")
    out.update({
        "alert_arrival_p50_ms_100hz": r3(a["alert_arrival"][50]) if a else None,
        "alert_arrival_p99_ms_100hz": r3(a["alert_arrival"][99]) if a else None,
        "alert_arrival_p99_ms_100hz_camera": r3(c["alert_arrival"][99]) if c else None,
        "camera_frames_processed": r3(c["camera_frames_processed"]) if c else None,
        "camera_rate_hz": r3(c["camera_rate_hz"]) if c else None,
        "camera_decimation": args.camera_decimation,
        "loss_1khz": r_loss(k["loss"]) if k else None,
        "rcof_p99_ms_1khz": r3(k["rcof_arrival_node_p99_ms"] if fused else k["rcof_state_node_p99_ms"])
        if k else None,
        "platform_idle_p99_ms": r3(_med([s["platform_idle_p99_ms"] for s in results.values()])),
    })
    out.update({k2: v for k2, v in mode.items() if k2 != "camera_cpus"})
    print(json.dumps(_json_safe(out)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
