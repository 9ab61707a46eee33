"""Header-stamp synchronisation of the pressure estimator's inputs (bounded window, bounded wait).

Policy (docs/pressure.md, "Synchronisation"):

- A PSECR frame is the trigger: one output per PSECR frame. It is matched with the ``total``,
  ``fore`` and ``hind`` wrench messages whose header stamps are nearest to it, each within
  ``window_s`` (all sensors are triggered together, so their stamps agree to within the clock
  mapping jitter).
- A frame whose partners have not arrived yet waits in a queue of at most ``max_pending`` frames.
  It is resolved as soon as every partner arrived, or given up (counted ``unmatched``) once a
  partner stream has delivered a message stamped later than ``stamp + window_s`` without a match
  (the partner was lost), or when the queue overflows (the oldest is given up, ``overflow``).
  Waiting is measured in stamps, not wall time, so live and offline runs match.
- Outputs leave in stamp order (head of line: a waiting frame holds back newer ready ones).
- A late PSECR frame (stamp at or before the last output) is dropped and counted ``late``; a late
  wrench message is still filed and used if a waiting frame needs it, otherwise it ages out of
  the ``buffer_depth`` ring.
- The contour is optional: the newest contour stamped no later than ``stamp + window_s`` and no
  older than ``contour_max_age_s`` is used; otherwise the caller falls back to the stance model.
"""

from __future__ import annotations

import bisect
from collections import deque
from dataclasses import dataclass, field
from typing import Any

REQUIRED = ("total", "fore", "hind")


@dataclass
class SyncConfig:
    window_s: float = 0.004          # half of a 100 Hz sample period, minus jitter margin
    max_pending: int = 20
    buffer_depth: int = 50
    contour_max_age_s: float = 0.05  # camera frames are 112 fps, not triggered with the rest

    def __post_init__(self) -> None:
        if not self.window_s > 0:
            raise ValueError("window_s must be > 0")
        if self.max_pending < 1 or self.buffer_depth < 1:
            raise ValueError("max_pending and buffer_depth must be >= 1")


@dataclass
class Matched:
    stamp_ns: int
    psecr: Any
    partners: dict[str, Any]
    contour: Any | None


@dataclass
class SyncCounters:
    matched: int = 0
    unmatched: int = 0
    late: int = 0
    overflow: int = 0
    filed: dict[str, int] = field(default_factory=dict)


class _Ring:
    def __init__(self, depth: int) -> None:
        self.stamps: list[int] = []
        self.items: list[Any] = []
        self.depth = depth

    def add(self, stamp: int, item: Any) -> None:
        i = bisect.bisect_right(self.stamps, stamp)
        self.stamps.insert(i, stamp)
        self.items.insert(i, item)
        if len(self.stamps) > self.depth:
            del self.stamps[0]
            del self.items[0]

    def nearest(self, stamp: int, window: int) -> Any | None:
        i = bisect.bisect_left(self.stamps, stamp)
        best, bd = None, window + 1
        for j in (i - 1, i):
            if 0 <= j < len(self.stamps):
                d = abs(self.stamps[j] - stamp)
                if d < bd:
                    best, bd = self.items[j], d
        return best

    def newest_at_or_before(self, stamp: int, oldest: int) -> Any | None:
        i = bisect.bisect_right(self.stamps, stamp) - 1
        if i >= 0 and self.stamps[i] >= oldest:
            return self.items[i]
        return None

    @property
    def newest(self) -> int | None:
        return self.stamps[-1] if self.stamps else None


class StampSync:
    """Matches PSECR frames with wrench (and optional contour) messages by header stamp."""

    def __init__(self, cfg: SyncConfig | None = None) -> None:
        self.cfg = cfg or SyncConfig()
        self._win = round(self.cfg.window_s * 1e9)
        self._rings = {k: _Ring(self.cfg.buffer_depth) for k in (*REQUIRED, "contour")}
        self._pending: deque[tuple[int, Any]] = deque()
        self._last_out: int | None = None
        self.counters = SyncCounters()

    def add(self, stream: str, stamp_ns: int, payload: Any) -> list[Matched]:
        """File a ``total``/``fore``/``hind``/``contour`` message; returns frames now complete."""
        if stream not in self._rings:
            raise KeyError(f"unknown stream {stream!r}")
        self._rings[stream].add(int(stamp_ns), payload)
        self.counters.filed[stream] = self.counters.filed.get(stream, 0) + 1
        return self._drain()

    def add_psecr(self, stamp_ns: int, payload: Any) -> list[Matched]:
        stamp = int(stamp_ns)
        last_pending = self._pending[-1][0] if self._pending else None
        if (self._last_out is not None and stamp <= self._last_out) or (
                last_pending is not None and stamp <= last_pending):
            self.counters.late += 1
            return []
        self._pending.append((stamp, payload))
        if len(self._pending) > self.cfg.max_pending:
            self._pending.popleft()
            self.counters.overflow += 1
        return self._drain()

    @property
    def pending(self) -> int:
        return len(self._pending)

    def _drain(self) -> list[Matched]:
        out: list[Matched] = []
        while self._pending:
            stamp, ps = self._pending[0]
            partners: dict[str, Any] = {}
            lost = False
            for k in REQUIRED:
                ring = self._rings[k]
                m = ring.nearest(stamp, self._win)
                if m is not None:
                    partners[k] = m
                elif ring.newest is not None and ring.newest > stamp + self._win:
                    lost = True
            if lost:
                self._pending.popleft()
                self.counters.unmatched += 1
                continue
            if len(partners) < len(REQUIRED):
                break                       # wait (head of line)
            self._pending.popleft()
            contour = self._rings["contour"].newest_at_or_before(
                stamp + self._win, stamp - round(self.cfg.contour_max_age_s * 1e9))
            self._last_out = stamp
            self.counters.matched += 1
            out.append(Matched(stamp, ps, partners, contour))
        return out
