"""Output latency statistics of a node: publish time - the stamp of the sample it came from.

Both are host-clock times (docs/topics.md "Clocks"), so the figure covers sensing, transport,
waiting and computing up to the moment of publishing. Kept as a bounded ring of the most recent
values; nodes report the percentiles on ``/diagnostics`` and the latency benchmark reads them
there, so measuring needs no subscriber that could itself fall behind.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class LatencyStats:
    capacity: int = 100_000
    _ms: np.ndarray = field(init=False, repr=False)
    _n: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        self._ms = np.zeros(self.capacity)

    def add(self, stamp_ns: int, now_ns: int) -> None:
        self._ms[self._n % self.capacity] = (now_ns - stamp_ns) / 1e6
        self._n += 1

    @property
    def count(self) -> int:
        return self._n

    def summary(self) -> dict[str, float]:
        """p50, p99 and max over the values kept [ms]; empty dict before the first value."""
        if self._n == 0:
            return {}
        v = self._ms[: min(self._n, self.capacity)]
        return {"latency_p50_ms": float(np.percentile(v, 50)),
                "latency_p99_ms": float(np.percentile(v, 99)),
                "latency_max_ms": float(v.max()), "latency_n": float(self._n)}


class StageStats:
    """Per-stage durations of a node's path ("where the time goes"): one bounded ring
    of milliseconds per named stage, reported on ``/diagnostics`` as ``stage_<name>_p50_ms`` /
    ``_p99_ms`` / ``_n``. Durations are differences of host-clock (``time.time_ns``) or
    monotonic (``time.perf_counter_ns``) readings taken in-process, never mixed within a stage;
    a DDS hop is the subscriber's take time minus the writer's source timestamp (both
    CLOCK_REALTIME). Adding a value is one array store: cheap enough to stay always on."""

    def __init__(self, names: tuple[str, ...], capacity: int = 4096) -> None:
        self.names = names
        self._rings = {n: LatencyStats(capacity) for n in names}

    def add_ns(self, name: str, duration_ns: int) -> None:
        self._rings[name].add(0, duration_ns)

    def summary(self) -> dict[str, float]:
        """``stage_<name>_p50_ms``, ``_p99_ms``, ``_n`` of every stage with a value so far."""
        out: dict[str, float] = {}
        for n in self.names:
            s = self._rings[n].summary()
            if s:
                out[f"stage_{n}_p50_ms"] = s["latency_p50_ms"]
                out[f"stage_{n}_p99_ms"] = s["latency_p99_ms"]
                out[f"stage_{n}_n"] = s["latency_n"]
        return out
