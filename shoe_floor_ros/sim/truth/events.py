"""Slip events from the truth model's foot kinematics (docs/validation.md, "Truth").

Per ms the foot slides when its speed exceeds 0.05 m/s. A *slip event* is a run of sliding
(gaps <= ``merge_gap_s`` merged) that lasts >= ``min_duration_s`` (20 ms: two samples at 100 Hz)
and travels >= ``min_travel_m`` (default 0: the speed criterion alone, as docs/validation.md defines it);
shorter runs are *micro-slips* (reported, never required of a detector, and an onset alert on one
still counts as false). ``partial_s`` is when, before the event, sliding elements first carry
>= ``partial_load_fraction`` of the load with the foot still held.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shoe_floor_ros.sim.truth.runs import merged_runs
from shoe_floor_ros.sim.truth.stance import SLIDING_SPEED_M_S, StanceTruth


@dataclass(frozen=True)
class SlipEvent:
    onset_s: float          # since heel strike
    end_s: float            # first ms the foot is held again (or toe-off)
    travel_m: float
    peak_speed_m_s: float
    partial_s: float | None  # partial slip (>= partial_load_fraction) before the onset

    @property
    def phase(self) -> str:
        return "heel_strike" if self.onset_s < 0.3 else "push_off"


@dataclass(frozen=True)
class TruthEvents:
    events: tuple[SlipEvent, ...]
    micro: int                      # micro-slip runs
    max_partial_load: float         # peak sliding load share while held (partial slip)
    stance_s: float


def slip_events(tr: StanceTruth, min_duration_s: float = 0.02, min_travel_m: float = 0.0,
                merge_gap_s: float = 0.02, partial_load_fraction: float = 0.2) -> TruthEvents:
    speed = tr.speed_ms
    slide = speed > SLIDING_SPEED_M_S
    n = slide.size
    gap_ms = round(merge_gap_s * 1000)
    runs = merged_runs(slide.tolist(), lambda end, start: start - end - 1 <= gap_ms)
    events: list[SlipEvent] = []
    micro = 0
    prev_end = 0
    held = ~slide
    for a, b in runs:
        dur = (b - a + 1) * 1e-3
        travel = float(np.trapezoid(speed[a:b + 1], dx=1e-3))
        if dur < min_duration_s or travel < min_travel_m:
            micro += 1
            continue
        pre = np.nonzero((tr.slide_load_ms[prev_end:a] >= partial_load_fraction)
                         & held[prev_end:a])[0]
        partial = (prev_end + int(pre[0])) * 1e-3 if pre.size else None
        events.append(SlipEvent(a * 1e-3, min(b + 1, n - 1) * 1e-3, travel,
                                float(speed[a:b + 1].max()), partial))
        prev_end = b + 1
    held_share = np.where(held, tr.slide_load_ms, 0.0)
    return TruthEvents(tuple(events), micro, float(held_share.max()) if n else 0.0,
                       tr.params.stance_s)
