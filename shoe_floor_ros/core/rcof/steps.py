"""Per-step RCOF summary and the slip-probability model.

For each stance (heel strike HS to toe-off TO), over the samples inside the normal-force gate:

- ``peak_rcof_weight_acceptance``: peak RCOF for ``t <= HS + wa_fraction * (TO - HS)`` (weight
  acceptance, first 30 % of stance by default; the phase where heel slips start, MOS Sec. 1);
- ``peak_rcof_stance``: peak RCOF over the whole stance; both with their time from HS;
- ``margin = available_cof - peak_rcof_stance`` (> 0: the floor offers more friction than used);
- ``slip_probability``: logistic model of slip vs required minus available friction

      P(slip) = 1 / (1 + exp(-k * (RCOF_peak,WA - ACOF - offset)))

  The slope ``k = ln(1.7) / 0.01 = 53.06`` per unit COF is from the literature: Beschorner, Albert &
  Redfern (2016), "Required coefficient of friction during level walking is predictive of slipping",
  Gait & Posture 48:256-260 -- logistic regression of slip outcome on RCOF under a contaminant with
  RCOF close to the ACOF; an RCOF increase of 0.01 multiplied the odds of slipping by 1.7. That slip
  probability rises with RCOF and falls with ACOF, i.e. depends on RCOF - ACOF, is the model of
  Hanson, Redfern & Mazumdar (1999), Ergonomics 42(12):1619-1633 (MOS ref. 2), and the use of
  peak RCOF in weight acceptance follows Burnfield & Powers (2006), Ergonomics 49(10):982-995. The
  centring (P = 0.5 at RCOF = ACOF, ``offset = 0``) is this project's choice: the friction
  criterion "slip when demand exceeds capacity" (SFI Sec. 4); it is configurable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

#: Logistic slope [1/COF]: odds ratio 1.7 per 0.01 RCOF (Beschorner et al. 2016).
SLIP_LOGISTIC_SLOPE = math.log(1.7) / 0.01


def slip_probability(rcof: float, available_cof: float, slope: float = SLIP_LOGISTIC_SLOPE,
                     offset: float = 0.0) -> float:
    """Logistic slip probability of peak RCOF against the available COF (see module docstring)."""
    z = slope * (rcof - available_cof - offset)
    if not math.isfinite(z):
        return 0.0 if (z < 0 or math.isnan(z)) else 1.0
    if z >= 0:
        return 1.0 / (1.0 + math.exp(-z))
    ez = math.exp(z)
    return ez / (1.0 + ez)


@dataclass
class StepSummaryData:
    """Summary of one stance (heel strike, toe-off: stamps [ns]; durations [s])."""

    step_index: int
    heel_strike_ns: int
    toe_off_ns: int
    stance_duration_s: float
    peak_rcof_weight_acceptance: float
    peak_rcof_weight_acceptance_time_s: float   # from heel strike
    peak_rcof_stance: float
    peak_rcof_stance_time_s: float              # from heel strike
    peak_normal_force_n: float
    available_cof: float
    margin: float
    slip_probability: float
    partial: bool
    n_valid: int

    @property
    def peak_rcof_stance_percent(self) -> float:
        d = self.stance_duration_s
        return 100.0 * self.peak_rcof_stance_time_s / d if d > 0 else 0.0

    @property
    def peak_rcof_weight_acceptance_percent(self) -> float:
        d = self.stance_duration_s
        return 100.0 * self.peak_rcof_weight_acceptance_time_s / d if d > 0 else 0.0


def _peak(t: NDArray[np.int64], r: NDArray[np.float64], mask: NDArray[np.bool_],
          hs: int) -> tuple[float, float]:
    """(peak, its time from ``hs`` [s])."""
    if not mask.any():
        return 0.0, 0.0
    idx = np.flatnonzero(mask)
    i = idx[int(np.argmax(r[idx]))]
    return float(r[i]), float(int(t[i]) - hs) * 1e-9


def summarise_stance(step_index: int, heel_strike_ns: int, toe_off_ns: int,
                     stamp_ns: NDArray[np.int64], rcof: NDArray[np.float64], valid: NDArray[np.bool_],
                     fz_n: NDArray[np.float64], available_cof: float, partial: bool,
                     wa_fraction: float = 0.30, slip_slope: float = SLIP_LOGISTIC_SLOPE,
                     slip_offset: float = 0.0) -> StepSummaryData:
    """Peaks and slip probability of one stance from its samples (any superset of the stance)."""
    t = np.asarray(stamp_ns, dtype=np.int64)
    hs, to = int(heel_strike_ns), int(toe_off_ns)
    r = np.asarray(rcof, dtype=np.float64)
    v = np.asarray(valid, dtype=bool)
    fz = np.asarray(fz_n, dtype=np.float64)
    inside = (t >= hs) & (t <= to)
    dur_ns = to - hs
    in_gate = inside & v
    wa = in_gate & (t - hs <= wa_fraction * dur_ns)
    p_wa, t_wa = _peak(t, r, wa, hs)
    p_st, t_st = _peak(t, r, in_gate, hs)
    fz_in = fz[inside]
    peak_fz = float(np.max(fz_in)) if len(fz_in) else 0.0
    return StepSummaryData(
        step_index, hs, to, dur_ns * 1e-9, p_wa, t_wa, p_st, t_st,
        peak_fz, float(available_cof), float(available_cof - p_st),
        slip_probability(p_wa, available_cof, slip_slope, slip_offset), bool(partial), int(in_gate.sum()))
