"""``shoe-floor bench stale``: how fast a driver reports a stopped stream, and its recovery.

The requirement: a device stream that stops must turn the driver's ``/diagnostics`` status ERROR
within 100 ms and back to OK by itself when it resumes. For each driver (ft_driver, shoe protocol,
two sensors at 1 kHz; psecr_reader at 100 Hz) a sender in this process streams in bursts and
falls silent ``--gaps`` times; the driver runs in its own process with its periodic diagnostics
30 s apart, so every report counted here is the watchdog's own on-change report.

    detection = ERROR report stamp (driver's clock) - last datagram sent before the gap
    recovery  = OK report stamp - first datagram sent after the gap

``stale_timeout_s`` (50 ms by default) is the designed floor of the detection figure; the
excess over it is the watchdog's cost. Baseline in the same run: this platform's wake-up
overshoot of a 5 ms sleep (p99, a thread here), which bounds what any watchdog can do.
Last stdout line: JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import socket
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from shoe_floor_ros.bench._node_process import NodeProcess, private_node
from shoe_floor_ros.core.ft import shoe_protocol as shoe
from shoe_floor_ros.core.psecr import protocol as psecr
from shoe_floor_ros.ros.livegraph import free_udp_port

TARGET_MS = 100.0
DIAG_PERIOD_S = 30.0


@dataclass(frozen=True)
class Device:
    """One driver under test: its node, the status it reports and what its device sends."""

    name: str
    node: str
    status_name_part: str
    rate_hz: float
    packets: Callable[[int], list[bytes]]
    stale_timeout_s: float


def _ft_packets(k: int) -> list[bytes]:
    wrench = (0, 0, 300_000_000, 0, 0, 0)  # 300 N at the default counts per force
    return [shoe.encode(shoe.ShoeFtPacket(s, k, k * 1_000_000, wrench))
            for s in (shoe.SENSOR_HINDFOOT, shoe.SENSOR_FOREFOOT)]


def _psecr_packets(k: int) -> list[bytes]:
    return [psecr.encode(psecr.PsecrPacket(k, k * 10_000_000, tuple([1000] * psecr.N_UNITS)))]


DEVICES = (Device("ft_driver (shoe protocol, 2 x 1 kHz)", "ft_driver", "ft hindfoot", 1000.0, _ft_packets,
                  0.05),
           Device("psecr_reader (100 Hz)", "psecr_reader", "psecr", 100.0, _psecr_packets, 0.05))


def _stats(x_ms: np.ndarray) -> dict[str, float]:
    if x_ms.size == 0:
        return {"n": 0, "median_ms": float("nan"), "p99_ms": float("nan"), "max_ms": float("nan")}
    return {"n": int(x_ms.size), "median_ms": float(np.median(x_ms)),
            "p99_ms": float(np.percentile(x_ms, 99)), "max_ms": float(x_ms.max())}


def _sleep_overshoot_ms(stop: threading.Event) -> list[float]:
    out: list[float] = []

    def run() -> None:
        while not stop.is_set():
            t = time.perf_counter_ns()
            time.sleep(0.005)
            out.append((time.perf_counter_ns() - t) * 1e-6 - 5.0)

    threading.Thread(target=run, daemon=True, name="sleep_probe").start()
    return out


def _run_device(dev: Device, gaps: int, burst_s: float, gap_s: float, env: dict[str, str]) -> dict[str, Any]:
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    port = free_udp_port()
    drv = NodeProcess(dev.node, {"listen_port": port, "diagnostics_period_s": DIAG_PERIOD_S,
                                 "stale_timeout_s": dev.stale_timeout_s}, env)
    reports: list[tuple[int, int]] = []  # (stamp ns, level)

    def on_diag(arr: DiagnosticArray) -> None:
        t = arr.header.stamp.sec * 1_000_000_000 + arr.header.stamp.nanosec
        for st in arr.status:
            if dev.status_name_part in st.name:
                lv = st.level[0] if isinstance(st.level, bytes) else int(st.level)
                reports.append((t, lv))

    qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    sent_ns: list[int] = []
    done = threading.Event()

    def sender() -> None:
        tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        period = round(1e9 / dev.rate_hz)
        k = 0
        for burst in range(gaps + 1):
            t0 = time.perf_counter_ns()
            n = round(burst_s * dev.rate_hz)
            for j in range(n):
                while (left := t0 + j * period - time.perf_counter_ns()) > 0:
                    time.sleep(max(left - 200_000, 0) * 1e-9) if left > 300_000 else None
                sent_ns.append(time.time_ns())
                for data in dev.packets(k):
                    tx.sendto(data, ("127.0.0.1", port))
                k += 1
            if burst < gaps:
                time.sleep(gap_s)
        tx.close()
        done.set()

    with drv, private_node("bench_stale") as (node, ex):
        sub = node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, qos)
        deadline = time.monotonic() + 30
        while sub.get_publisher_count() == 0 and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.02)
        # the device starts once the driver's /diagnostics is discovered
        threading.Thread(target=sender, daemon=True, name="device").start()
        while not done.is_set() and time.monotonic() < deadline + (gaps + 1) * (burst_s + gap_s):
            ex.spin_once(timeout_sec=0.02)
        t_drain = time.monotonic() + 1.0
        while time.monotonic() < t_drain:
            ex.spin_once(timeout_sec=0.02)
    return {"device": dev.name, "stale_timeout_ms": dev.stale_timeout_s * 1e3,
            **_analyse(np.array(sent_ns, np.int64), reports, round(gap_s * 1e9))}


def _analyse(sent_ns: np.ndarray, reports: list[tuple[int, int]], gap_ns: int) -> dict[str, Any]:
    """Pair every ERROR with the last datagram sent before it, every OK with the first after that.

    The stops counted are the stream's real ones: the planned gaps, and any stall of the sender
    itself long enough to be stale (it is a process on a shared VM too).
    """
    detect, recover = [], []
    t_err_prev: int | None = None
    for t, lv in sorted(reports):
        i = int(np.searchsorted(sent_ns, t)) - 1  # last datagram sent before this report
        if lv == 2 and t_err_prev is None and i >= 0:
            detect.append((t - sent_ns[i]) * 1e-6)
            t_err_prev = t
        elif lv == 0 and t_err_prev is not None:
            j = int(np.searchsorted(sent_ns, t_err_prev))  # first datagram after the ERROR
            if j < sent_ns.size and sent_ns[j] <= t:
                recover.append((t - sent_ns[j]) * 1e-6)
            t_err_prev = None
    planned = int(np.sum(np.diff(sent_ns) >= gap_ns * 0.9))
    reported_planned = sum(1 for k in np.flatnonzero(np.diff(sent_ns) >= gap_ns * 0.9)
                           if any(lv == 2 and sent_ns[k] < t < sent_ns[k + 1] for t, lv in reports))
    return {"gaps": planned, "missed": planned - reported_planned, "stops_reported": len(detect),
            "detection": _stats(np.array(detect)), "recovery": _stats(np.array(recover))}


def main(argv: list[str] | None = None, prog: str = "shoe-floor bench stale") -> int:
    p = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0])
    p.add_argument("--gaps", type=int, default=20, help="stream stops per driver")
    p.add_argument("--burst-s", type=float, default=0.3, help="streaming time between stops")
    p.add_argument("--gap-s", type=float, default=0.3, help="length of each stop")
    args = p.parse_args(argv)
    env = {**os.environ, "ROS_DOMAIN_ID": os.environ.get("ROS_DOMAIN_ID") or str(random.randint(120, 200)),
           "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "PYTHONUNBUFFERED": "1"}
    os.environ.update({k: env[k] for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")})
    t_start = time.monotonic()
    stop = threading.Event()
    overshoot = _sleep_overshoot_ms(stop)
    runs = [_run_device(d, args.gaps, args.burst_s, args.gap_s, env) for d in DEVICES]
    stop.set()
    base = _stats(np.array(overshoot))
    print(f"{prog}: stream stop -> ERROR on /diagnostics, resume -> OK (on-change reports only)")
    print(f"{'driver':<38} {'gaps':>5} {'missed':>6} {'ERRORs':>6} {'floor ms':>8} {'median ms':>10} "
          f"{'p99 ms':>8} {'max ms':>8} {'recovery p50/p99 ms':>20}")
    for r in runs:
        d, c = r["detection"], r["recovery"]
        print(f"{r['device']:<38} {r['gaps']:>5d} {r['missed']:>6d} {r['stops_reported']:>6d} "
              f"{r['stale_timeout_ms']:>8.0f} "
              f"{d['median_ms']:>10.1f} {d['p99_ms']:>8.1f} {d['max_ms']:>8.1f} "
              f"{c['median_ms']:>9.1f} / {c['p99_ms']:<8.1f}")
    print("ERRORs: stale reports, each timed from the last datagram really sent before it (a stall of the "
          "sender beyond the timeout is a stop too)")
    print(f"baseline (5 ms sleep wake-up overshoot on this machine, same run): median "
          f"{base['median_ms']:.2f} ms, p99 {base['p99_ms']:.2f} ms, max {base['max_ms']:.1f} ms "
          f"over {base['n']} sleeps")
    ok = all(r["missed"] == 0 and r["detection"]["p99_ms"] <= TARGET_MS
             and r["recovery"]["p99_ms"] <= TARGET_MS for r in runs)
    print(f"target (every stop reported, ERROR and OK within {TARGET_MS:.0f} ms, p99): "
          f"{'met' if ok else 'NOT met'}; wall time {time.monotonic() - t_start:.1f} s; "
          f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    print(json.dumps({
        **{f"{r['device'].split()[0]}_{k}_{q}": round(r[k][q], 2)
           for r in runs for k in ("detection", "recovery") for q in ("median_ms", "p99_ms", "max_ms")},
        **{f"{r['device'].split()[0]}_missed": r["missed"] for r in runs},
        "sleep_overshoot_p99_ms": round(base["p99_ms"], 3), "target_met": ok}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
