"""Matching streams by header stamp: one algorithm, thin policies on top.

SFI Sec. 2 triggers all sensors of the shoe together, so samples of one trigger carry stamps that
agree to within the clock mapping jitter (docs/topics.md, Clocks). Matching is written once here:

- :class:`StampRing`: a partner stream's recent samples sorted by key (a stamp [ns], or an
  unwrapped sequence number); a sample matches a key if it is the nearest within ``window``, and a
  stream that has delivered a key beyond ``key + window`` without a match has lost that partner.
- :class:`TriggerMatcher`: trigger samples wait (bounded) until every required partner stream has
  a match, or are given up once a partner stream passed ``key + give_up_ns`` without one. Policy:
  the window, the give-up horizon, the queue bound, and the order (``in_order``: outputs leave in
  stamp order, a waiting trigger holds back newer ready ones and a trigger at or before the last
  output is dropped as late; otherwise each trigger leaves as soon as it is complete).

Policies over it: :class:`StampPairer` (pressure field + the wrench it was computed from, the slip
predictor), ``core.pressure.sync.StampSync`` (PSECR frame + total / fore / hind wrenches),
``core.ft.pairing.WrenchPairer`` (forefoot + hindfoot samples of one trigger, by sequence or
stamp). :class:`VisionLatch` holds the newest camera-derived value for samples near its stamp.
"""

from __future__ import annotations

import bisect
from collections import deque
from dataclasses import dataclass, field
from typing import Generic, TypeVar

from shoe_floor_ros.core.interfaces import StampedWrench

T = TypeVar("T")
P = TypeVar("P")
F = TypeVar("F")


#: a stamp this far behind what a stream already delivered is a restart (replay looped, device
#: reconnected, clock stepped), not reordering: the matcher forgets everything and starts over
#: (else the newer stamps it holds would reject or outlive every new sample for good)
RESET_BACKWARD_NS = 1_000_000_000


class StampRing(Generic[T]):
    """At most ``depth`` samples sorted by key; the lowest key leaves first when full."""

    def __init__(self, depth: int) -> None:
        if depth < 1:
            raise ValueError(f"ring depth must be >= 1, got {depth}")
        self.depth = depth
        self.keys: list[int] = []
        self.items: list[T] = []

    def __len__(self) -> int:
        return len(self.keys)

    def add(self, key: int, item: T) -> bool:
        """File a sample (after any of the same key); True if the ring was full and lost one.
        A key more than :data:`RESET_BACKWARD_NS` behind the newest is a restart: the ring is
        emptied first (else, full, it would drop every new sample as its lowest key)."""
        keys = self.keys
        if not keys or key >= keys[-1]:         # in order (the usual case): at the end
            keys.append(key)
            self.items.append(item)
        else:
            if key < keys[-1] - RESET_BACKWARD_NS:
                self.clear()
            i = bisect.bisect_right(keys, key)
            keys.insert(i, key)
            self.items.insert(i, item)
        if len(keys) > self.depth:
            del keys[0]
            del self.items[0]
            return True
        return False

    def _nearest_index(self, key: int, window: int) -> int | None:
        """Index of the nearest key within ``window``: one of the two around ``key``'s
        insertion point (below it first, so a tie goes to the lower key), or None."""
        keys = self.keys
        i = bisect.bisect_left(keys, key)
        best, best_d = None, window + 1
        if i:
            d = key - keys[i - 1]
            if d < best_d:
                best, best_d = i - 1, d
        if i < len(keys) and keys[i] - key < best_d:
            best = i
        return best

    def nearest(self, key: int, window: int) -> T | None:
        """The sample nearest to ``key`` within ``window`` (the lower key on a tie), or None."""
        j = self._nearest_index(key, window)
        return None if j is None else self.items[j]

    def pop_nearest(self, key: int, window: int) -> tuple[int, T] | None:
        """Like :meth:`nearest`, and the sample leaves the ring; ``(its key, it)``."""
        j = self._nearest_index(key, window)
        if j is None:
            return None
        return self.keys.pop(j), self.items.pop(j)

    def passed(self, key: int, window: int) -> bool:
        """The stream delivered a key beyond ``key + window``: a later match is not coming."""
        return bool(self.keys) and self.keys[-1] > key + window

    def newest_at_or_before(self, key: int, oldest: int) -> T | None:
        """The newest sample keyed at or before ``key`` and not before ``oldest``, or None."""
        i = bisect.bisect_right(self.keys, key) - 1
        if i >= 0 and self.keys[i] >= oldest:
            return self.items[i]
        return None

    def drop_before(self, key: int) -> int:
        """Remove the samples keyed before ``key``; how many."""
        i = bisect.bisect_left(self.keys, key)
        del self.keys[:i]
        del self.items[:i]
        return i

    def clear(self) -> int:
        """Remove every sample; how many."""
        n = len(self.keys)
        self.keys.clear()
        self.items.clear()
        return n


@dataclass(frozen=True)
class MatchPolicy:
    """How a :class:`TriggerMatcher` waits (see the module docstring). Keys in ns."""

    window_ns: int
    give_up_ns: int
    max_pending: int
    in_order: bool

    def __post_init__(self) -> None:
        if self.window_ns < 0 or self.give_up_ns < self.window_ns:
            raise ValueError("need 0 <= window_ns <= give_up_ns")
        if self.max_pending < 1:
            raise ValueError("max_pending must be >= 1")


@dataclass(frozen=True)
class Match(Generic[T, P]):
    stamp_ns: int
    trigger: T
    partners: dict[str, P]


