"""Device sequence tracking: 32-bit rollover, gaps (lost), duplicates, late (reordered) packets,
device restarts.

Policy (the driver publishes every datagram once, in order): a sequence ahead of the newest one is
accepted and the skipped ones are counted lost; a sequence already seen is a duplicate; an older,
unseen one is late (reordered): it is dropped and, since it did arrive, it is taken off the lost
count. A backwards jump beyond ``window`` (or forwards beyond ``max_gap``) is a device restart:
tracking restarts there; so is any backwards jump right after :meth:`expect_restart` (the driver
calls it when the device clock jumps back, or after re-sending an RDT start request).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

MOD = 1 << 32
HALF = 1 << 31


class SeqKind(Enum):
    FIRST = "first"
    NEXT = "next"
    GAP = "gap"
    DUPLICATE = "duplicate"
    LATE = "late"
    RESTART = "restart"


@dataclass(frozen=True)
class SeqResult:
    kind: SeqKind
    unwrapped: int  # monotonic sequence across 32-bit rollovers (valid for accepted kinds)
    lost: int = 0   # sequences skipped by this one

    @property
    def accepted(self) -> bool:
        return self.kind in (SeqKind.FIRST, SeqKind.NEXT, SeqKind.GAP, SeqKind.RESTART)


class SequenceTracker:
    def __init__(self, window: int = 1024, max_gap: int = 1_000_000) -> None:
        self.window = window
        self.max_gap = max_gap
        self.newest: int | None = None  # unwrapped
        self._seen: set[int] = set()
        self.received = 0
        self.lost = 0
        self.duplicates = 0
        self.late = 0
        self.restarts = 0
        self.rollovers = 0
        self._expect_restart = False

    def expect_restart(self) -> None:
        """The device is known to have restarted (its clock went back, a new start request was
        sent): the next sequence that is not ahead starts tracking afresh instead of being taken
        for a duplicate or a late packet."""
        self._expect_restart = True

    def observe(self, seq32: int) -> SeqResult:
        seq32 &= MOD - 1
        if self.newest is None:
            return self._restart(seq32, SeqKind.FIRST)
        if self._expect_restart:
            self._expect_restart = False
            if not 0 < (seq32 - self.newest) % MOD < HALF:
                return self._restart(seq32, SeqKind.RESTART)
        delta = (seq32 - self.newest) % MOD
        if delta >= HALF:
            delta -= MOD
        unwrapped = self.newest + delta
        if delta == 0 or (delta < 0 and unwrapped in self._seen):
            self.duplicates += 1
            return SeqResult(SeqKind.DUPLICATE, unwrapped)
        if delta < 0:
            if -delta > self.window:
                return self._restart(seq32, SeqKind.RESTART)
            self.late += 1
            self.lost = max(0, self.lost - 1)
            self._seen.add(unwrapped)
            return SeqResult(SeqKind.LATE, unwrapped)
        if delta > self.max_gap:
            return self._restart(seq32, SeqKind.RESTART)
        if (unwrapped >> 32) != (self.newest >> 32):
            self.rollovers += 1
        self.newest = unwrapped
        self.received += 1
        self._seen.add(unwrapped)
        if len(self._seen) > 2 * self.window:
            floor = unwrapped - self.window
            self._seen = {s for s in self._seen if s >= floor}
        lost = delta - 1
        self.lost += lost
        return SeqResult(SeqKind.GAP if lost else SeqKind.NEXT, unwrapped, lost)

    def _restart(self, seq32: int, kind: SeqKind) -> SeqResult:
        if kind is SeqKind.RESTART:
            self.restarts += 1
        base = 0 if self.newest is None else ((self.newest >> 32) + 1) << 32
        self.newest = base + seq32 if kind is SeqKind.RESTART else seq32
        self._seen = {self.newest}
        self.received += 1
        return SeqResult(kind, self.newest)
