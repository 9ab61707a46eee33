"""Streaming RCOF monitor: gated RCOF, gait events, stance %, step summaries, RCOF alerts.

The core of the ``rcof_monitor`` node and of its offline stage (SFI Sec. 1, 4; MOS):
one call per total-wrench sample (its header stamp [ns]), no rclpy. Bad input (non-finite
components, time not increasing) is counted and dropped; a saturated sample (a force component
at or beyond ``saturation_n``) is
kept for the gait events but its RCOF is invalid; either marks the stance ``partial``. Nothing
returned is ever NaN.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from shoe_floor_ros.core import checks
from shoe_floor_ros.core.rcof.filters import CausalLowpass
from shoe_floor_ros.core.rcof.gait_events import GaitEvent, GaitEventConfig, GaitEventDetector, Stance
from shoe_floor_ros.core.rcof.rcof import UnloadingGate, at_or_above, gate_from_config, rcof_gated
from shoe_floor_ros.core.rcof.stance import DEFAULT_STANCE_S, StanceEstimator
from shoe_floor_ros.core.rcof.steps import (
    SLIP_LOGISTIC_SLOPE,
    StepSummaryData,
    slip_probability,
    summarise_stance,
)


@dataclass
class RcofMonitorConfig:
    """Parameters of the rcof_monitor node (and its offline stage). Defaults: docs/rcof.md."""

    #: safe to change while running (the live node's parameter services; :meth:`RcofMonitor.reconfigure`)
    LIVE_PARAMETERS: ClassVar[tuple[str, ...]] = (
        "available_cof", "alert_rearm_fraction", "unloading_fraction", "gate_n",
        "gate_body_weight_fraction", "body_weight_n", "slip_logistic_slope", "slip_logistic_offset")

    gate_n: float = 50.0                    # normal-force gate for RCOF, N
    gate_body_weight_fraction: float = 0.0  # if > 0 and body_weight_n > 0: gate = fraction * BW
    body_weight_n: float = 0.0
    contact_threshold_n: float = 20.0       # heel strike / toe-off crossing threshold, N
    confirm_threshold_n: float = 50.0       # hysteresis: a contact must reach this to be a stance, N
    min_swing_s: float = 0.02               # dips below the contact threshold shorter than this merge
    min_stance_s: float = 0.10              # shorter stances: events, but no step summary
    max_gap_s: float = 0.05                 # a longer sample interval marks the stance partial
    saturation_n: float = 0.0               # |F_x|, |F_y| or |F_z| >= this: saturated (0 = off)
    weight_acceptance_fraction: float = 0.30
    available_cof: float = 0.88             # ACOF of the floor condition (MOS: clean 0.88)
    alert_rearm_fraction: float = 0.9       # alert re-arms when RCOF < fraction * ACOF
    unloading_fraction: float = 0.3         # no alert once F_z < this x the stance peak (0 = off)
    slip_logistic_slope: float = SLIP_LOGISTIC_SLOPE
    slip_logistic_offset: float = 0.0
    online_cutoff_hz: float = 0.0           # causal Butterworth on the wrench online (0 = off)
    offline_cutoff_hz: float = 0.0          # zero-lag Butterworth offline (0 = off)
    filter_order: int = 2
    sample_rate_hz: float = 0.0             # for the online filter; 0 = estimated from the data
    default_stance_s: float = DEFAULT_STANCE_S
    stance_history: int = 3
    max_stance_samples: int = 200000        # stance buffer bound (a longer stance ends partial)

    def __post_init__(self) -> None:
        checks.non_negative(self, "gate_n", "contact_threshold_n", "confirm_threshold_n")
        checks.positive(self, "available_cof")
        if not 0.0 < self.weight_acceptance_fraction <= 1.0:
            raise ValueError("weight_acceptance_fraction must be in (0, 1]")
        UnloadingGate(self.unloading_fraction)  # validates it
        self.event_config()  # validates the event thresholds

    @property
    def effective_gate_n(self) -> float:
        return gate_from_config(self.gate_n, self.gate_body_weight_fraction, self.body_weight_n)

    def event_config(self) -> GaitEventConfig:
        return GaitEventConfig(self.contact_threshold_n, self.confirm_threshold_n, self.min_swing_s,
                               self.min_stance_s, self.max_gap_s)

    def summarise(self, stance: Stance, t: NDArray[np.int64], rcof: NDArray[np.float64],
                  valid: NDArray[np.bool_], fz: NDArray[np.float64]) -> StepSummaryData:
        return summarise_stance(stance.step_index, stance.heel_strike_ns, stance.toe_off_ns, t, rcof, valid,
                                fz, self.available_cof, stance.partial, self.weight_acceptance_fraction,
                                self.slip_logistic_slope, self.slip_logistic_offset)


@dataclass
class RcofSample:
    stamp_ns: int
    valid: bool
    rcof: float
    normal_force_n: float
    shear_force_n: float
    stance_percent: float
    in_stance: bool
    fx_n: float
    fy_n: float


@dataclass
class RcofAlert:
    """RCOF above the available COF (SlipAlert TYPE_ONSET, SOURCE_RCOF)."""

    stamp_ns: int
    rcof: float
    available_cof: float
    confidence: float      # slip probability of this RCOF (steps.slip_probability)
    step_index: int
    sequence: int


@dataclass
class MonitorOutput:
    sample: RcofSample | None = None
    events: list[GaitEvent] = field(default_factory=list)
    step: StepSummaryData | None = None
    alert: RcofAlert | None = None


class RcofMonitor:
    """Per-foot streaming monitor; feed samples in time order with :meth:`update`."""

    def __init__(self, cfg: RcofMonitorConfig | None = None) -> None:
        self.cfg = cfg or RcofMonitorConfig()
        self.gate_n = self.cfg.effective_gate_n
        self._max_gap_ns = round(self.cfg.max_gap_s * 1e9)
        self.detector = GaitEventDetector(self.cfg.event_config())
        self.stance = StanceEstimator(self.cfg.default_stance_s, self.cfg.stance_history)
        self._buf: deque[tuple[int, float, bool, float]] = deque(
            maxlen=max(16, self.cfg.max_stance_samples))
        self._overflow = False
        self._bad_next = False
        self._prev_t: int | None = None
        self._armed = True
        self._alert_seq = 0
        self.unloading = UnloadingGate(self.cfg.unloading_fraction)
        self._filter: CausalLowpass | None = None
        self._rate_dts: list[float] = []
        self.counts = {"samples": 0, "dropped_nonfinite": 0, "dropped_time": 0, "saturated": 0,
                       "gaps": 0, "valid": 0, "steps": 0, "partial_steps": 0, "short_stances": 0,
                       "alerts": 0, "filter_errors": 0}

    def reconfigure(self) -> None:
        """Take up changed live fields of :attr:`cfg` (``LIVE_PARAMETERS``) from the next sample."""
        self.gate_n = self.cfg.effective_gate_n
        self.unloading.fraction = self.cfg.unloading_fraction

    # -- filter -------------------------------------------------------------------------------
    def _filtered(self, t_ns: int, f: tuple[float, float, float], gap: bool) -> tuple[float, float, float]:
        cfg = self.cfg
        if cfg.online_cutoff_hz <= 0:
            return f
        if self._filter is None:
            fs = cfg.sample_rate_hz
            if fs <= 0:
                if self._prev_t is not None and not gap:
                    self._rate_dts.append((t_ns - self._prev_t) * 1e-9)
                if len(self._rate_dts) < 16:
                    return f
                fs = 1.0 / float(np.median(self._rate_dts))
            try:
                self._filter = CausalLowpass(cfg.online_cutoff_hz, fs, cfg.filter_order)
            except ValueError:
                self.counts["filter_errors"] += 1
                cfg.online_cutoff_hz = 0.0  # cannot filter at this rate: run unfiltered (counted)
                return f
        if gap:
            self._filter.reset()
        y = self._filter(np.array(f))
        return float(y[0]), float(y[1]), float(y[2])

    # -- main entry -------------------------------------------------------------------------------
    def update(self, stamp_ns: int, fx_n: float, fy_n: float, fz_n: float) -> MonitorOutput:
        out = MonitorOutput()
        cfg = self.cfg
        t_ns = int(stamp_ns)
        if not (math.isfinite(fx_n) and math.isfinite(fy_n) and math.isfinite(fz_n)):
            self.counts["dropped_nonfinite"] += 1
            self._bad_next = True
            return out
        if self._prev_t is not None and t_ns <= self._prev_t:
            self.counts["dropped_time"] += 1
            self._bad_next = True
            return out
        self.counts["samples"] += 1
        gap = self._prev_t is not None and t_ns - self._prev_t > self._max_gap_ns
        if gap:
            self.counts["gaps"] += 1
        fx, fy, fz = self._filtered(t_ns, (fx_n, fy_n, fz_n), gap)
        self._prev_t = t_ns
        sat = cfg.saturation_n > 0 and max(abs(fx_n), abs(fy_n), abs(fz_n)) >= cfg.saturation_n
        if sat:
            self.counts["saturated"] += 1
        bad = self._bad_next or sat
        self._bad_next = False
        rcof, valid = rcof_gated(fx, fy, fz, self.gate_n)
        if sat:
            rcof, valid = 0.0, False
        if valid:
            self.counts["valid"] += 1
        was_contact = self.detector.in_contact
        events, done = self.detector.update(t_ns, fz, bad)
        out.events = events
        if done is not None:
            out.step = self._close(done)
        if self.detector.in_contact:
            if not was_contact or done is not None:   # a new contact: fresh buffer, alert armed
                self._buf.clear()
                self._overflow = False
                self._armed = True
                self.unloading.reset()
            if len(self._buf) == self._buf.maxlen:
                self._overflow = True
            self._buf.append((t_ns, rcof, valid, fz))
        in_stance = self.detector.in_stance
        pct = self.stance.percent(t_ns, self.detector.heel_strike_ns) if in_stance else 0.0
        shear = math.hypot(fx, fy)
        out.sample = RcofSample(t_ns, valid, rcof, fz, shear, pct, in_stance, fx, fy)
        # alert: RCOF at or above the available COF (rising edge, re-armed below a fraction of it), not
        # while the foot unloads at toe-off
        unloading = self.detector.in_contact and self.unloading.update(fz)
        if valid and at_or_above(rcof, cfg.available_cof) and self._armed and not unloading:
            self._armed = False
            self.counts["alerts"] += 1
            out.alert = RcofAlert(t_ns, rcof, cfg.available_cof,
                                  slip_probability(rcof, cfg.available_cof, cfg.slip_logistic_slope,
                                                   cfg.slip_logistic_offset),
                                  self.detector.step_index, self._alert_seq)
            self._alert_seq += 1
        elif not self._armed and valid and rcof < cfg.alert_rearm_fraction * cfg.available_cof:
            self._armed = True
        return out

    def _close(self, st: Stance) -> StepSummaryData | None:
        if self._overflow:
            st.partial = True
        if not st.long_enough:
            self.counts["short_stances"] += 1
            return None
        if self._buf:
            a = np.array([b[0] for b in self._buf], dtype=np.int64), np.array([b[1] for b in self._buf]), \
                np.array([b[2] for b in self._buf]), np.array([b[3] for b in self._buf])
        else:
            a = (np.zeros(0, dtype=np.int64), *(np.zeros(0),) * 3)
        step = self.cfg.summarise(st, *a)
        self.counts["steps"] += 1
        if st.partial:
            self.counts["partial_steps"] += 1
        else:
            self.stance.add_stance(step.stance_duration_s)
        return step

    def finish(self) -> MonitorOutput:
        """End of the record: flush a pending toe-off or an open (partial) stance."""
        events, done = self.detector.finish()
        out = MonitorOutput(events=events)
        if done is not None:
            out.step = self._close(done)
        return out
