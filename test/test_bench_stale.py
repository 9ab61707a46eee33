"""The stale-stream benchmark's pairing of reports with datagrams, and one short real run."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np

from shoe_floor_ros.bench.stale import _analyse

MS = 1_000_000


def test_analyse_times_each_error_from_the_last_real_datagram() -> None:
    # 1 kHz bursts: 0..99 ms, a planned 300 ms gap, 400..499 ms with a 120 ms sender stall after 450
    sent = np.array([*range(0, 100), *range(400, 451), *range(571, 600)], np.int64) * MS
    reports = [(int(t * MS), lv) for t, lv in [(5, 0), (152, 2), (402, 0), (503, 2), (572, 0)]]
    r = _analyse(sent, reports, gap_ns=300 * MS)
    assert r["gaps"] == 1 and r["missed"] == 0 and r["stops_reported"] == 2
    assert r["detection"]["median_ms"] == 53.0  # (152 - 99) and (503 - 450)
    assert r["recovery"]["max_ms"] == 2.0  # OK 402 - first datagram 400; OK 572 - 571
    # a planned gap with no ERROR in it is missed
    r = _analyse(sent, [(int(503 * MS), 2)], gap_ns=300 * MS)
    assert r["missed"] == 1 and r["detection"]["n"] == 1


def test_bench_stale_short_run_reports_every_gap() -> None:
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    r = subprocess.run([sys.executable, "-m", "shoe_floor_ros.bench.stale", "--gaps", "2"],
                       capture_output=True, text=True, timeout=120, env=env)
    assert r.returncode == 0, r.stderr
    last = json.loads(r.stdout.strip().splitlines()[-1])
    assert last["ft_driver_missed"] == 0 and last["psecr_reader_missed"] == 0
    # the designed floor is the 50 ms stale timeout: an ERROR sooner would be a false alarm
    assert last["ft_driver_detection_median_ms"] >= 50.0 and last["psecr_reader_detection_median_ms"] >= 50.0
