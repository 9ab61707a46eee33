"""numba twin of the lateral fit per section (SFI Sec. 3.1, Eq. 2): the same algorithm as
``PressureEstimator._lateral`` and :func:`~shoe_floor_ros.core.pressure.legendre.fit_sections`
(the NumPy references), one section at a time without padded (S, J) arrays.

Per section: units grouped by ``section_index`` (sections in ascending index, units in array
order), section x = mean unit x, u_j = -1 + 2 (y_j - y-)/(y+ - y-); S_Cx = area under the
piecewise-linear profile C- E_1 .. E_nx C+ (units sorted by y, stably; unused units sit on C+
with zero force); rows f_j = F_j / (S_Cx K); constrained least squares a = a_p + Z z with the
Tikhonov term (normal equations solved by Gaussian elimination with partial pivoting, k <= 4);
``refinements`` passes of the section mean m by least squares F_j ~ m g(u_j).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from shoe_floor_ros.core.pressure.frame_numba import branches_at_nb, shoe_to_contact_nb

STATUS_OK = 0   # PsecrReadings.STATUS_OK


@njit(cache=True, nogil=True)
def legvander_row_nb(x: float, order: int, out: np.ndarray) -> None:
    """P_0(x) .. P_order(x) into ``out`` (the recurrence of ``numpy.polynomial.legendre.legvander``)."""
    out[0] = 1.0
    if order >= 1:
        out[1] = x
    for i in range(2, order + 1):
        out[i] = (out[i - 1] * x * (2 * i - 1) - out[i - 2] * (i - 1)) / i


@njit(cache=True, nogil=True)
def solve_small_nb(a: np.ndarray, b: np.ndarray) -> bool:
    """Solve a x = b in place (x in ``b``) by Gaussian elimination with partial pivoting
    (LAPACK gesv's algorithm, unblocked). Returns False for an exactly singular matrix."""
    n = b.size
    for c in range(n):
        piv = c
        for r in range(c + 1, n):
            if abs(a[r, c]) > abs(a[piv, c]):
                piv = r
        if a[piv, c] == 0.0:
            return False
        if piv != c:
            for k in range(n):
                a[c, k], a[piv, k] = a[piv, k], a[c, k]
            b[c], b[piv] = b[piv], b[c]
        for r in range(c + 1, n):
            m = a[r, c] / a[c, c]
            for k in range(c + 1, n):
                a[r, k] -= m * a[c, k]
            b[r] -= m * b[c]
    for c in range(n - 1, -1, -1):
        s = b[c]
        for k in range(c + 1, n):
            s -= a[c, k] * b[k]
        b[c] = s / a[c, c]
    return True


@njit(cache=True, nogil=True)
def group_sections_nb(section_index: np.ndarray,
                      geom_ok: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(members (S, J) unit indices, counts (S,)): units with a finite position grouped by
    section index (ascending), in array order within a section."""
    n = section_index.size
    vals = np.empty(n, np.int64)
    m = 0
    for j in range(n):
        if geom_ok[j]:
            vals[m] = section_index[j]
            m += 1
    vals = np.sort(vals[:m])
    n_sec = 0
    for i in range(m):
        if i == 0 or vals[i] != vals[i - 1]:
            vals[n_sec] = vals[i]
            n_sec += 1
    counts = np.zeros(n_sec, np.int64)
    members = np.zeros((n_sec, max(m, 1)), np.int64)
    for j in range(n):
        if not geom_ok[j]:
            continue
        lo, hi = 0, n_sec - 1                       # binary search of the section's slot
        while lo < hi:
            mid = (lo + hi) // 2
            if vals[mid] < section_index[j]:
                lo = mid + 1
            else:
                hi = mid
        members[lo, counts[lo]] = j
        counts[lo] += 1
    return members, counts


@njit(cache=True, nogil=True)
def _fit_section_nb(lv: np.ndarray, f: np.ndarray, valid: np.ndarray, cnt: int, a_p: np.ndarray,
                    z_basis: np.ndarray, reg: float, coeffs_out: np.ndarray, a_buf: np.ndarray,
                    g_buf: np.ndarray, h_buf: np.ndarray) -> tuple[int, bool]:
    """One section of ``fit_sections``: rows ``lv[j]`` = P_0..P_N(u_j), readings ``f``, mask
    ``valid``. Writes a_0..a_N into ``coeffs_out``; returns (number of rows, solvable)."""
    order = a_p.size
    k = z_basis.shape[1]
    coeffs_out[0] = 1.0
    for i in range(order):
        coeffs_out[i + 1] = a_p[i]
    n_valid = 0
    for j in range(cnt):
        if valid[j]:
            n_valid += 1
    if k == 0:
        return n_valid, True
    for r in range(k):
        h_buf[r] = 0.0
        for c in range(k):
            g_buf[r, c] = reg if r == c else 0.0
    for j in range(cnt):
        if not valid[j]:
            continue
        rhs = f[j] - 1.0
        for i in range(order):
            rhs -= lv[j, i + 1] * a_p[i]
        for c in range(k):
            s = 0.0
            for i in range(order):
                s += lv[j, i + 1] * z_basis[i, c]
            a_buf[c] = s
        for r in range(k):
            h_buf[r] += a_buf[r] * rhs
            for c in range(k):
                g_buf[r, c] += a_buf[r] * a_buf[c]
    if not solve_small_nb(g_buf, h_buf):
        return n_valid, False
    for i in range(order):
        s = 0.0
        for c in range(k):
            s += z_basis[i, c] * h_buf[c]
        coeffs_out[i + 1] = a_p[i] + s
    return n_valid, True


@njit(cache=True, nogil=True)
def lateral_nb(unit_x: np.ndarray, unit_y: np.ndarray, force: np.ndarray, status: np.ndarray,
               section_index: np.ndarray, px: np.ndarray, py: np.ndarray, ox: float, oy: float,
               heading: float, x_rear: float, length: float, max_abs_force: float,
               a_p: np.ndarray, z_basis: np.ndarray, reg: float, refinements: int,
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, int, int,
                          bool]:
    """The lateral fit of one frame (Eq. 2), twin of ``PressureEstimator._lateral``.

    Returns ``(sec_x (S,), coeffs (S, N+1), q (S,), q_ok (S,), under (S,), used, dropped, ok)``;
    ``ok`` False when a section's normal equations are exactly singular.
    """
    order = a_p.size
    k = z_basis.shape[1]
    n = force.size
    c_h, s_h = np.cos(heading), np.sin(heading)
    ux = np.empty(n)
    uy = np.empty(n)
    geom_ok = np.empty(n, np.bool_)
    good = np.empty(n, np.bool_)
    dropped = 0
    for j in range(n):
        ux[j], uy[j] = shoe_to_contact_nb(unit_x[j], unit_y[j], ox, oy, c_h, s_h)
        geom_ok[j] = np.isfinite(ux[j]) and np.isfinite(uy[j])
        fj = force[j]
        good[j] = (geom_ok[j] and np.isfinite(fj) and status[j] == STATUS_OK and fj >= 0
                   and fj <= max_abs_force)
        if not good[j]:
            dropped += 1
    members, counts = group_sections_nb(section_index, geom_ok)
    n_sec = counts.size
    jmax = members.shape[1]
    sec_x = np.zeros(n_sec)
    coeffs = np.zeros((n_sec, order + 1))
    q = np.zeros(n_sec)
    q_ok = np.zeros(n_sec, np.bool_)
    under = np.zeros(n_sec, np.bool_)
    used = 0
    lv = np.empty((jmax, order + 1))
    yv = np.empty(jmax)
    fv = np.empty(jmax)
    vv = np.empty(jmax, np.bool_)
    fit_ok = np.empty(jmax, np.bool_)
    fn = np.empty(jmax)
    ys = np.empty(jmax)
    fs = np.empty(jmax)
    a_buf = np.empty(max(k, 1))
    g_buf = np.empty((max(k, 1), max(k, 1)))
    h_buf = np.empty(max(k, 1))
    ok = True
    for sec in range(n_sec):
        cnt = counts[sec]
        sx = 0.0
        for j in range(cnt):
            sx += ux[members[sec, j]]
        sx /= cnt
        sec_x[sec] = sx
        y_minus, y_plus = branches_at_nb(px, py, sx)
        width = y_plus - y_minus
        in_x = sx >= x_rear and sx <= x_rear + length and width > 0
        safe_w = width if width > 0 else 1.0
        any_v = False
        for j in range(cnt):
            m = members[sec, j]
            yv[j] = uy[m]
            fv[j] = force[m] if good[m] else 0.0
            u = -1.0 + 2.0 * (yv[j] - y_minus) / safe_w
            vv[j] = good[m] and in_x and abs(u) <= 1.0 + 1e-12
            legvander_row_nb(min(max(u, -1.0), 1.0), order, lv[j])
            if vv[j]:
                used += 1
                any_v = True
        # S_Cx (Fig. 4b): insertion sort by y (stable), unused units on C+ with zero force
        for j in range(cnt):
            yj = yv[j] if vv[j] else y_plus
            fj = fv[j] if vv[j] else 0.0
            i = j
            while i > 0 and ys[i - 1] > yj:
                ys[i] = ys[i - 1]
                fs[i] = fs[i - 1]
                i -= 1
            ys[i] = yj
            fs[i] = fj
        s_cx = 0.0
        y_prev, f_prev = y_minus, 0.0
        for j in range(cnt):
            s_cx += 0.5 * (fs[j] + f_prev) * (ys[j] - y_prev)
            y_prev, f_prev = ys[j], fs[j]
        s_cx += 0.5 * (0.0 + f_prev) * (y_plus - y_prev)
        has = any_v and s_cx > 0
        mean_f = s_cx / safe_w if has else 1.0
        for j in range(cnt):
            fit_ok[j] = vv[j] and has
            if not fit_ok[j]:
                fv[j] = 0.0
        row = coeffs[sec]
        for rep in range(refinements + 1):
            if rep > 0:
                num = 0.0
                den = 0.0
                for j in range(cnt):
                    if not fit_ok[j]:
                        continue
                    g = 0.0
                    for i in range(order + 1):
                        g += lv[j, i] * row[i]
                    num += fv[j] * g
                    den += g * g
                if has and num > 0 and den > 0:
                    mean_f = num / den
            for j in range(cnt):
                fn[j] = fv[j] / mean_f
            n_valid, solved = _fit_section_nb(lv, fn, fit_ok, cnt, a_p, z_basis, reg, row,
                                              a_buf, g_buf, h_buf)
            if not solved:
                ok = False
        q[sec] = mean_f * width if has else 0.0
        q_ok[sec] = in_x and any_v
        under[sec] = n_valid < k and any_v
    return sec_x, coeffs, q, q_ok, under, used, dropped, ok
