"""Longitudinal fit of the normal-load model (SFI Sec. 3.1, Eq. 1): heel and toe peak
locations and sigma from the section loads and the measured COP.

theta = (t_H, t_T, t_sigma), unconstrained; :func:`decode_theta` maps it to the log-normal
parameters (peaks kept inside the patch by a sigmoid, sigma in [sigma_min, sigma_max]).
:func:`longitudinal_residuals` / :func:`lm_numpy` are the NumPy reference of the numba
:func:`residuals_nb` / :func:`lm_nb` (same algorithm; the tests check they agree).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numba import njit

from shoe_floor_ros.core.pressure.lognormal import SIGMA_MIN


def decode_theta(t0: float, t1: float, t2: float, length: float, sigma_min: float,
                sigma_max: float, tie: bool, margin: float) -> tuple[float, float, float]:
    """theta -> (mu_H, mu_T, sigma): peaks x = l (m + (1 - 2 m) sigmoid(t)), m = margin."""
    sig = sigma_min + (sigma_max - sigma_min) / (1.0 + math.exp(-t2))
    ls = max(length, 1e-6)
    span = 1.0 - 2.0 * margin
    x_h = max(ls * (margin + span / (1.0 + math.exp(-t0))), 1e-9)
    d_t = max(ls - ls * (margin + span / (1.0 + math.exp(-t1))), 1e-9)
    if tie:     # x_H + x_T = l_s  <=>  heel peak from C1 = toe peak from C2
        d_t = x_h
    return math.log(x_h) + sig * sig, math.log(d_t) + sig * sig, sig


#: the same function compiled, for the numba kernels (one definition serves both paths)
decode_theta_nb = njit(cache=True, nogil=True)(decode_theta)


def lm_numpy(kern: Callable[..., np.ndarray], args: tuple[object, ...], theta: np.ndarray,
             free: list[int], max_iterations: int,
             step_tolerance: float) -> tuple[np.ndarray, float, int]:
    """Damped Gauss-Newton (Levenberg-Marquardt) with a forward-difference Jacobian; NumPy
    reference of :func:`lm_nb`. ``kern(theta_batch, *args)`` returns the residual rows."""
    lam = 1e-2
    r = kern(theta[None, :], *args)[0]
    cost = float(r @ r)
    h = 1e-6
    it = 0
    for it in range(1, max_iterations + 1):   # noqa: B007 - iteration count is returned
        pert = np.repeat(theta[None, :], len(free), axis=0)
        pert[np.arange(len(free)), free] += h
        rp = kern(pert, *args)
        J = ((rp - r[None, :]) / h).T                     # (R, p)
        A = J.T @ J
        g = J.T @ r
        # Gauss-Newton predicted gain ~ g^T A^-1 g: nothing left to gain -> converged
        if float(g @ np.linalg.solve(A + 1e-12 * np.eye(len(free)), g)) < 1e-10 * (1.0 + cost):
            break
        improved = False
        step = np.zeros(len(free))
        gain = 0.0
        for _ in range(6):
            step = np.linalg.solve(A + lam * np.diag(np.diag(A) + 1e-9), -g)
            cand = theta.copy()
            cand[free] += np.clip(step, -2.0, 2.0)
            rc = kern(cand[None, :], *args)[0]
            cc = float(rc @ rc)
            if math.isfinite(cc) and cc < cost:
                gain = cost - cc
                theta, r, cost, lam = cand, rc, cc, max(lam / 3.0, 1e-6)
                improved = True
                break
            lam *= 10.0
        if (not improved or float(np.max(np.abs(step))) < step_tolerance
                or gain < 1e-9 * (1.0 + cost)):
            break
    return theta, cost, it


def longitudinal_residuals(th: np.ndarray, free: np.ndarray, prior: np.ndarray, length: float,
                           s_h: float, s_t: float, xk: np.ndarray, qk: np.ndarray, qmax: float,
                           xcol: np.ndarray, wcol: np.ndarray, cop_meas: float, cop_tol: float,
                           prior_w: float, sigma_min: float, sigma_max: float,
                           tie: bool, margin: float) -> np.ndarray:
    """Residuals of the longitudinal fit for a batch of theta (B, 3) -> (B, R). NumPy reference.

    r = [(c f_nx(x_k) - q_k) / q_max (k = 1..n, c the best common scale; only if q_max > 0),
         (COP_x(model) - COP_x(measured)) / cop_tol, prior_w (theta_free - prior_free)].
    COP_x(model) is the f_nx-weighted mean of the in-contact grid columns, which is exactly the
    COP x of the field the model then puts on the grid (each column carries f_nx(x) c).
    """
    out = np.empty((th.shape[0], (xk.size if qmax > 0 else 0) + 1 + free.size))
    for b in range(th.shape[0]):
        mu_h, mu_t, sig = decode_theta(th[b, 0], th[b, 1], th[b, 2], length, sigma_min,
                                      sigma_max, tie, margin)
        fk = s_h * _lnpdf(xk, mu_h, sig) + s_t * _lnpdf(length - xk, mu_t, sig)
        fc = (s_h * _lnpdf(xcol, mu_h, sig) + s_t * _lnpdf(length - xcol, mu_t, sig)) * wcol
        j = 0
        if qmax > 0:
            den = float(fk @ fk)
            c = float(fk @ qk) / den if den > 0 else 0.0
            out[b, :xk.size] = (c * fk - qk) / qmax
            j = xk.size
        tot = float(fc.sum())
        cop = float(fc @ xcol) / tot if tot > 0 else 0.5 * length
        out[b, j] = (cop - cop_meas) / cop_tol
        out[b, j + 1:] = prior_w * (th[b, free] - prior[free])
    return out


@njit(cache=True, nogil=True)
def lm_nb(theta: np.ndarray, max_iterations: int, step_tolerance: float, free: np.ndarray,
          prior: np.ndarray, length: float, s_h: float, s_t: float, xk: np.ndarray,
          qk: np.ndarray, qmax: float, xcol: np.ndarray, wcol: np.ndarray, cop_meas: float,
          cop_tol: float, prior_w: float, sigma_min: float, sigma_max: float, tie: bool,
          margin: float) -> tuple[np.ndarray, float, int]:
    """numba twin of :func:`lm_numpy` (same steps, same stopping rules); the residuals as
    :func:`residuals_nb`, through :func:`fit_points_nb` / :func:`lm_points_nb`."""
    pts = fit_points_nb(xk, qmax, xcol, wcol, length)
    return lm_points_nb(theta, max_iterations, step_tolerance, free, prior, length, s_h, s_t,
                        pts, qk, qmax, cop_meas, cop_tol, prior_w, sigma_min, sigma_max, tie,
                        margin)


@njit(cache=True, nogil=True)
def fit_points_nb(xk: np.ndarray, qmax: float, xcol: np.ndarray, wcol: np.ndarray,
                  length: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                          np.ndarray, int]:
    """The points the residuals evaluate f_nx at, with what does not depend on theta:
    ``(x, l_s - x, log x, log(l_s - x), weight, n_sections)``: the sections (if q_max > 0)
    then the columns with a non-zero weight, in :func:`residuals_nb`'s order (logs 0 where
    the argument is <= 0, never used there)."""
    nk = xk.size if qmax > 0 else 0
    n = nk
    for i in range(xcol.size):
        if wcol[i] != 0:
            n += 1
    x = np.empty(n)
    w = np.ones(n)
    for k in range(nk):
        x[k] = xk[k]
    j = nk
    for i in range(xcol.size):
        if wcol[i] != 0:
            x[j] = xcol[i]
            w[j] = wcol[i]
            j += 1
    xt = np.empty(n)
    lx = np.zeros(n)
    lxt = np.zeros(n)
    for i in range(n):
        xt[i] = length - x[i]
        if x[i] > 0:
            lx[i] = math.log(x[i])
        if xt[i] > 0:
            lxt[i] = math.log(xt[i])
    return x, xt, lx, lxt, w, nk


@njit(cache=True, nogil=True)
def _terms_nb(x: np.ndarray, lx: np.ndarray, mu: float, s: float, scale: float, inv: float,
              out: np.ndarray) -> None:
    """One log-normal term of :func:`_longitudinal_nb` at every point (where x > 0)."""
    for i in range(x.size):
        if x[i] > 0:
            z = (lx[i] - mu) / s
            out[i] = scale * math.exp(-0.5 * z * z) * inv / (x[i] * s)


@njit(cache=True, nogil=True)
def _rows_nb(th: np.ndarray, x: np.ndarray, xt: np.ndarray, w: np.ndarray, nk: int,
             heel: np.ndarray, toe: np.ndarray, qk: np.ndarray, qmax: float, length: float,
             cop_meas: float, cop_tol: float, prior_w: float, free: np.ndarray,
             prior: np.ndarray, out: np.ndarray) -> None:
    """The residual rows of :func:`residuals_nb` for one theta from its heel and toe terms."""
    num = 0.0
    den = 0.0
    for k in range(nk):
        f = 0.0
        if x[k] > 0:
            f += heel[k]
        if xt[k] > 0:
            f += toe[k]
        out[k] = f
        num += f * qk[k]
        den += f * f
    c = num / den if den > 0 else 0.0
    for k in range(nk):
        out[k] = (c * out[k] - qk[k]) / qmax
    tot = 0.0
    mom = 0.0
    for i in range(nk, x.size):
        f = 0.0
        if x[i] > 0:
            f += heel[i]
        if xt[i] > 0:
            f += toe[i]
        f = f * w[i]
        tot += f
        mom += f * x[i]
    cop = mom / tot if tot > 0 else 0.5 * length
    out[nk] = (cop - cop_meas) / cop_tol
    for j in range(free.size):
        out[nk + 1 + j] = prior_w * (th[free[j]] - prior[free[j]])


@njit(cache=True, nogil=True)
def _residual_nb(th: np.ndarray, free: np.ndarray, prior: np.ndarray, length: float,
                 s_h: float, s_t: float, pts: tuple[np.ndarray, np.ndarray, np.ndarray,
                                                      np.ndarray, np.ndarray, int],
                 qk: np.ndarray, qmax: float, cop_meas: float, cop_tol: float, prior_w: float,
                 sigma_min: float, sigma_max: float, tie: bool, margin: float,
                 base: np.ndarray, heel_b: np.ndarray, toe_b: np.ndarray, heel: np.ndarray,
                 toe: np.ndarray, out: np.ndarray) -> tuple[float, float, float]:
    """The residual rows of one theta into ``out``, its terms into ``heel`` / ``toe``; a term
    whose parameters equal ``base`` (mu_H, mu_T, s of ``heel_b`` / ``toe_b``) is copied, not
    recomputed (the same function of the same numbers). Returns theta's (mu_H, mu_T, s)."""
    x, xt, lx, lxt, w, nk = pts
    inv = 1.0 / math.sqrt(2.0 * math.pi)
    mu_h, mu_t, sig = decode_theta_nb(th[0], th[1], th[2], length, sigma_min, sigma_max, tie,
                                      margin)
    s = max(sig, 1e-3)
    if mu_h == base[0] and s == base[2]:
        heel[:] = heel_b
    else:
        _terms_nb(x, lx, mu_h, s, s_h, inv, heel)
    if mu_t == base[1] and s == base[2]:
        toe[:] = toe_b
    else:
        _terms_nb(xt, lxt, mu_t, s, s_t, inv, toe)
    _rows_nb(th, x, xt, w, nk, heel, toe, qk, qmax, length, cop_meas, cop_tol, prior_w, free,
             prior, out)
    return mu_h, mu_t, s


