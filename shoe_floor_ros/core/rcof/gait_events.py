"""Heel strike and toe-off from the vertical force, with hysteresis (seed 000 Sec. 4).

Definition (the same for the streaming detector and the vectorised offline one, tested equal):

- contact: a run of samples with ``F_z > contact_threshold_n``; a dip below it shorter than
  ``min_swing_s`` (time from the first to the last sample below) is merged into the contact;
- hysteresis: a contact becomes a stance only once ``F_z >= confirm_threshold_n`` inside it, so
  noise and chatter around the contact threshold never produce events;
- heel strike / toe-off: the up / down crossing of ``contact_threshold_n`` (linear interpolation
  between samples) at the start / end of the stance;
- a stance shorter than ``min_stance_s`` gives events but no step summary;
- ``partial``: the stance touches the start or end of the record, or a sample inside it (from its
  first sample to the first sample after toe-off) follows a gap longer than ``max_gap_s``, follows
  dropped (non-finite) samples, or is flagged bad (e.g. saturated).

Streaming: the heel strike is reported when the stance is confirmed (the first sample with
``F_z >= confirm_threshold_n``), the toe-off once ``F_z`` has stayed below the contact threshold
for ``min_swing_s``; both are stamped with the interpolated crossing time, not the report time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

HEEL_STRIKE = 1
TOE_OFF = 2


@dataclass
class GaitEventConfig:
    contact_threshold_n: float = 20.0   # event threshold (HS/TO = crossings), N
    confirm_threshold_n: float = 50.0   # hysteresis: a contact must reach this to be a stance, N
    min_swing_s: float = 0.02           # shorter dips below the contact threshold are merged
    min_stance_s: float = 0.10          # shorter stances give no step summary
    max_gap_s: float = 0.05             # a longer interval between samples marks a stance partial

    def __post_init__(self) -> None:
        if not self.confirm_threshold_n >= self.contact_threshold_n:
            raise ValueError("confirm_threshold_n must be >= contact_threshold_n "
                             f"({self.confirm_threshold_n} < {self.contact_threshold_n})")
        if self.min_swing_s < 0 or self.min_stance_s < 0 or self.max_gap_s <= 0:
            raise ValueError("min_swing_s, min_stance_s must be >= 0 and max_gap_s > 0")


@dataclass
class GaitEvent:
    kind: int              # HEEL_STRIKE or TOE_OFF
    t_s: float             # crossing time (interpolated)
    step_index: int
    normal_force_n: float  # F_z of the sample that confirmed the event


@dataclass
class Stance:
    """One stance: heel strike, toe-off, flags (in the record's time base)."""

    step_index: int
    heel_strike_s: float
    toe_off_s: float
    partial: bool
    long_enough: bool


def _cross(t0: float, f0: float, t1: float, f1: float, thr: float) -> float:
    if f1 == f0:
        return t1
    a = (thr - f0) / (f1 - f0)
    return t0 + min(max(a, 0.0), 1.0) * (t1 - t0)


class GaitEventDetector:
    """Streaming heel-strike / toe-off detector. Feed finite samples in time order."""

    SWING, CONTACT, PENDING = 0, 1, 2

    def __init__(self, cfg: GaitEventConfig | None = None) -> None:
        self.cfg = cfg or GaitEventConfig()
        self.state = self.SWING
        self.step_index = 0
        self._prev_t: float | None = None
        self._prev_f = 0.0
        self._hs_t = 0.0
        self._confirmed = False
        self._flag = False
        self._pend_flag = False
        self._to_t = 0.0
        self._pend_first_t = 0.0
        self._partial_start = False
        self.subthreshold_contacts = 0

    @property
    def in_stance(self) -> bool:
        """True between a confirmed heel strike and its toe-off."""
        return self.state != self.SWING and self._confirmed

    @property
    def heel_strike_s(self) -> float:
        return self._hs_t

    def update(self, t_s: float, fz_n: float, bad: bool = False) -> tuple[list[GaitEvent], Stance | None]:
        """One sample. ``bad``: a gap, dropped samples or a flagged sample precede/are this one.

        Returns the events it completes and, at a toe-off, the finished stance.
        """
        cfg = self.cfg
        events: list[GaitEvent] = []
        done: Stance | None = None
        first = self._prev_t is None
        if not first and t_s - self._prev_t > cfg.max_gap_s:  # type: ignore[operator]
            bad = True
        above = fz_n > cfg.contact_threshold_n
        if self.state == self.SWING:
            if above:
                self.state = self.CONTACT
                self._confirmed = False
                self._flag = bad
                self._partial_start = first
                self._hs_t = t_s if first else _cross(self._prev_t, self._prev_f, t_s, fz_n,  # type: ignore[arg-type]
                                                       cfg.contact_threshold_n)
        elif self.state == self.CONTACT:
            self._flag = self._flag or bad
            if not above:
                self.state = self.PENDING
                self._pend_flag = False
                self._pend_first_t = t_s
                self._to_t = _cross(self._prev_t, self._prev_f, t_s, fz_n, cfg.contact_threshold_n)  # type: ignore[arg-type]
                if cfg.min_swing_s <= 0.0:
                    done = self._end(events, fz_n, False)
        else:  # PENDING
            if above:
                self.state = self.CONTACT
                self._flag = self._flag or self._pend_flag or bad
            else:
                self._pend_flag = self._pend_flag or bad
                if t_s - self._pend_first_t >= cfg.min_swing_s:
                    done = self._end(events, fz_n, False)
        if self.state == self.CONTACT and not self._confirmed and fz_n >= cfg.confirm_threshold_n:
            self._confirmed = True
            if not self._partial_start:
                events.append(GaitEvent(HEEL_STRIKE, self._hs_t, self.step_index, fz_n))
        self._prev_t, self._prev_f = t_s, fz_n
        return events, done

    def _end(self, events: list[GaitEvent], fz_n: float, at_end: bool) -> Stance | None:
        self.state = self.SWING
        if not self._confirmed:
            self.subthreshold_contacts += 1
            return None
        to_t = self._prev_t if at_end else self._to_t
        if not at_end:
            events.append(GaitEvent(TOE_OFF, to_t, self.step_index, fz_n))  # type: ignore[arg-type]
        st = Stance(self.step_index, self._hs_t, to_t, self._partial_start or at_end or self._flag,  # type: ignore[arg-type]
                    to_t - self._hs_t >= self.cfg.min_stance_s)  # type: ignore[operator]
        self.step_index += 1
        self._confirmed = False
        return st

    def finish(self) -> tuple[list[GaitEvent], Stance | None]:
        """End of record: a pending toe-off is confirmed; an open stance ends partial (no TO event)."""
        events: list[GaitEvent] = []
        if self.state == self.PENDING:
            return events, self._end(events, self._prev_f, False)
        if self.state == self.CONTACT:
            return events, self._end(events, self._prev_f, True)
        return events, None


def detect_stances(t_s: NDArray[np.float64], fz_n: NDArray[np.float64],
                   bad: NDArray[np.bool_] | None = None,
                   cfg: GaitEventConfig | None = None) -> list[Stance]:
    """Vectorised twin of :class:`GaitEventDetector` over a whole record of finite samples."""
    cfg = cfg or GaitEventConfig()
    t = np.asarray(t_s, dtype=np.float64)
    fz = np.asarray(fz_n, dtype=np.float64)
    n = len(t)
    if n == 0:
        return []
    flags = np.zeros(n, dtype=bool) if bad is None else np.asarray(bad, dtype=bool).copy()
    flags[1:] |= np.diff(t) > cfg.max_gap_s
    c = fz > cfg.contact_threshold_n
    d = np.diff(c.astype(np.int8))
    starts = list(np.flatnonzero(d == 1) + 1)
    ends = list(np.flatnonzero(d == -1))
    if c[0]:
        starts.insert(0, 0)
    if c[-1]:
        ends.append(n - 1)
    # merge dips: swing run ends[i]+1 .. starts[i+1]-1
    runs: list[list[int]] = []
    for s, e in zip(starts, ends):
        if runs:
            a, b = runs[-1][1] + 1, s - 1
            if t[b] - t[a] < cfg.min_swing_s:
                runs[-1][1] = e
                continue
        runs.append([s, e])
    out: list[Stance] = []
    k = 0
    thr = cfg.contact_threshold_n
    for s, e in runs:
        if not np.any(fz[s:e + 1] >= cfg.confirm_threshold_n):
            continue
        hs = t[0] if s == 0 else _cross(t[s - 1], fz[s - 1], t[s], fz[s], thr)
        at_end = e == n - 1
        to = t[e] if at_end else _cross(t[e], fz[e], t[e + 1], fz[e + 1], thr)
        partial = bool(s == 0 or at_end or np.any(flags[s:e + 2]))
        out.append(Stance(k, float(hs), float(to), partial, to - hs >= cfg.min_stance_s))
        k += 1
    return out
