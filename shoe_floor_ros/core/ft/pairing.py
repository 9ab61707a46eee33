"""Pair forefoot and hindfoot samples into one total wrench per trigger.

SFI Sec. 2 triggers all sensors together, so a pair is the two samples of one trigger:
- ``sequence`` mode (shoe protocol: both sensors carry the shared trigger counter): same sequence.
- ``stamp`` mode (independent devices such as two ATI Net F/T boxes): host stamps within
  ``tolerance_ns`` of each other.
A total is emitted once, when the second sample of a pair arrives, with the mean of the two stamps.
A sample whose partner was lost is never paired with a later one (counted ``unpaired``): a total
always sums forces measured at the same instant.

Matching is :class:`shoe_floor_ros.core.pairing.StampRing` (one pending sample per sensor, keyed by
stamp or by the sequence unwrapped past its 32-bit rollover, window ``tolerance_ns`` or 0): a pair
is the partner's sample nearest within the window; a partner sample more than the window behind a
new sample can pair with nothing that comes later.
"""

from __future__ import annotations

from shoe_floor_ros.core.ft.wrench_transform import Vec6, sum_wrenches
from shoe_floor_ros.core.pairing import StampRing

MOD = 1 << 32


class WrenchPairer:
    def __init__(self, sensors: tuple[str, ...], mode: str = "sequence",
                 tolerance_ns: int = 4_000_000) -> None:
        if mode not in ("sequence", "stamp"):
            raise ValueError(f"pairing mode must be 'sequence' or 'stamp', got {mode!r}")
        if not 1 <= len(sensors) <= 2:
            raise ValueError("pairing needs one or two sensors")
        self.sensors = sensors
        self.mode = mode
        self.tolerance_ns = tolerance_ns
        self._window = 0 if mode == "sequence" else int(tolerance_ns)
        self._pending: dict[str, StampRing[tuple[int, Vec6]]] = {s: StampRing(1) for s in sensors}
        self._last_seq: int | None = None
        self.paired = 0
        self.unpaired = 0

    def _key(self, seq32: int, stamp_ns: int) -> int:
        """The match key: the stamp, or the sequence unwrapped (nearest to the last one seen)."""
        if self.mode == "stamp":
            return stamp_ns
        seq32 &= MOD - 1
        last = self._last_seq
        key = seq32 if last is None else last + ((seq32 - last + (MOD >> 1)) % MOD) - (MOD >> 1)
        self._last_seq = key
        return key

    def add(self, sensor: str, seq32: int, stamp_ns: int, wrench_shoe: Vec6) -> tuple[int, Vec6] | None:
        """Offer one sensor's shoe-frame wrench; returns (stamp_ns, total) when a pair completes."""
        if len(self.sensors) == 1:
            self.paired += 1
            return stamp_ns, wrench_shoe
        key = self._key(seq32, stamp_ns)
        own = self._pending[sensor]
        other = self._pending[self.sensors[1] if sensor == self.sensors[0] else self.sensors[0]]
        hit = other.pop_nearest(key, self._window)
        if hit is not None:
            other_stamp, other_wrench = hit[1]
            self.unpaired += own.clear()
            self.paired += 1
            return (other_stamp + stamp_ns) // 2, sum_wrenches((other_wrench, wrench_shoe))
        self.unpaired += other.drop_before(key - self._window) + own.clear()
        own.add(key, (stamp_ns, wrench_shoe))
        return None
