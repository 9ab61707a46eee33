"""Latency rings (core/latency.py): the /diagnostics percentiles are NumPy's over the values kept
(the ring's last ``capacity`` values, after it wrapped)."""

from __future__ import annotations

import numpy as np
import pytest

from shoe_floor_ros.core.latency import LatencyStats, StageStats


@pytest.mark.parametrize("n", [1, 2, 7, 100, 250])
def test_summary_is_numpys_percentiles_of_the_values_kept(n: int) -> None:
    rng = np.random.default_rng(n)
    durations_ns = rng.integers(0, 20_000_000, n)
    stats = LatencyStats(capacity=128)
    for d in durations_ns:
        stats.add(0, int(d))
    kept = (durations_ns / 1e6)[-128:]
    s = stats.summary()
    assert s["latency_p50_ms"] == np.percentile(kept, 50)
    assert s["latency_p99_ms"] == np.percentile(kept, 99)
    assert s["latency_max_ms"] == kept.max()
    assert s["latency_n"] == n


def test_empty_rings_report_nothing() -> None:
    assert LatencyStats().summary() == {}
    st = StageStats(("a", "b"))
    st.add_ns("a", 2_000_000)
    assert st.summary() == {"stage_a_p50_ms": 2.0, "stage_a_p99_ms": 2.0, "stage_a_n": 1.0}
