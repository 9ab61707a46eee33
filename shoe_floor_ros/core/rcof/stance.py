"""Stance percentage S: 0 % at heel strike, 100 % at toe-off (SFI Sec. 4).

Online the toe-off is not known yet, so S is estimated from the durations of previous complete
stances (median of the last ``history`` ones; ``default_stance_s`` before any); offline S is exact.
"""

from __future__ import annotations

from collections import deque

import numpy as np
from numpy.typing import NDArray

#: Default stance duration before any complete stance was seen [s]: about 60 % of a 1.1 s gait
#: cycle, typical of level walking at a self-selected speed.
DEFAULT_STANCE_S = 0.65


class StanceEstimator:
    """Online stance-% estimate from the median of previous complete stance durations."""

    def __init__(self, default_stance_s: float = DEFAULT_STANCE_S, history: int = 3) -> None:
        self.default_stance_s = float(default_stance_s) if default_stance_s > 0 else DEFAULT_STANCE_S
        self._durations: deque[float] = deque(maxlen=max(1, int(history)))
        self._expected_s = self.default_stance_s

    @property
    def expected_stance_s(self) -> float:
        """The median of the stances kept (computed when one is added, not per sample: at 1 kHz
        NumPy's median per sample was 2 % of the fused chain's reader thread)."""
        return self._expected_s

    def add_stance(self, duration_s: float) -> None:
        """Record a complete (non-partial) stance duration."""
        if np.isfinite(duration_s) and duration_s > 0:
            self._durations.append(float(duration_s))
            self._expected_s = float(np.median(self._durations))

    def percent(self, stamp_ns: int, heel_strike_ns: int) -> float:
        """Estimated S at ``stamp_ns`` of a stance that began at ``heel_strike_ns``, clamped to 0..100."""
        s = 100.0 * (stamp_ns - heel_strike_ns) * 1e-9 / self.expected_stance_s
        return float(min(max(s, 0.0), 100.0))


def exact_stance_percent(stamp_ns: NDArray[np.int64], heel_strike_ns: int,
                         toe_off_ns: int) -> NDArray[np.float64]:
    """Exact S (offline) for samples [ns stamps] of one stance, clamped to 0..100."""
    dur = toe_off_ns - heel_strike_ns
    t = np.asarray(stamp_ns, dtype=np.int64)
    if not dur > 0:
        return np.zeros(len(t))
    return np.clip(100.0 * (t - heel_strike_ns) / dur, 0.0, 100.0)
