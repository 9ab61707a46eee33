"""``shoe-floor bench latency``: the whole graph live on this machine (issue 9).

Emulators stream the delayed-slip bag over UDP (shoe protocol, both F/T sensors, and PSECR) ->
ft_driver, psecr_reader -> pressure_estimator -> slip_predictor, rcof_monitor; with the camera on,
camera_source publishes 1024x1024 mono8 frames at 112 fps to contour_extractor at the same time.
Every node is its own process; a probe subscriber in this process records receive times.

Latencies (host clock, docs/topics.md "Clocks"):

- **alert** = ``SlipAlert.header.stamp`` (publish time) - ``trigger_stamp`` (the triggering
  sample's stamp). The sample stamp is the device time mapped onto the host clock by the driver's
  offset estimate, which on loopback equals the datagram's scheduled send time plus the minimum
  one-way delay; an emulator running late makes the figure larger, never smaller.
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
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.ros.livegraph import LiveGraph, wait_quiet

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_BAG = ROOT / "bags" / "delayed_slip_soap"


def pct(a: list[float], q: float) -> float:
    return float(np.percentile(a, q)) if a else float("nan")


def run_once(rate_hz: float, duration_s: float, camera: bool, bag: Path,
             foot: str = "left") -> dict[str, Any]:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from shoe_floor_ros.ros.probe import Probe

    rclpy.init(args=[])
    probe = Probe({
        f"/{foot}/slip/alerts": lambda m: (stamp_to_ns(m.header.stamp),
                                           stamp_to_ns(m.trigger_stamp), m.type),
        f"/{foot}/rcof/state": lambda m: stamp_to_ns(m.header.stamp),
        f"/{foot}/friction/field": lambda m: stamp_to_ns(m.header.stamp),
    })
    ex = SingleThreadedExecutor()
    ex.add_node(probe)
    try:
        with tempfile.TemporaryDirectory() as tmp, LiveGraph(Path(tmp), foot, "soap", camera) as g:
            deadline = time.monotonic() + 30
            while not probe.matched() and time.monotonic() < deadline:
                ex.spin_once(timeout_sec=0.02)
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
    finally:
        ex.shutdown()
        probe.destroy_node()
        rclpy.try_shutdown()
    rec = probe.records
    alerts = rec[f"/{foot}/slip/alerts"]
    alert_ms = [(pub - trig) / 1e6 for _, (pub, trig, _) in alerts]
    alert_rx_ms = [(rx - trig) / 1e6 for rx, (_, trig, _) in alerts]
    path_ms = [(rx - st) / 1e6 for rx, st in rec[f"/{foot}/friction/field"]]
    rcof_ms = [(rx - st) / 1e6 for rx, st in rec[f"/{foot}/rcof/state"]]
    n_rcof = len({st for _, st in rec[f"/{foot}/rcof/state"]})
    return {
        "rate_hz": rate_hz, "camera": camera, "triggers": triggers, "alerts": len(alerts),
        "alert_p50_ms": pct(alert_ms, 50), "alert_p99_ms": pct(alert_ms, 99),
        "alert_max_ms": max(alert_ms, default=float("nan")),
        "alert_received_p99_ms": pct(alert_rx_ms, 99),
        "alert_path_p50_ms": pct(path_ms, 50), "alert_path_p99_ms": pct(path_ms, 99),
        "alert_path_max_ms": max(path_ms, default=float("nan")),
        "rcof_p50_ms": pct(rcof_ms, 50), "rcof_p99_ms": pct(rcof_ms, 99),
        "rcof_max_ms": max(rcof_ms, default=float("nan")),
        "loss": (1.0 - n_rcof / triggers) if triggers else float("nan"),
        "cpu_percent": {k: round(100 * (cpu1[k] - cpu0[k]) / wall, 1) for k in cpu0},
    }


def main(argv: list[str] | None = None, prog: str = "shoe-floor bench latency") -> int:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bag", type=Path, default=DEFAULT_BAG)
    ap.add_argument("--duration-100hz", type=float, default=12.0, help="seconds streamed at 100 Hz")
    ap.add_argument("--duration-1khz", type=float, default=6.0, help="seconds streamed at 1 kHz")
    ap.add_argument("--no-camera", action="store_true", help="without the 112 fps camera stream")
    args = ap.parse_args(argv)
    camera = not args.no_camera
    runs = [run_once(100.0, args.duration_100hz, camera, args.bag),
            run_once(1000.0, args.duration_1khz, camera, args.bag)]
    print(f"machine: {os.cpu_count()} cores; camera {'on (112 fps, 1024x1024)' if camera else 'off'}")
    print(f"{'rate':>6} {'trig':>6} {'alerts':>6} {'alert p50/p99/max ms':>22} "
          f"{'alert path p50/p99/max':>24} {'rcof p50/p99/max ms':>21} {'loss':>7}")
    for r in runs:
        print(f"{r['rate_hz']:>6.0f} {r['triggers']:>6} {r['alerts']:>6} "
              f"{r['alert_p50_ms']:>6.2f}/{r['alert_p99_ms']:>6.2f}/{r['alert_max_ms']:>7.2f} "
              f"{r['alert_path_p50_ms']:>8.2f}/{r['alert_path_p99_ms']:>6.2f}/{r['alert_path_max_ms']:>7.2f} "
              f"{r['rcof_p50_ms']:>6.2f}/{r['rcof_p99_ms']:>6.2f}/{r['rcof_max_ms']:>7.2f} {r['loss']:>7.4f}")
    for r in runs:
        print(f"CPU % per node at {r['rate_hz']:.0f} Hz: "
              + ", ".join(f"{k} {v}" for k, v in r["cpu_percent"].items()))
    a, b = runs
    out = {"alert_p99_ms_100hz": round(a["alert_p99_ms"], 3), "rcof_p99_ms_100hz": round(a["rcof_p99_ms"], 3),
           "loss": round(a["loss"], 5), "alert_path_p99_ms_100hz": round(a["alert_path_p99_ms"], 3),
           "alerts_100hz": a["alerts"], "alert_p99_ms_1khz": round(b["alert_p99_ms"], 3),
           "alert_path_p99_ms_1khz": round(b["alert_path_p99_ms"], 3),
           "rcof_p99_ms_1khz": round(b["rcof_p99_ms"], 3), "loss_1khz": round(b["loss"], 5),
           "alerts_1khz": b["alerts"], "camera": camera,
           "cpu_percent_100hz": a["cpu_percent"], "cpu_percent_1khz": b["cpu_percent"]}
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
