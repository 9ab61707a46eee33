"""Pairing and latching of streams by header stamp (the slip predictor's inputs).

:class:`StampPairer` pairs each item (a pressure field) with the wrench of the same sample
stamp; :class:`VisionLatch` holds the newest camera-derived value for samples near its stamp.
"""

from __future__ import annotations

from collections import deque
from typing import Generic, TypeVar

from shoe_floor_ros.core.interfaces import StampedWrench

F = TypeVar("F")


class VisionLatch:
    """The newest vision slip fraction, used for a sample only if stamped within ``max_age_ns``
    of it (the camera runs at 112 fps, not on the shoe's trigger)."""

    def __init__(self, max_age_ns: int = 20_000_000) -> None:
        self.max_age_ns = max_age_ns
        self._last: tuple[int, float] | None = None

    def add(self, stamp_ns: int, slip_fraction: float | None) -> None:
        if slip_fraction is not None:
            self._last = (stamp_ns, slip_fraction)

    def at(self, stamp_ns: int) -> float | None:
        if self._last is not None and abs(self._last[0] - stamp_ns) <= self.max_age_ns:
            return self._last[1]
        return None


class StampPairer(Generic[F]):
    """Pairs items (pressure fields) with the wrench of the same sample stamp.

    The pressure field carries the stamp of the wrench sample it was computed from
    (docs/topics.md, Clocks); items wait (bounded) for their wrench, wrenches are kept in a
    short history. Returns ready ``(stamp_ns, item, wrench)`` triples in arrival order.
    """

    def __init__(self, tolerance_ns: int = 6_000_000, history: int = 64,
                 max_wait_ns: int = 100_000_000) -> None:
        self.tol = int(tolerance_ns)
        self.max_wait = int(max_wait_ns)
        self._wrenches: deque[StampedWrench] = deque(maxlen=history)
        self._items: deque[tuple[int, F]] = deque(maxlen=history)
        self.dropped = 0

    def _match(self, stamp_ns: int) -> StampedWrench | None:
        best, best_d = None, self.tol + 1
        for w in self._wrenches:
            d = abs(w.stamp_ns - stamp_ns)
            if d < best_d:
                best, best_d = w, d
        return best

    def add_wrench(self, w: StampedWrench) -> list[tuple[int, F, StampedWrench]]:
        self._wrenches.append(w)
        ready: list[tuple[int, F, StampedWrench]] = []
        keep: deque[tuple[int, F]] = deque(maxlen=self._items.maxlen)
        for s, f in self._items:
            m = self._match(s)
            if m is not None:
                ready.append((s, f, m))
            elif w.stamp_ns - s > self.max_wait:
                self.dropped += 1
            else:
                keep.append((s, f))
        self._items = keep
        return ready

    def add_item(self, stamp_ns: int, item: F) -> list[tuple[int, F, StampedWrench]]:
        m = self._match(stamp_ns)
        if m is not None:
            return [(stamp_ns, item, m)]
        if len(self._items) == self._items.maxlen:
            self.dropped += 1
        self._items.append((stamp_ns, item))
        return []