@njit(cache=True, nogil=True)
def residuals_terms_nb(th: np.ndarray, free: np.ndarray, prior: np.ndarray, length: float,
                       s_h: float, s_t: float, xk: np.ndarray, qk: np.ndarray, qmax: float,
                       xcol: np.ndarray, wcol: np.ndarray, cop_meas: float, cop_tol: float,
                       prior_w: float, sigma_min: float, sigma_max: float, tie: bool,
                       margin: float) -> np.ndarray:
    """:func:`residuals_nb` the way :func:`lm_points_nb` evaluates it (each theta after the
    first reusing the first's terms where its parameters allow); must equal it bit for bit."""
    pts = fit_points_nb(xk, qmax, xcol, wcol, length)
    n = pts[0].size
    nk = pts[5]
    out = np.empty((th.shape[0], nk + 1 + free.size))
    base = np.full(3, np.nan)
    heel_b = np.zeros(n)
    toe_b = np.zeros(n)
    heel = np.zeros(n)
    toe = np.zeros(n)
    for b in range(th.shape[0]):
        mu = _residual_nb(th[b], free, prior, length, s_h, s_t, pts, qk, qmax, cop_meas,
                          cop_tol, prior_w, sigma_min, sigma_max, tie, margin, base, heel_b,
                          toe_b, heel, toe, out[b])
        if b == 0:
            base[0], base[1], base[2] = mu
            heel_b[:] = heel
            toe_b[:] = toe
    return out


