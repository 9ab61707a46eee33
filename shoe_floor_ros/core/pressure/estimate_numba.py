"""The whole per-frame normal-load estimate in one numba call (SFI Sec. 3.1, Eq. 1-3).

For validated input (finite wrench in range, F_z above the contact threshold, a valid contour):
contact frame, the lateral fit per section (:mod:`.lateral_numba`), the longitudinal fit
(:func:`~shoe_floor_ros.core.pressure.longitudinal_fit.lm_points_nb`, warm start and cold restart as
``PressureEstimator._fit_longitudinal``), the field on the grid, its total and COP
(:mod:`.field_numba`). The NumPy reference is ``PressureEstimator`` with ``use_numba = False``;
``test/test_pressure_numba.py`` checks the two agree.

Scalars come back in ``info`` (indices ``INFO_*``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from shoe_floor_ros.core.pressure.field_numba import contact_mask_nb, field_nb
from shoe_floor_ros.core.pressure.lateral_numba import lateral_nb
from shoe_floor_ros.core.pressure.longitudinal_fit import (
    decode_theta_nb,
    fit_points_nb,
    lm_points_nb,
)

STATUS_OK = 0
STATUS_NON_FINITE_FIELD = 1
STATUS_SINGULAR = 2

(INFO_STATUS, INFO_TOTAL, INFO_COP_X, INFO_COP_Y, INFO_COP_MEAS_X, INFO_COP_MEAS_Y, INFO_LENGTH,
 INFO_S_H, INFO_S_T, INFO_MU_H, INFO_MU_T, INFO_SIGMA, INFO_CLAMPED, INFO_ITERATIONS, INFO_USED,
 INFO_DROPPED, INFO_UNDER, INFO_FORCED, INFO_UNIFORM, INFO_NO_SPLIT) = range(20)
N_INFO = 20


@njit(cache=True, nogil=True)
def estimate_frame_nb(px: np.ndarray, py: np.ndarray, ox: float, oy: float, heading: float,
                      fz: float, mx: float, my: float, heel: float, toe: float,
                      unit_x: np.ndarray, unit_y: np.ndarray, force: np.ndarray,
                      status: np.ndarray, section_index: np.ndarray,
                      gox: float, goy: float, cell: float, nx: int, ny: int,
                      a_p: np.ndarray, z_basis: np.ndarray, default_coeffs: np.ndarray,
                      reg: float, refinements: int, max_abs_force: float,
                      interpolation: int,
                      free: np.ndarray, prior: np.ndarray, default_theta: np.ndarray, warm: bool,
                      max_iterations: int, step_tolerance: float, restart_cost: float,
                      cop_tol: float, prior_w: float, sigma_min: float, sigma_max: float,
                      tie: bool, margin: float, info: np.ndarray,
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """One frame; returns ``(p, mask, sec_x, coeffs, theta)`` and fills ``info``."""
    info[:] = 0.0
    x_rear = px.min()
    length = px.max() - x_rear
    c, s = math.cos(heading), math.sin(heading)
    dx = -my / fz - ox
    dy = mx / fz - oy
    cop_mx = c * dx + s * dy
    cop_my = -s * dx + c * dy
    info[INFO_COP_MEAS_X] = cop_mx
    info[INFO_COP_MEAS_Y] = cop_my
    info[INFO_LENGTH] = length
    # ---- lateral (Eq. 2)
    sec_x, coeffs, q, q_ok, under, used, dropped, ok = lateral_nb(
        unit_x, unit_y, force, status, section_index, px, py, ox, oy, heading, x_rear, length,
        max_abs_force, a_p, z_basis, reg, refinements)
    info[INFO_USED] = used
    info[INFO_DROPPED] = dropped
    info[INFO_UNDER] = under.sum()
    mask, u, forced = contact_mask_nb(px, py, x_rear, length, gox, goy, cell, nx, ny)
    theta = prior.copy()
    if not ok:
        info[INFO_STATUS] = STATUS_SINGULAR
        return np.zeros((ny, nx)), mask, sec_x, coeffs, theta
    # ---- longitudinal (Eq. 1)
    s_h = max(heel, 0.0)
    s_t = max(toe, 0.0)
    if s_h + s_t <= 0.0:
        s_h = s_t = 0.5 * fz
        info[INFO_NO_SPLIT] = 1.0
    nk = 0
    for k in range(q_ok.size):
        if q_ok[k]:
            nk += 1
    xk = np.empty(nk)
    qk = np.empty(nk)
    nk = 0
    qmax = -np.inf
    for k in range(q_ok.size):
        if q_ok[k]:
            xk[nk] = sec_x[k] - x_rear
            qk[nk] = q[k]
            qmax = max(qmax, q[k])
            nk += 1
    qmax = qmax if (nk and qmax > 0) else 0.0
    xcol = np.empty(nx)
    wcol = np.empty(nx)
    for ix in range(nx):
        xcol[ix] = max(gox + (ix + 0.5) * cell - x_rear, 0.0)
        n = 0
        for iy in range(ny):
            if mask[iy, ix]:
                n += 1
        wcol[ix] = float(n) if forced else (1.0 if n > 0 else 0.0)
    iters = 0
    if free.size:
        args_cop = cop_mx - x_rear
        pts = fit_points_nb(xk, qmax, xcol, wcol, length)
        theta, cost, iters = lm_points_nb(prior.copy(), max_iterations, step_tolerance, free,
                                          prior, length, s_h, s_t, pts, qk, qmax, args_cop,
                                          cop_tol, prior_w, sigma_min, sigma_max, tie, margin)
        if warm and cost > restart_cost:
            t2, c2, i2 = lm_points_nb(default_theta.copy(), max_iterations, step_tolerance,
                                      free, prior, length, s_h, s_t, pts, qk, qmax, args_cop,
                                      cop_tol, prior_w, sigma_min, sigma_max, tie, margin)
            iters += i2
            if c2 < cost:
                theta = t2
    info[INFO_ITERATIONS] = iters
    mu_h, mu_t, sig = decode_theta_nb(theta[0], theta[1], theta[2], length, sigma_min,
                                      sigma_max, tie, margin)
    info[INFO_S_H] = s_h
    info[INFO_S_T] = s_t
    info[INFO_MU_H] = mu_h
    info[INFO_MU_T] = mu_t
    info[INFO_SIGMA] = sig
    # ---- the field on the grid, its total and COP
    p, clamped, uniform, tot, cop_x, cop_y, finite = field_nb(
        px, py, x_rear, length, gox, goy, cell, nx, ny, mask, u, forced, s_h, mu_h, sig, s_t,
        mu_t, sig, sec_x, coeffs, default_coeffs, interpolation, fz)
    info[INFO_STATUS] = STATUS_OK if finite else STATUS_NON_FINITE_FIELD
    info[INFO_TOTAL] = tot
    info[INFO_COP_X] = cop_x
    info[INFO_COP_Y] = cop_y
    info[INFO_CLAMPED] = clamped
    info[INFO_FORCED] = forced
    info[INFO_UNIFORM] = uniform
    return p, mask, sec_x, coeffs, theta
