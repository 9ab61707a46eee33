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

The matching is :class:`shoe_floor_ros.core.pairing.TriggerMatcher` (in order, give up after the
window); this module adds the contour and the configuration.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from shoe_floor_ros.core.pairing import Match, MatchCounters, MatchPolicy, StampRing, TriggerMatcher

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


class StampSync:
    """Matches PSECR frames with wrench (and optional contour) messages by header stamp."""

    def __init__(self, cfg: SyncConfig | None = None) -> None:
        self.cfg = cfg or SyncConfig()
        self._win = round(self.cfg.window_s * 1e9)
        self._max_age = round(self.cfg.contour_max_age_s * 1e9)
        policy = MatchPolicy(self._win, self._win, self.cfg.max_pending, in_order=True)
        self._m: TriggerMatcher[Any, Any] = TriggerMatcher(REQUIRED, policy, self.cfg.buffer_depth)
        self._contours: StampRing[Any] = StampRing(self.cfg.buffer_depth)

    @property
    def counters(self) -> MatchCounters:
        return self._m.counters

    @property
    def pending(self) -> int:
        return self._m.pending

    def add(self, stream: str, stamp_ns: int, payload: Any) -> list[Matched]:
        """File a ``total``/``fore``/``hind``/``contour`` message; returns frames now complete."""
        if stream == "contour":
            self._contours.add(int(stamp_ns), payload)
            self.counters.filed[stream] = self.counters.filed.get(stream, 0) + 1
            return []
        return self._with_contour(self._m.add_partner(stream, stamp_ns, payload))

    def add_psecr(self, stamp_ns: int, payload: Any) -> list[Matched]:
        return self._with_contour(self._m.add_trigger(stamp_ns, payload))

    def _with_contour(self, matches: list[Match[Any, Any]]) -> list[Matched]:
        return [Matched(m.stamp_ns, m.trigger, m.partners,
                        self._contours.newest_at_or_before(m.stamp_ns + self._win,
                                                           m.stamp_ns - self._max_age))
                for m in matches]
