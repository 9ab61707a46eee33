"""``bench latency --with-viewer``: the same live-graph run without and with ``shoe-floor view``
(live, as deployed: nice +10 and SCHED_IDLE) and a Foxglove client subscribed to every channel, alternating
(without, with, without, with, ...) so that both see the same machine load; the alert-chain
latencies of both, the ratio with / without, and what the viewer did meanwhile.

The client (:mod:`shoe_floor_ros.view.wsclient`, decoding nothing, also at nice +10) stands in
for the Foxglove app; on the lab machine the app normally runs on another computer.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

from shoe_floor_ros.ros.livegraph import cpu_s

KEYS = (("alert", "alert published, sample"), ("alert_arrival", "alert published, arrival"),
        ("alert_path", "alert path, sample"), ("alert_path_arrival", "alert path, arrival"),
        ("rcof", "rcof received, sample"))


class ViewerLoad:
    """``shoe-floor view`` (live) plus a subscribing client, as two child processes."""

    def __init__(self, feet: tuple[str, ...] = ("left",), nice: int = 10) -> None:
        self.feet, self.nice = feet, nice
        self.stats: dict[str, Any] = {}
        self.received: dict[str, int] = {}
        self.cpu_s = float("nan")
        self.wall_s = float("nan")

    def __enter__(self) -> ViewerLoad:
        self._tmp = tempfile.TemporaryDirectory()
        self._log = Path(self._tmp.name) / "view.log"
        with self._log.open("w") as f:
            self.view = subprocess.Popen(
                [sys.executable, "-m", "shoe_floor_ros.cli.main", "view", "--port", "0",
                 "--feet", *self.feet, "--nice", str(self.nice)], stdout=f, stderr=subprocess.STDOUT)
        url = self._wait_line(r"serving (ws://127\.0\.0\.1:\d+)", 60.0)
        self.client = subprocess.Popen(
            ["nice", "-n", str(self.nice), sys.executable, "-m", "shoe_floor_ros.view.wsclient", url,
             "--no-decode"], stdout=subprocess.PIPE, text=True)
        assert self.client.stdout is not None
        line = self.client.stdout.readline()
        if "connected" not in line:
            raise RuntimeError(f"viewer client did not connect: {line!r}")
        self._t0, self._cpu0 = time.monotonic(), cpu_s(self.view.pid)
        return self

    def _wait_line(self, pattern: str, timeout_s: float) -> str:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            m = re.search(pattern, self._log.read_text())
            if m:
                return m.group(1)
            if self.view.poll() is not None:
                break
            time.sleep(0.05)
        raise RuntimeError(f"shoe-floor view did not start: {self._log.read_text()[-2000:]}")

    def __exit__(self, et: type[BaseException] | None, ev: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.cpu_s, self.wall_s = cpu_s(self.view.pid) - self._cpu0, time.monotonic() - self._t0
        for p in (self.client, self.view):
            p.send_signal(signal.SIGINT)
        out, _ = self.client.communicate(timeout=30)
        self.view.wait(timeout=30)
        lines = [ln for ln in out.splitlines() if ln.startswith("{")]
        self.received = json.loads(lines[-1]) if lines else {}
        m = re.search(r"\[view\] stopped: (\{.*\})", self._log.read_text())
        self.stats = json.loads(m.group(1)) if m else {}
        self._tmp.cleanup()


def _pct(values: list[float], q: float) -> float:
    return float(np.percentile(values, q)) if values else float("nan")


def _med(values: list[float]) -> float:
    v = [x for x in values if np.isfinite(x)]
    return float(np.median(v)) if v else float("nan")


def compare(run: Callable[[], dict[str, Any]], pairs: int, label: str) -> int:
    """Alternate ``run()`` without and with the viewer ``pairs`` times; print the table and, as
    the last line, the JSON figures (medians over the pairs)."""
    without: list[dict[str, Any]] = []
    with_: list[dict[str, Any]] = []
    loads: list[ViewerLoad] = []
    load_avg = [os.getloadavg()[0]]
    for _ in range(pairs):
        without.append(run())
        load_avg.append(os.getloadavg()[0])
        with ViewerLoad() as vl:
            with_.append(run())
        loads.append(vl)
        load_avg.append(os.getloadavg()[0])
    print(f"bench latency --with-viewer: {label}; {pairs} pair(s) of runs, alternating without / "
          f"with the viewer; shared machine: 1-min load average "
          f"{' -> '.join(f'{x:.1f}' for x in load_avg)} on {os.cpu_count()} cores")
    print(f"{'what':<28} {'p50 w/o':>8} {'p50 with':>9} {'p99 w/o':>8} {'p99 with':>9} {'p99 ratio':>10}")
    out: dict[str, Any] = {"pairs": pairs, "load_average": [round(x, 2) for x in load_avg]}
    for key, name in KEYS:
        a50, b50 = _med([_pct(r[key], 50) for r in without]), _med([_pct(r[key], 50) for r in with_])
        a99, b99 = _med([_pct(r[key], 99) for r in without]), _med([_pct(r[key], 99) for r in with_])
        ratio = b99 / a99 if a99 > 0 else float("nan")
        print(f"{name:<28} {a50:>8.2f} {b50:>9.2f} {a99:>8.2f} {b99:>9.2f} {ratio:>10.2f}")
        out.update({f"{key}_p50_ms": round(a50, 3), f"{key}_p50_ms_viewer": round(b50, 3),
                    f"{key}_p99_ms": round(a99, 3), f"{key}_p99_ms_viewer": round(b99, 3),
                    f"{key}_p99_ratio_viewer": round(ratio, 3)})
    for name, runs in (("without", without), ("with", with_)):
        print(f"CPU % {name} the viewer (last run): "
              + ", ".join(f"{k} {v}" for k, v in runs[-1]["cpu_percent"].items()))
    loss_a, loss_b = _med([r["loss"] for r in without]), _med([r["loss"] for r in with_])
    print(f"loss: {loss_a:.4f} without, {loss_b:.4f} with the viewer")
    cpu = _med([100 * v.cpu_s / v.wall_s for v in loads])
    got = _med([float(sum(v.received.values())) for v in loads])
    print(f"viewer: CPU {cpu:.1f} % of a core (nice +10, SCHED_IDLE); client received {got:.0f} "
          f"messages per run; hub stats (last run): {loads[-1].stats}")
    out.update({"loss": round(loss_a, 5), "loss_viewer": round(loss_b, 5),
                "viewer_cpu_percent": round(cpu, 1), "viewer_client_messages": got,
                "viewer_stats": loads[-1].stats})
    print(json.dumps({k: (None if isinstance(v, float) and not np.isfinite(v) else v)
                      for k, v in out.items()}))
    return 0
