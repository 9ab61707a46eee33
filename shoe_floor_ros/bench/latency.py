"""``shoe-floor bench latency``: the whole graph live on this machine.

Emulators stream the delayed-slip bag over UDP (shoe protocol, both F/T sensors, and PSECR) ->
ft_driver, psecr_reader -> pressure_estimator -> slip_predictor, rcof_monitor; with the camera on,
camera_source publishes 1024x1024 mono8 frames at 112 fps to contour_extractor at the same time.
Every node is its own process; a probe subscriber in this process records receive times.

Latencies (host clock, docs/topics.md "Clocks"):

- **alert** = ``SlipAlert.header.stamp`` (publish time) - ``decision_stamp`` (the stamp of the
  sample whose arrival made the alert). A sample stamp is the device time mapped onto the host
  clock by the driver's offset estimate, which on loopback equals the datagram's scheduled send
  time plus the minimum one-way delay; an emulator running late makes the figure larger, never
  smaller. "since first evidence" uses ``trigger_stamp`` instead (adds the debounce).
- **arrival** variants start at the datagram's kernel receive time at the driver
  (``receive_stamp``) instead: the graph's own share, without the sender's scheduling.
- **(node)** rows: what the nodes themselves report on ``/diagnostics`` (publish time - sample
  stamp, every sample; core/latency.py), needing no subscriber that could fall behind.
- **platform**: a child process that only sleeps on a 1 ms grid, in the same run: how late this
  machine wakes an idle process; every other tail sits on it.
- **alert path** = receive time of ``friction/field`` at the probe - its stamp: the slip
  predictor's output for every sample (the alerts are decided in the same callback), so the
  percentiles rest on thousands of samples, not on the few alerts a step produces.
- **rcof** = receive time of ``rcof/state`` at the probe - its stamp (one DDS hop more than
  "published").
- **loss** = 1 - rcof states received / triggers the emulator sent (every trigger is one total
  wrench, hence one RCOF state).
- **CPU per node** = user+system time of each process over the run / wall time (100 % = one core).

Last stdout line: JSON with ``alert_p99_ms_100hz``, ``rcof_p99_ms_100hz``, ``loss`` and the
1 kHz figures.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.resources import bags_dir
from shoe_floor_ros.ros.livegraph import LiveGraph, wait_quiet

DEFAULT_BAG = "delayed_slip_soap"   # in the installed bags/


def pct(a: list[float], q: float) -> float:
    return float(np.percentile(a, q)) if a else float("nan")


ROWS = (("alert", "alert published, sample"), ("alert_arrival", "alert published, arrival"),
        ("alert_since_trigger", "alert, since first evidence"),
        ("alert_path", "alert path, sample"), ("alert_path_arrival", "alert path, arrival"),
        ("rcof", "rcof received, sample"), ("rcof_arrival", "rcof received, arrival"))


CAMERA_COUNTERS = ("frames", "missing_frames_by_stamp")   # contour_extractor's /diagnostics


def _camera_missed(diags: list[tuple[int, dict[str, dict[str, float]]]]) -> float:
    """Share of camera frames the contour extractor missed while the probe listened (its
    counters' change between the first and the last report; nan without the camera)."""
    series = [v for _, d in diags for name, v in d.items()
              if "contour_extractor" in name and all(k in v for k in CAMERA_COUNTERS)]
    if len(series) < 2:
        return float("nan")
    done = series[-1]["frames"] - series[0]["frames"]
    missed = series[-1]["missing_frames_by_stamp"] - series[0]["missing_frames_by_stamp"]
    return missed / (done + missed) if done + missed > 0 else float("nan")


def _latency_values(m: Any) -> dict[str, dict[str, float]]:
    """Latency key/values the nodes report on /diagnostics (core/latency.py)."""
    out = {}
    for st in m.status:
        vals = {kv.key: float(kv.value) for kv in st.values
                if "latency" in kv.key or kv.key in CAMERA_COUNTERS}
        if vals:
            out[st.name] = vals
    return out


def _stamp(m: Any) -> int:
    return stamp_to_ns(m.header.stamp)


def run_once(rate_hz: float, duration_s: float, camera: bool, bag: Path,
             foot: str = "left", single_process: bool = False,
             group_models: bool = False, camera_nice: int = 0) -> dict[str, Any]:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from shoe_floor_ros.ros.probe import Probe

    rclpy.init(args=[])
    p = f"/{foot}/"
    topics: dict[str, Callable[[Any], Any]] = {
        p + "slip/alerts": lambda m: (_stamp(m), stamp_to_ns(m.decision_stamp), m.type,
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
                                                           camera_nice=camera_nice) as g:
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
    return _figures(probe.records, p, rate_hz, camera, triggers, base,
                    {k: round(100 * (cpu1[k] - cpu0[k]) / wall, 1) for k in cpu0})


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

    alerts = rec[p + "slip/alerts"]
    friction = rec[p + "friction/field"]
    rcof = rec[p + "rcof/state"]
    out: dict[str, Any] = {
        "rate_hz": rate_hz, "camera": camera, "triggers": triggers, "alerts": len(alerts),
        "alert": lat([(pub, dec) for _, (pub, dec, _, _) in alerts]),
        "alert_since_trigger": lat([(pub, trig) for _, (pub, _, _, trig) in alerts]),
        "alert_arrival": lat([(pub, psecr_arrival[dec]) for _, (pub, dec, _, _) in alerts
                              if dec in psecr_arrival]),
        "alert_path": lat([(rx, st) for rx, st in friction]),
        "alert_path_arrival": lat([(rx, psecr_arrival[st]) for rx, st in friction if st in psecr_arrival]),
        "rcof": lat([(rx, st) for rx, st in rcof]),
        "rcof_arrival": lat([(rx, ft_arrival[st]) for rx, st in rcof if st in ft_arrival]),
        "reported": reported,
        "platform": base, "cpu_percent": cpu, "camera_missed": _camera_missed(rec["/diagnostics"]),
    }
    n_rcof = reported.get(f"{p.strip('/')}/rcof_monitor: rcof", {}).get("state_latency_n", 0.0)
    out["loss"] = (1.0 - n_rcof / triggers) if triggers else float("nan")
    return out


def _json_safe(v: Any) -> Any:
    """NaN (no sample of that kind) as null: the last line stays strict JSON."""
    if isinstance(v, dict):
        return {k: _json_safe(x) for k, x in v.items()}
    if isinstance(v, float) and not np.isfinite(v):
        return None
    return v


def _node(run: dict, node: str, key: str) -> float:
    for name, vals in run["reported"].items():
        if node in name and key in vals:
            return vals[key]
    return float("nan")


def main(argv: list[str] | None = None, prog: str = "shoe-floor bench latency") -> int:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bag", type=Path, default=None, help=f"bag (default: bags/{DEFAULT_BAG})")
    ap.add_argument("--duration-100hz", type=float, default=12.0, help="seconds streamed at 100 Hz")
    ap.add_argument("--duration-1khz", type=float, default=6.0, help="seconds streamed at 1 kHz")
    ap.add_argument("--no-camera", action="store_true", help="without the 112 fps camera stream")
    ap.add_argument("--single-process", action="store_true",
                    help="all nodes in one process (shoe-floor graph --single-process)")
    ap.add_argument("--group-models", action="store_true",
                    help="pressure_estimator and slip_predictor of a foot in one process (@group)")
    ap.add_argument("--camera-nice", type=int, default=10, choices=range(20), metavar="0..19",
                    help="camera_source and contour_extractor niced, as config/graph_camera.yaml "
                         "runs them (launcher background_nodes; 0 = same priority as the rest)")
    args = ap.parse_args(argv)
    args.bag = args.bag or bags_dir() / DEFAULT_BAG
    camera = not args.no_camera
    mode = {"single_process": args.single_process, "group_models": args.group_models,
            "camera_nice": args.camera_nice}
    runs = [run_once(100.0, args.duration_100hz, camera, args.bag, **mode),
            run_once(1000.0, args.duration_1khz, camera, args.bag, **mode)]
    print(f"machine: {os.cpu_count()} cores; camera {'on (112 fps, 1024x1024)' if camera else 'off'}; "
          f"{'all nodes in one process' if args.single_process else 'one process per node'}"
          f"{'; pressure + slip grouped in one process' if args.group_models else ''}"
          f"{f'; camera pipeline at nice +{args.camera_nice}' if camera and args.camera_nice else ''}")
    print("latency [ms] p50 / p99 / max; 'sample' = from the sample's stamp (scheduled trigger time),")
    print("'arrival' = from the datagram's arrival at the driver (kernel receive time)")
    print(f"{'rate':>5} {'what':<28} {'n':>6} {'p50':>8} {'p99':>8} {'max':>8}")
    for r in runs:
        for key, label in ROWS:
            v = r[key]
            print(f"{r['rate_hz']:>5.0f} {label:<28} {len(v):>6} {pct(v, 50):>8.2f} {pct(v, 99):>8.2f} "
                  f"{max(v, default=float('nan')):>8.2f}")
        for name, vals in sorted(r["reported"].items()):
            for pre in ("field_", "alert_", "state_"):
                if f"{pre}latency_n" in vals:
                    label = f"{name.split(':')[0].rsplit('/', 1)[-1]} {pre[:-1]} (node)"
                    print(f"{r['rate_hz']:>5.0f} {label:<28} {vals[pre + 'latency_n']:>6.0f} "
                          f"{vals[pre + 'latency_p50_ms']:>8.2f} {vals[pre + 'latency_p99_ms']:>8.2f} "
                          f"{vals[pre + 'latency_max_ms']:>8.2f}")
        b = r["platform"]
        print(f"{r['rate_hz']:>5.0f} {'platform: sleep lateness':<28} {b['n']:>6} {b['p50_ms']:>8.2f} "
              f"{b['p99_ms']:>8.2f} {b['max_ms']:>8.2f}")
        print(f"{r['rate_hz']:>5.0f} loss {r['loss']:.4f} of {r['triggers']} triggers; CPU %: "
              + ", ".join(f"{k} {v}" for k, v in r["cpu_percent"].items()))
        if camera:
            print(f"{r['rate_hz']:>5.0f} camera frames missed by contour_extractor: "
                  f"{100 * r['camera_missed']:.1f} %")
    a, b = runs

    def r3(x: float) -> float:
        return round(x, 3)

    out = {"alert_p99_ms_100hz": r3(pct(a["alert"], 99)), "rcof_p99_ms_100hz": r3(pct(a["rcof"], 99)),
           "loss": round(a["loss"], 5),
           "alert_p50_ms_100hz": r3(pct(a["alert"], 50)), "alerts_100hz": len(a["alert"]),
           "alert_arrival_p99_ms_100hz": r3(pct(a["alert_arrival"], 99)),
           "alert_path_p99_ms_100hz": r3(pct(a["alert_path"], 99)),
           "alert_path_arrival_p50_ms_100hz": r3(pct(a["alert_path_arrival"], 50)),
           "alert_path_arrival_p99_ms_100hz": r3(pct(a["alert_path_arrival"], 99)),
           "rcof_arrival_p50_ms_100hz": r3(pct(a["rcof_arrival"], 50)),
           "rcof_arrival_p99_ms_100hz": r3(pct(a["rcof_arrival"], 99)),
           "platform_sleep_p99_ms_100hz": r3(a["platform"]["p99_ms"]),
           "alert_p99_ms_1khz": r3(pct(b["alert"], 99)), "rcof_p99_ms_1khz": r3(pct(b["rcof"], 99)),
           "alert_path_arrival_p99_ms_1khz": r3(pct(b["alert_path_arrival"], 99)),
           "rcof_arrival_p99_ms_1khz": r3(pct(b["rcof_arrival"], 99)),
           "loss_1khz": round(b["loss"], 5), "alerts_1khz": len(b["alert"]),
           "alert_path_node_p99_ms_100hz": r3(_node(a, "slip_predictor", "field_latency_p99_ms")),
           "alert_path_node_p99_ms_1khz": r3(_node(b, "slip_predictor", "field_latency_p99_ms")),
           "rcof_node_p99_ms_100hz": r3(_node(a, "rcof_monitor", "state_latency_p99_ms")),
           "rcof_node_p99_ms_1khz": r3(_node(b, "rcof_monitor", "state_latency_p99_ms")),
           "platform_sleep_p99_ms_1khz": r3(b["platform"]["p99_ms"]), "camera": camera,
           "cpu_percent_100hz": a["cpu_percent"], "cpu_percent_1khz": b["cpu_percent"],
           "camera_missed_100hz": r3(a["camera_missed"]), "camera_missed_1khz": r3(b["camera_missed"])}
    out.update(mode)
    print(json.dumps(_json_safe(out)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