@dataclass
class MatchCounters:
    matched: int = 0
    unmatched: int = 0          # given up: a partner stream passed it without a match
    late: int = 0               # in_order: a trigger at or before the last output / last pending
    overflow: int = 0           # the oldest waiting trigger gave way to a new one
    resets: int = 0             # a stream's stamps jumped back by more than RESET_BACKWARD_NS
    filed: dict[str, int] = field(default_factory=dict)


class TriggerMatcher(Generic[T, P]):
    """Trigger samples matched with the nearest sample of each required partner stream."""

    def __init__(self, partners: tuple[str, ...], policy: MatchPolicy, depth: int) -> None:
        if not partners:
            raise ValueError("a trigger needs at least one partner stream")
        self.policy = policy
        self.rings: dict[str, StampRing[P]] = {k: StampRing(depth) for k in partners}
        self._pending: deque[tuple[int, T]] = deque()
        self._last_out: int | None = None
        self.counters = MatchCounters()

    @property
    def pending(self) -> int:
        return len(self._pending)

    def reset(self) -> None:
        """Forget every sample and waiting trigger (a stream restarted); counted in ``resets``,
        the triggers given up with it in ``unmatched``."""
        for ring in self.rings.values():
            ring.clear()
        self.counters.unmatched += len(self._pending)
        self._pending.clear()
        self._last_out = None
        self.counters.resets += 1

    def add_partner(self, stream: str, stamp_ns: int, item: P) -> list[Match[T, P]]:
        """File a partner sample; returns the triggers now complete."""
        ring = self.rings.get(stream)
        if ring is None:
            raise KeyError(f"unknown stream {stream!r}")
        stamp = int(stamp_ns)
        if ring.keys and stamp < ring.keys[-1] - RESET_BACKWARD_NS:
            self.reset()
        ring.add(stamp, item)
        filed = self.counters.filed
        filed[stream] = filed.get(stream, 0) + 1
        return self._drain()

    def add_trigger(self, stamp_ns: int, item: T) -> list[Match[T, P]]:
        """Offer a trigger sample; returns the triggers now complete (it, if its partners are in)."""
        stamp = int(stamp_ns)
        newest = self._pending[-1][0] if self._pending else self._last_out
        if newest is not None and stamp < newest - RESET_BACKWARD_NS:
            self.reset()
        if self.policy.in_order:
            last_pending = self._pending[-1][0] if self._pending else None
            if (self._last_out is not None and stamp <= self._last_out) or (
                    last_pending is not None and stamp <= last_pending):
                self.counters.late += 1
                return []
        self._pending.append((stamp, item))
        out = self._drain()
        if len(self._pending) > self.policy.max_pending:
            self._pending.popleft()
            self.counters.overflow += 1
            out += self._drain()        # in order, the ones behind the evicted head may be ready
        return out

    def _try(self, stamp: int) -> dict[str, P] | None:
        """Partners of ``stamp``; None while one is missing; raises LookupError if one is lost."""
        pol = self.policy
        partners: dict[str, P] = {}
        lost = False
        for name, ring in self.rings.items():
            m = ring.nearest(stamp, pol.window_ns)
            if m is not None:
                partners[name] = m
            elif ring.passed(stamp, pol.give_up_ns):
                lost = True
        if lost:
            raise LookupError(stamp)
        return partners if len(partners) == len(self.rings) else None

    def _drain(self) -> list[Match[T, P]]:
        if not self._pending:
            return []
        out: list[Match[T, P]] = []
        keep: deque[tuple[int, T]] = deque()
        while self._pending:
            stamp, item = self._pending.popleft()
            try:
                partners = self._try(stamp)
            except LookupError:
                self.counters.unmatched += 1
                continue
            if partners is None:
                keep.append((stamp, item))
                if self.policy.in_order:
                    break                       # head of line: newer ones wait behind it
                continue
            self._last_out = stamp
            self.counters.matched += 1
            out.append(Match(stamp, item, partners))
        keep.extend(self._pending)
        self._pending = keep
        return out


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
    (docs/topics.md, Clocks). Policy over :class:`TriggerMatcher`: the item is the trigger, the
    wrench within ``tolerance_ns`` its one partner; items wait for their wrench at most
    ``max_wait_ns`` of wrench stamps and leave as soon as paired (arrival order); the last
    ``history`` wrenches are kept. Returns ready ``(stamp_ns, item, wrench)`` triples.
    """

    def __init__(self, tolerance_ns: int = 6_000_000, history: int = 64,
                 max_wait_ns: int = 100_000_000) -> None:
        policy = MatchPolicy(int(tolerance_ns), max(int(max_wait_ns), int(tolerance_ns)), history,
                             in_order=False)
        self._m: TriggerMatcher[F, StampedWrench] = TriggerMatcher(("wrench",), policy, history)

    @property
    def dropped(self) -> int:
        """Items given up (their wrench never came) or pushed out of the bounded queue."""
        return self._m.counters.unmatched + self._m.counters.overflow

    @staticmethod
    def _triples(ms: list[Match[F, StampedWrench]]) -> list[tuple[int, F, StampedWrench]]:
        return [(m.stamp_ns, m.trigger, m.partners["wrench"]) for m in ms]

    def add_wrench(self, w: StampedWrench) -> list[tuple[int, F, StampedWrench]]:
        return self._triples(self._m.add_partner("wrench", w.stamp_ns, w))

    def add_item(self, stamp_ns: int, item: F) -> list[tuple[int, F, StampedWrench]]:
        return self._triples(self._m.add_trigger(stamp_ns, item))
