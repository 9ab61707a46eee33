"""Heel strike and toe-off from the vertical force, with hysteresis (SFI Sec. 4).

Two thresholds, ``low = contact_threshold_n`` (20 N) and ``high = confirm_threshold_n`` (50 N):

- a stance begins when ``F_z`` reaches ``high``; its heel strike is the last up-crossing of ``low``
  before that (linear interpolation between samples), so noise or chatter around ``low`` before
  contact never moves or multiplies the event;
- a stance ends when ``F_z`` has dropped to ``low`` or below and does not come back to ``high``
  within ``min_swing_s`` (time from the first sample at or below ``low``); the toe-off is the last
  down-crossing of ``low`` in that window (a light blip above ``low`` right after unloading, as at
  push-off, is part of the stance; under chatter around ``low`` the toe-off is resolved to within
  ``min_swing_s``). A shorter unloading (a dip) is merged into the stance;
- a stance shorter than ``min_stance_s`` gives events but no step summary;
- ``partial``: the stance touches the start or end of the record, or a sample inside it (from the
  heel-strike crossing to the first sample at or below ``low`` at toe-off, merged dips included)
  follows a gap longer than ``max_gap_s``, follows dropped (non-finite) samples, or is flagged bad
  (e.g. saturated).

On monotonic force edges this is the definition of shared/data/gait/README.txt (contact = run of
F_z > 20 N, dips < 20 ms merged, contacts < 0.10 s dropped). Streaming
(:class:`GaitEventDetector`): the heel strike is reported when ``F_z`` reaches ``high``, the
toe-off ``min_swing_s`` after the first sample at or below ``low``; both carry the crossing time.
Offline: :func:`detect_stances` runs the same state machine over arrays (numba; the streaming class
is its reference, tested equal). Times are header stamps [ns] (crossings rounded to the ns);
the configured durations are seconds, compared in ns.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

HEEL_STRIKE = 1
TOE_OFF = 2


@dataclass
class GaitEventConfig:
    contact_threshold_n: float = 20.0   # low threshold: HS / TO are its crossings, N
    confirm_threshold_n: float = 50.0   # high threshold: a stance must reach it, N
    min_swing_s: float = 0.02           # shorter unloadings are merged into the stance
    min_stance_s: float = 0.10          # shorter stances give no step summary
    max_gap_s: float = 0.05             # a longer sample interval marks a stance partial

    def __post_init__(self) -> None:
        if not self.confirm_threshold_n >= self.contact_threshold_n:
            raise ValueError("confirm_threshold_n must be >= contact_threshold_n "
                             f"({self.confirm_threshold_n} < {self.contact_threshold_n})")
        if not (self.min_swing_s >= 0 and self.min_stance_s >= 0 and self.max_gap_s > 0):
            raise ValueError("min_swing_s, min_stance_s must be >= 0 and max_gap_s > 0")


def _ns(duration_s: float) -> int:
    return round(duration_s * 1e9)


@dataclass
class GaitEvent:
    kind: int              # HEEL_STRIKE or TOE_OFF
    stamp_ns: int          # crossing time (interpolated)
    step_index: int
    normal_force_n: float  # F_z of the sample that confirmed the event


@dataclass
class Stance:
    """One stance: heel strike, toe-off [ns stamps], flags."""

    step_index: int
    heel_strike_ns: int
    toe_off_ns: int
    partial: bool
    long_enough: bool

    @property
    def duration_s(self) -> float:
        return (self.toe_off_ns - self.heel_strike_ns) * 1e-9


def _cross(t0: int, f0: float, t1: int, f1: float, thr: float) -> int:
    if f1 == f0:
        return t1
    a = (thr - f0) / (f1 - f0)
    return t0 + round(min(max(a, 0.0), 1.0) * (t1 - t0))


SWING, CANDIDATE, STANCE, PENDING = 0, 1, 2, 3


class GaitEventDetector:
    """Streaming heel-strike / toe-off detector. Feed finite samples in time order."""

    SWING, CANDIDATE, STANCE, PENDING = SWING, CANDIDATE, STANCE, PENDING

    def __init__(self, cfg: GaitEventConfig | None = None) -> None:
        self.cfg = cfg or GaitEventConfig()
        self.state = SWING
        self.step_index = 0
        self._min_swing_ns = _ns(self.cfg.min_swing_s)
        self._max_gap_ns = _ns(self.cfg.max_gap_s)
        self._min_stance_ns = _ns(self.cfg.min_stance_s)
        self._prev_t = 0
        self._prev_f = 0.0
        self._first = True
        self._hs_t = 0
        self._flag = False
        self._pend_flag = False
        self._to_t = 0
        self._pend_first_t = 0
        self._partial_start = False
        self.subthreshold_contacts = 0

    @property
    def in_stance(self) -> bool:
        """True between a confirmed heel strike and its toe-off."""
        return self.state in (STANCE, PENDING)

    @property
    def in_contact(self) -> bool:
        """True from the last up-crossing of the low threshold (candidate or stance)."""
        return self.state != SWING

    @property
    def heel_strike_ns(self) -> int:
        return self._hs_t

    def update(self, t_ns: int, fz_n: float, bad: bool = False) -> tuple[list[GaitEvent], Stance | None]:
        """One sample. ``bad``: dropped samples precede it or it is flagged (a gap is detected here).

        Returns the events it completes and, at a toe-off, the finished stance.
        """
        cfg = self.cfg
        low, high = cfg.contact_threshold_n, cfg.confirm_threshold_n
        events: list[GaitEvent] = []
        done: Stance | None = None
        first = self._first
        if not first and t_ns - self._prev_t > self._max_gap_ns:
            bad = True
        st = self.state
        if st == SWING or st == CANDIDATE:
            if fz_n > low:
                if st == SWING:   # a new candidate contact
                    self.state = CANDIDATE
                    self._flag = bad
                    self._partial_start = first
                    self._hs_t = t_ns if first else _cross(self._prev_t, self._prev_f, t_ns, fz_n, low)
                else:
                    self._flag = self._flag or bad
                if fz_n >= high:
                    self.state = STANCE
                    if not self._partial_start:
                        events.append(GaitEvent(HEEL_STRIKE, self._hs_t, self.step_index, fz_n))
            elif st == CANDIDATE:
                self.state = SWING
                self.subthreshold_contacts += 1
        elif st == STANCE:
            self._flag = self._flag or bad
            if fz_n <= low:
                self.state = PENDING
                self._pend_flag = False
                self._pend_first_t = t_ns
                self._to_t = _cross(self._prev_t, self._prev_f, t_ns, fz_n, low)
                if self._min_swing_ns <= 0:
                    done = self._end(events, fz_n, False)
        else:  # PENDING
            if fz_n >= high:
                self.state = STANCE
                self._flag = self._flag or self._pend_flag or bad
            else:
                self._pend_flag = self._pend_flag or bad
                if fz_n <= low < self._prev_f:   # unloaded again after a blip: toe-off moves here
                    self._to_t = _cross(self._prev_t, self._prev_f, t_ns, fz_n, low)
                if t_ns - self._pend_first_t >= self._min_swing_ns:
                    done = self._end(events, fz_n, False)
                    if fz_n > low:   # already above low again: a new candidate from this sample
                        self.state = CANDIDATE
                        self._flag = bad
                        self._partial_start = False
                        self._hs_t = t_ns
        self._prev_t, self._prev_f, self._first = t_ns, fz_n, False
        return events, done

    def _end(self, events: list[GaitEvent], fz_n: float, at_end: bool) -> Stance:
        self.state = SWING
        to_t = self._prev_t if at_end else self._to_t
        if not at_end:
            events.append(GaitEvent(TOE_OFF, to_t, self.step_index, fz_n))
        st = Stance(self.step_index, self._hs_t, to_t, self._partial_start or at_end or self._flag,
                    to_t - self._hs_t >= self._min_stance_ns)
        self.step_index += 1
        return st

    def finish(self) -> tuple[list[GaitEvent], Stance | None]:
        """End of record: a pending toe-off is confirmed; an open stance ends partial (no TO event)."""
        events: list[GaitEvent] = []
        if self.state == PENDING:
            return events, self._end(events, self._prev_f, False)
        if self.state == STANCE:
            return events, self._end(events, self._prev_f, True)
        if self.state == CANDIDATE:
            self.state = SWING
            self.subthreshold_contacts += 1
        return events, None


def _detect_loop(t: np.ndarray, fz: np.ndarray, bad: np.ndarray, low: float, high: float,  # pragma: no cover
                 min_swing_ns: int, max_gap_ns: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The :class:`GaitEventDetector` state machine over arrays (stamps [ns]): (hs, to, flags) per
    stance, flags bit 0 = partial."""
    n = len(t)
    hs_out = np.empty(n // 2 + 1, dtype=np.int64)
    to_out = np.empty(n // 2 + 1, dtype=np.int64)
    fl_out = np.zeros(n // 2 + 1, dtype=np.int8)
    k = 0
    state = 0
    hs = np.int64(0)
    to = np.int64(0)
    pend_first = np.int64(0)
    flag = False
    pend_flag = False
    partial_start = False
    pt = np.int64(0)
    pf = 0.0
    for i in range(n):
        ti = t[i]
        fi = fz[i]
        b = bad[i]
        if i > 0 and ti - pt > max_gap_ns:
            b = True
        if state == 0 or state == 1:
            if fi > low:
                if state == 0:
                    state = 1
                    flag = b
                    partial_start = i == 0
                    if i == 0:
                        hs = ti
                    else:
                        a = min(max((low - pf) / (fi - pf), 0.0), 1.0) if fi != pf else 1.0
                        hs = pt + round(a * (ti - pt))
                else:
                    flag = flag or b
                if fi >= high:
                    state = 2
            elif state == 1:
                state = 0
        elif state == 2:
            flag = flag or b
            if fi <= low:
                state = 3
                pend_flag = False
                pend_first = ti
                a = min(max((low - pf) / (fi - pf), 0.0), 1.0) if fi != pf else 1.0
                to = pt + round(a * (ti - pt))
                if min_swing_ns <= 0:
                    hs_out[k] = hs
                    to_out[k] = to
                    fl_out[k] = 1 if (partial_start or flag) else 0
                    k += 1
                    state = 0
        else:
            if fi >= high:
                state = 2
                flag = flag or pend_flag or b
            else:
                pend_flag = pend_flag or b
                if fi <= low < pf:
                    a = min(max((low - pf) / (fi - pf), 0.0), 1.0) if fi != pf else 1.0
                    to = pt + round(a * (ti - pt))
                if ti - pend_first >= min_swing_ns:
                    hs_out[k] = hs
                    to_out[k] = to
                    fl_out[k] = 1 if (partial_start or flag) else 0
                    k += 1
                    state = 0
                    if fi > low:
                        state = 1
                        flag = b
                        partial_start = False
                        hs = ti
        pt = ti
        pf = fi
    if state == 3:
        hs_out[k] = hs
        to_out[k] = to
        fl_out[k] = 1 if (partial_start or flag) else 0
        k += 1
    elif state == 2:
        hs_out[k] = hs
        to_out[k] = pt
        fl_out[k] = 1
        k += 1
    return hs_out[:k], to_out[:k], fl_out[:k]


@cache
def _detect_loop_jit() -> Any:
    """:func:`_detect_loop` compiled by numba (imported and compiled on first use; cached)."""
    from numba import njit

    return njit(cache=True)(_detect_loop)


def detect_stances(stamp_ns: NDArray[np.int64], fz_n: NDArray[np.float64],
                   bad: NDArray[np.bool_] | None = None,
                   cfg: GaitEventConfig | None = None) -> list[Stance]:
    """Offline twin of :class:`GaitEventDetector` over a whole record of finite samples."""
    cfg = cfg or GaitEventConfig()
    t = np.ascontiguousarray(stamp_ns, dtype=np.int64)
    fz = np.ascontiguousarray(fz_n, dtype=np.float64)
    if len(t) == 0:
        return []
    b = np.zeros(len(t), dtype=np.bool_) if bad is None else np.ascontiguousarray(bad, dtype=np.bool_)
    hs, to, fl = _detect_loop_jit()(t, fz, b, float(cfg.contact_threshold_n), float(cfg.confirm_threshold_n),
                                    _ns(cfg.min_swing_s), _ns(cfg.max_gap_s))
    min_stance_ns = _ns(cfg.min_stance_s)
    return [Stance(i, int(h), int(o), bool(f & 1), bool(o - h >= min_stance_ns))
            for i, (h, o, f) in enumerate(zip(hs, to, fl))]