@njit(cache=True, nogil=True)
def lm_points_nb(theta: np.ndarray, max_iterations: int, step_tolerance: float,
                 free: np.ndarray, prior: np.ndarray, length: float, s_h: float, s_t: float,
                 pts: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, int],
                 qk: np.ndarray, qmax: float, cop_meas: float, cop_tol: float, prior_w: float,
                 sigma_min: float, sigma_max: float, tie: bool,
                 margin: float) -> tuple[np.ndarray, float, int]:
    """:func:`lm_nb` on the points of :func:`fit_points_nb`: the perturbed rows of the
    Jacobian reuse the current theta's heel or toe term when their step leaves it unchanged."""
    p = free.size
    n = pts[0].size
    nrow = pts[5] + 1 + p
    th = theta.copy()
    lam = 1e-2
    # the current theta's terms (base) and the ones being evaluated
    base = np.full(3, np.nan)
    heel_b = np.zeros(n)
    toe_b = np.zeros(n)
    heel = np.zeros(n)
    toe = np.zeros(n)
    r = np.empty(nrow)
    mu = _residual_nb(th, free, prior, length, s_h, s_t, pts, qk, qmax, cop_meas, cop_tol,
                      prior_w, sigma_min, sigma_max, tie, margin, base, heel_b, toe_b, heel,
                      toe, r)
    base[0], base[1], base[2] = mu
    heel_b, heel = heel, heel_b
    toe_b, toe = toe, toe_b
    cost = float(np.dot(r, r))
    h = 1e-6
    it = 0
    for it in range(1, max_iterations + 1):  # noqa: B007 - returned
        rp = np.empty((p, nrow))
        for j in range(p):
            pert = th.copy()
            pert[free[j]] += h
            _residual_nb(pert, free, prior, length, s_h, s_t, pts, qk, qmax, cop_meas,
                         cop_tol, prior_w, sigma_min, sigma_max, tie, margin, base, heel_b,
                         toe_b, heel, toe, rp[j])
        J = np.empty((r.size, p))
        for j in range(p):
            J[:, j] = (rp[j] - r) / h
        A = J.T @ J
        g = J.T @ r
        Ar = A + 1e-12 * np.eye(p)
        if float(np.dot(g, np.linalg.solve(Ar, g))) < 1e-10 * (1.0 + cost):
            break
        improved = False
        step: np.ndarray = np.zeros(p)
        gain = 0.0
        for _ in range(6):
            D = A.copy()
            for j in range(p):
                D[j, j] += lam * (A[j, j] + 1e-9)
            step = np.linalg.solve(D, -g)
            cand = th.copy()
            for j in range(p):
                cand[free[j]] += min(max(step[j], -2.0), 2.0)
            rc = np.empty(nrow)
            mu = _residual_nb(cand, free, prior, length, s_h, s_t, pts, qk, qmax, cop_meas,
                              cop_tol, prior_w, sigma_min, sigma_max, tie, margin, base,
                              heel_b, toe_b, heel, toe, rc)
            cc = float(np.dot(rc, rc))
            if np.isfinite(cc) and cc < cost:
                gain = cost - cc
                th, r, cost = cand, rc, cc
                base[0], base[1], base[2] = mu
                heel_b, heel = heel, heel_b
                toe_b, toe = toe, toe_b
                lam = max(lam / 3.0, 1e-6)
                improved = True
                break
            lam *= 10.0
        if (not improved) or np.max(np.abs(step)) < step_tolerance or gain < 1e-9 * (1.0 + cost):
            break
    return th, cost, it


