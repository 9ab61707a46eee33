"""numba twin of the forward model on the grid (SFI Sec. 3.1, Eq. 1-3) for one frame.

The same algorithms as :func:`~shoe_floor_ros.core.pressure.model.contact_mask`,
:meth:`PressureModelParams.coefficients_at`, :func:`~shoe_floor_ros.core.pressure.lognormal.
longitudinal_profile` and :func:`~shoe_floor_ros.core.pressure.model.evaluate_on_frame` (the NumPy
references), plus the totals and the COP the estimator reports: the contact mask from the
contour branches at the cell centres (one forced cell when the patch is smaller than a cell),
f_nx per column, a(x) interpolated between sections, g+ normalised per section, the whole field
scaled to the measured total force (uniform when the model integrates to 0).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from shoe_floor_ros.core.pressure.frame_numba import branches_at_nb
from shoe_floor_ros.core.pressure.lognormal import SIGMA_MIN
from shoe_floor_ros.core.pressure.model import _section_field_nb

INTERP_LINEAR = 0
INTERP_NEAREST = 1


@njit(cache=True, nogil=True)
def contact_mask_nb(px: np.ndarray, py: np.ndarray, x_rear: float, length: float, ox: float,
                    oy: float, cell: float, nx: int, ny: int,
                    ) -> tuple[np.ndarray, np.ndarray, bool]:
    """(mask (ny, nx), u (ny, nx), forced) of :func:`contact_mask`."""
    mask = np.zeros((ny, nx), np.bool_)
    u = np.empty((ny, nx))
    n_in = 0
    for ix in range(nx):
        x = ox + (ix + 0.5) * cell
        y_minus, y_plus = branches_at_nb(px, py, x)
        width = y_plus - y_minus
        inside_x = x >= x_rear and x <= x_rear + length and width > 0
        safe = width if width > 0 else 1.0
        for iy in range(ny):
            y = oy + (iy + 0.5) * cell
            u[iy, ix] = min(max(-1.0 + 2.0 * (y - y_minus) / safe, -1.0), 1.0)
            if inside_x and y >= y_minus and y <= y_plus:
                mask[iy, ix] = True
                n_in += 1
    forced = False
    if n_in == 0 and nx * ny > 0:
        cx = np.mean(px)
        cy = np.mean(py)
        ix = int(min(max((cx - ox) // cell, 0), nx - 1))
        iy = int(min(max((cy - oy) // cell, 0), ny - 1))
        mask[iy, ix] = True
        u[iy, ix] = 0.0
        forced = True
    return mask, u, forced


@njit(cache=True, nogil=True)
def _lognormal_nb(x: float, mu: float, sigma: float) -> float:
    """:func:`lognormal_pdf` at one x."""
    s = max(sigma, SIGMA_MIN) if np.isfinite(sigma) else SIGMA_MIN
    if not (np.isfinite(x) and x > 0.0 and np.isfinite(mu)):
        return 0.0
    z = (math.log(x) - mu) / s
    return math.exp(-0.5 * z * z) / (x * s * math.sqrt(2.0 * math.pi))


@njit(cache=True, nogil=True)
def coefficients_at_nb(sec_x: np.ndarray, coeffs: np.ndarray, default: np.ndarray, x: np.ndarray,
                       interpolation: int, out: np.ndarray) -> None:
    """a_0..a_N at each x into ``out`` (len(x), N+1): :meth:`PressureModelParams.coefficients_at`."""
    n_sec = sec_x.size
    nc = out.shape[1]
    if n_sec == 0:
        for i in range(x.size):
            out[i] = default
        return
    if n_sec == 1:
        for i in range(x.size):
            out[i] = coeffs[0]
        return
    order = np.empty(n_sec, np.int64)                # stable insertion argsort of sec_x
    for j in range(n_sec):
        i = j
        while i > 0 and sec_x[order[i - 1]] > sec_x[j]:
            order[i] = order[i - 1]
            i -= 1
        order[i] = j
    sx = sec_x[order]
    for i in range(x.size):
        xq = x[i]
        if interpolation == INTERP_NEAREST:
            idx = np.searchsorted(sx, xq)
            idx = min(max(idx, 1), n_sec - 1)
            pick = idx - 1 if (xq - sx[idx - 1]) <= (sx[idx] - xq) else idx
            out[i] = coeffs[order[pick]]
            continue
        # np.interp: held beyond the ends, exact at the nodes
        if xq <= sx[0]:
            out[i] = coeffs[order[0]]
            continue
        if xq >= sx[n_sec - 1]:
            out[i] = coeffs[order[n_sec - 1]]
            continue
        j = np.searchsorted(sx, xq, side="right") - 1
        if sx[j] == xq:
            out[i] = coeffs[order[j]]
            continue
        a, b = coeffs[order[j]], coeffs[order[j + 1]]
        for c in range(nc):
            slope = (b[c] - a[c]) / (sx[j + 1] - sx[j])
            out[i, c] = slope * (xq - sx[j]) + a[c]


@njit(cache=True, nogil=True)
def field_nb(px: np.ndarray, py: np.ndarray, x_rear: float, length: float, ox: float, oy: float,
             cell: float, nx: int, ny: int, mask: np.ndarray, u: np.ndarray, forced: bool,
             s_h: float, mu_h: float, sig_h: float, s_t: float, mu_t: float, sig_t: float,
             sec_x: np.ndarray, coeffs: np.ndarray, default: np.ndarray, interpolation: int,
             total_force: float) -> tuple[np.ndarray, float, bool, float, float, float, bool]:
    """Pressure [Pa] of ``evaluate_on_frame`` with ``total_force_n``, and what the estimator
    reports of it: ``(p, clamped_fraction, uniform_fallback, total, cop_x, cop_y, finite)``."""
    xc = np.empty(nx)
    f_nx = np.empty(nx)
    half = max(length, 0.0) * 0.5
    for ix in range(nx):
        xc[ix] = ox + (ix + 0.5) * cell
        xl = half if forced else max(xc[ix] - x_rear, 0.0)
        f = s_h * _lognormal_nb(xl, mu_h, sig_h) + s_t * _lognormal_nb(length - xl, mu_t, sig_t)
        f_nx[ix] = f if (np.isfinite(f) and f > 0) else 0.0
    ca = np.empty((nx, coeffs.shape[1]))
    coefficients_at_nb(sec_x, coeffs, default, xc, interpolation, ca)
    p, n_neg = _section_field_nb(u, mask, ca, f_nx, cell, True)
    n_in = 0
    s = 0.0
    for iy in range(ny):
        for ix in range(nx):
            s += p[iy, ix]
            if mask[iy, ix]:
                n_in += 1
    area = cell * cell
    s *= area
    uniform = False
    if s > 0 and np.isfinite(s):
        scale = total_force / s
        for iy in range(ny):
            for ix in range(nx):
                p[iy, ix] *= scale
    else:
        uniform = True
        v = total_force / (max(n_in, 1) * area)
        for iy in range(ny):
            for ix in range(nx):
                p[iy, ix] = v if mask[iy, ix] else 0.0
    psum = 0.0
    mx = 0.0
    my = 0.0
    finite = True
    for iy in range(ny):
        yc = oy + (iy + 0.5) * cell
        row = 0.0
        for ix in range(nx):
            v = p[iy, ix]
            if not np.isfinite(v):
                finite = False
            row += v
            mx += v * xc[ix]
        psum += row
        my += row * yc
    tot = psum * area
    finite = finite and np.isfinite(tot)
    cop_x = mx / psum if (finite and tot > 0) else 0.0
    cop_y = my / psum if (finite and tot > 0) else 0.0
    return p, n_neg / max(n_in, 1), uniform, tot, cop_x, cop_y, finite
