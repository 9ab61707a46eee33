"""Platform baseline for ``shoe-floor bench latency``: how late a process that only sleeps on a
fixed grid wakes up on this machine (no DDS, no UDP, no model). Run as a child next to the graph,
its lateness percentiles are the scheduling floor any latency figure of the same run sits on.

``python -m shoe_floor_ros.bench._pacing_probe SECONDS RATE_HZ [FIFO_PRIORITY]`` prints one JSON
line; with FIFO_PRIORITY > 0 the probe runs under SCHED_FIFO (the floor of the fused alert chain's
reader thread), or reports ``"fifo": false`` when it may not.
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np


def pacing_lateness_ms(seconds: float, rate_hz: float) -> np.ndarray:
    period = round(1e9 / rate_hz)
    t0 = time.perf_counter_ns()
    late = []
    for k in range(1, int(seconds * rate_hz) + 1):
        due = t0 + k * period
        while (left := due - time.perf_counter_ns()) > 0:
            time.sleep(left / 1e9)
        late.append((time.perf_counter_ns() - due) / 1e6)
    return np.asarray(late)


def main(argv: list[str] | None = None, prog: str = "pacing probe") -> int:
    args = sys.argv[1:] if argv is None else argv
    seconds = float(args[0]) if args else 5.0
    rate = float(args[1]) if len(args) > 1 else 1000.0
    fifo = int(args[2]) if len(args) > 2 else 0
    if fifo > 0:
        from shoe_floor_ros.ros.realtime import set_thread_realtime

        class _Log:
            def warning(self, text: str) -> None:
                print(f"warning: {text}", file=sys.stderr)

        fifo = fifo if "SCHED_FIFO" in set_thread_realtime(fifo, (), _Log()) else 0
    lat = pacing_lateness_ms(seconds, rate)
    print(f"sleep-pacing lateness at {rate:g} Hz over {seconds:g} s")
    print(json.dumps({"p50_ms": float(np.median(lat)), "p99_ms": float(np.percentile(lat, 99)),
                      "max_ms": float(lat.max()), "over_5ms": int((lat > 5).sum()), "n": len(lat),
                      "fifo": fifo > 0}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
