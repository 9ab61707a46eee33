"""Pair forefoot and hindfoot samples into one total wrench per trigger.

SFI Sec. 2 triggers all sensors together, so a pair is the two samples of one trigger:
- ``sequence`` mode (shoe protocol: both sensors carry the shared trigger counter): same sequence.
- ``stamp`` mode (independent devices such as two ATI Net F/T boxes): host stamps within
  ``tolerance_ns`` of each other.
A total is emitted once, when the second sample of a pair arrives, with the mean of the two stamps.
A sample whose partner was lost is never paired with a later one (counted ``unpaired``): a total
always sums forces measured at the same instant.
"""

from __future__ import annotations

from dataclasses import dataclass

from shoe_floor_ros.core.ft.wrench_transform import Vec6, sum_wrenches

MOD = 1 << 32


@dataclass(frozen=True)
class _Pending:
    seq32: int
    stamp_ns: int
    wrench: Vec6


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
        self._pending: dict[str, _Pending | None] = dict.fromkeys(sensors)
        self.paired = 0
        self.unpaired = 0

    def _match(self, a: _Pending, b: _Pending) -> bool:
        if self.mode == "sequence":
            return a.seq32 == b.seq32
        return abs(a.stamp_ns - b.stamp_ns) <= self.tolerance_ns

    def _older(self, a: _Pending, b: _Pending) -> bool:
        """``a`` can never pair with anything arriving after ``b``."""
        if self.mode == "sequence":
            return 0 < (b.seq32 - a.seq32) % MOD < (MOD >> 1)
        return a.stamp_ns < b.stamp_ns - self.tolerance_ns

    def add(self, sensor: str, seq32: int, stamp_ns: int, wrench_shoe: Vec6) -> tuple[int, Vec6] | None:
        """Offer one sensor's shoe-frame wrench; returns (stamp_ns, total) when a pair completes."""
        new = _Pending(seq32 & (MOD - 1), stamp_ns, wrench_shoe)
        if len(self.sensors) == 1:
            self.paired += 1
            return stamp_ns, wrench_shoe
        other_name = self.sensors[1] if sensor == self.sensors[0] else self.sensors[0]
        other = self._pending[other_name]
        if other is not None:
            if self._match(other, new):
                self._pending[other_name] = None
                if self._pending[sensor] is not None:
                    self.unpaired += 1
                    self._pending[sensor] = None
                self.paired += 1
                return (other.stamp_ns + stamp_ns) // 2, sum_wrenches((other.wrench, wrench_shoe))
            if self._older(other, new):
                self.unpaired += 1
                self._pending[other_name] = None
        if self._pending[sensor] is not None:
            self.unpaired += 1
        self._pending[sensor] = new
        return None