def _lnpdf(x: np.ndarray, mu: float, sigma: float) -> np.ndarray:
    """Log-normal density, 0 for x <= 0 (the fit's twin of lognormal_pdf)."""
    s = max(sigma, SIGMA_MIN)
    pos = x > 0
    xs = np.where(pos, x, 1.0)
    z = (np.log(xs) - mu) / s
    return np.where(pos, np.exp(-0.5 * z * z) / (xs * s * math.sqrt(2 * math.pi)), 0.0)


@njit(cache=True, nogil=True)
def _longitudinal_nb(x: float, length: float, mu_h: float, mu_t: float, s: float, s_h: float,
                     s_t: float, inv: float) -> float:
    """f_nx(x) of Eq. 1: heel log-normal at x plus toe log-normal at l_s - x (0 where <= 0)."""
    f = 0.0
    if x > 0:
        z = (math.log(x) - mu_h) / s
        f += s_h * math.exp(-0.5 * z * z) * inv / (x * s)
    xt = length - x
    if xt > 0:
        z = (math.log(xt) - mu_t) / s
        f += s_t * math.exp(-0.5 * z * z) * inv / (xt * s)
    return f


@njit(cache=True, nogil=True)
def residuals_nb(th: np.ndarray, free: np.ndarray, prior: np.ndarray, length: float, s_h: float,
                 s_t: float, xk: np.ndarray, qk: np.ndarray, qmax: float, xcol: np.ndarray,
                 wcol: np.ndarray, cop_meas: float, cop_tol: float, prior_w: float,
                 sigma_min: float, sigma_max: float, tie: bool, margin: float) -> np.ndarray:
    """numba twin of :func:`longitudinal_residuals` (same algorithm, loops)."""
    nk = xk.size if qmax > 0 else 0
    out = np.empty((th.shape[0], nk + 1 + free.size))
    inv = 1.0 / math.sqrt(2.0 * math.pi)
    for b in range(th.shape[0]):
        mu_h, mu_t, sig = decode_theta_nb(th[b, 0], th[b, 1], th[b, 2], length, sigma_min,
                                          sigma_max, tie, margin)
        s = max(sig, 1e-3)
        num = 0.0
        den = 0.0
        for k in range(nk):
            f = _longitudinal_nb(xk[k], length, mu_h, mu_t, s, s_h, s_t, inv)
            out[b, k] = f
            num += f * qk[k]
            den += f * f
        c = num / den if den > 0 else 0.0
        for k in range(nk):
            out[b, k] = (c * out[b, k] - qk[k]) / qmax
        tot = 0.0
        mom = 0.0
        for i in range(xcol.size):
            if wcol[i] == 0:
                continue
            x = xcol[i]
            f = _longitudinal_nb(x, length, mu_h, mu_t, s, s_h, s_t, inv) * wcol[i]
            tot += f
            mom += f * x
        cop = mom / tot if tot > 0 else 0.5 * length
        out[b, nk] = (cop - cop_meas) / cop_tol
        for j in range(free.size):
            out[b, nk + 1 + j] = prior_w * (th[b, free[j]] - prior[free[j]])
    return out
