"""Log-normal longitudinal terms of the normal-load model (SFI Sec. 3.1, Eq. 1).

L(x; mu, sigma) = 1 / (x sigma sqrt(2 pi)) exp(-(ln x - mu)^2 / (2 sigma^2)), 0 for x <= 0.
x in metres, mu in ln(m). The mode (peak) is at exp(mu - sigma^2), the median at exp(mu).
"""

from __future__ import annotations

import math

import numpy as np

SIGMA_MIN = 1e-3   # below this the density is a spike narrower than any grid: clamp


def lognormal_pdf(x_m: np.ndarray, mu: float, sigma: float) -> np.ndarray:
    """L(x; mu, sigma) [1/m]; exactly 0 for x <= 0 and for non-finite x (never NaN/Inf)."""
    x = np.asarray(x_m, dtype=float)
    s = max(float(sigma), SIGMA_MIN) if math.isfinite(sigma) else SIGMA_MIN
    out = np.zeros(x.shape)
    pos = np.isfinite(x) & (x > 0.0)
    if not math.isfinite(mu) or not np.any(pos):
        return out
    xp = x[pos]
    z = (np.log(xp) - mu) / s
    out[pos] = np.exp(-0.5 * z * z) / (xp * s * math.sqrt(2.0 * math.pi))
    return out


def mu_for_peak(peak_m: float, sigma: float) -> float:
    """Log-location mu whose density peaks at distance ``peak_m`` (mode = exp(mu - sigma^2))."""
    return math.log(max(peak_m, 1e-9)) + max(sigma, SIGMA_MIN) ** 2


def peak_of(mu: float, sigma: float) -> float:
    """Mode exp(mu - sigma^2) [m] of L(.; mu, sigma)."""
    return math.exp(mu - max(sigma, SIGMA_MIN) ** 2)


def longitudinal_profile(x_m: np.ndarray, length_m: float, heel_scale_n: float, heel_mu: float,
                         heel_sigma: float, toe_scale_n: float, toe_mu: float,
                         toe_sigma: float) -> np.ndarray:
    """f_nx(x) = s_H L(x; mu_H, sigma_H) + s_T L(l_s - x; mu_T, sigma_T) [N/m], x from C1."""
    x = np.asarray(x_m, dtype=float)
    return (heel_scale_n * lognormal_pdf(x, heel_mu, heel_sigma)
            + toe_scale_n * lognormal_pdf(length_m - x, toe_mu, toe_sigma))
