"""Gated required coefficient of friction (RCOF) of the total wrench.

RCOF = |F_shear| / F_z with F_shear = (F_x, F_y) the in-plane ground reaction on the shoe and F_z
the normal (vertical) force, SFI Sec. 1 and Sec. 4; MOS Sec. 1. The ratio is only
meaningful while the shoe carries load: below a normal-force gate (and for zero, negative or
non-finite input) the result is ``(0.0, False)`` -- never NaN, never inf.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: Default normal-force gate [N]: the RCOF definition used for the real-data checks
#: (shared/data/gait/README.txt: peak RCOF where F_z > 50 N); keeps the ratio from being
#: dominated by noise at the contact edges. See docs/rcof.md.
DEFAULT_GATE_N = 50.0


def rcof_gated(fx_n: float, fy_n: float, fz_n: float, gate_n: float = DEFAULT_GATE_N) -> tuple[float, bool]:
    """RCOF of one sample: ``(|F_shear| / F_z, True)`` if ``F_z >= gate_n``, else ``(0.0, False)``.

    Any non-finite component (NaN, inf) gives ``(0.0, False)``. ``gate_n`` is clamped to a tiny
    positive value so that F_z <= 0 is never inside the gate.
    """
    if not (math.isfinite(fx_n) and math.isfinite(fy_n) and math.isfinite(fz_n)):
        return 0.0, False
    gate = gate_n if (math.isfinite(gate_n) and gate_n > 1e-9) else 1e-9
    if fz_n < gate:
        return 0.0, False
    return math.hypot(fx_n, fy_n) / fz_n, True


def rcof_gated_array(
    fx_n: ArrayLike, fy_n: ArrayLike, fz_n: ArrayLike, gate_n: float | ArrayLike = DEFAULT_GATE_N
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Vectorised :func:`rcof_gated`: returns ``(rcof, valid)`` arrays; rcof is 0 where not valid."""
    fx = np.asarray(fx_n, dtype=np.float64)
    fy = np.asarray(fy_n, dtype=np.float64)
    fz = np.asarray(fz_n, dtype=np.float64)
    gate = np.maximum(np.nan_to_num(np.asarray(gate_n, dtype=np.float64), nan=1e-9), 1e-9)
    shear = np.hypot(fx, fy)
    with np.errstate(invalid="ignore"):
        valid = np.isfinite(shear) & np.isfinite(fz) & (fz >= gate)
    out = np.zeros(np.broadcast(fx, fy, fz).shape, dtype=np.float64)
    np.divide(shear, fz, out=out, where=valid)
    return out, valid


def gate_from_config(gate_n: float, gate_bw_fraction: float, body_weight_n: float) -> float:
    """Effective gate [N]: ``gate_bw_fraction * body_weight_n`` if both are > 0, else ``gate_n``."""
    if gate_bw_fraction > 0.0 and body_weight_n > 0.0:
        return float(gate_bw_fraction * body_weight_n)
    return float(gate_n)


COF_REL_TOL = 1e-9


def at_or_above(rcof: float, available_cof: float) -> bool:
    """RCOF >= ACOF, equality up to a relative 1e-9: a shear of exactly ACOF x F_z (Coulomb
    sliding) is at the friction limit, whatever the last bits of the division say."""
    return rcof >= available_cof * (1.0 - COF_REL_TOL)


class UnloadingGate:
    """Toe-off: true once F_z < ``fraction`` x the stance's peak F_z so far (0 = never).

    Late in stance a few newtons of noise on ~100 N swing the RCOF by 0.01 or more; a slip
    alert there is noise, not a hazard. Both alert emitters (slip predictor, RCOF monitor) use
    this gate for new alerts; call :meth:`reset` when the contact ends.
    """

    def __init__(self, fraction: float) -> None:
        if not (0.0 <= fraction < 1.0):
            raise ValueError(f"unloading_fraction must be in [0, 1), got {fraction}")
        self.fraction = fraction
        self.peak_fz_n = 0.0

    def reset(self) -> None:
        self.peak_fz_n = 0.0

    def update(self, fz_n: float) -> bool:
        """Feed one sample's (finite) F_z; True while the foot unloads below the fraction."""
        self.peak_fz_n = max(self.peak_fz_n, fz_n)
        return fz_n < self.fraction * self.peak_fz_n
