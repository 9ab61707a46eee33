"""Numba kernel of the beam-spring solver (SFI Algorithm 1), ``@njit(cache=True, nogil=True)``.

Statement for statement the algorithm of :mod:`.solver_python` (the plain reference, see its
docstring for the formulation): the same functions, compiled (the reference's ``energy``, the
definition of E, is not needed here: the collective step's energy change is in closed form),
except that :func:`solve_increment` skips the beams that provably stay stuck (exact: the same
iterates bit for bit, see its docstring). Tests keep them agreeing: to 1e-9
(``test/test_friction_core.py::test_numba_matches_pure_python_reference``) and bit for bit over
stateful sequences (``test/test_friction_frame.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def collective_step(px: np.ndarray, py: np.ndarray, prx: np.ndarray, pry: np.ndarray,
                    cap: np.ndarray, indptr: np.ndarray, nbr: np.ndarray, kb: float, ke: float,
                    fx: float, fy: float, in_s: np.ndarray) -> bool:
    """Move all slipping beams by one common vector t, the Newton step along that mode (the
    2 x 2 Hessian of E along it: the smooth terms' curvature d and the Coulomb terms'
    cap_i / |d_i| across each beam's slip d_i), halved until the energy decreases (at most
    twice). Returns whether it moved them."""
    n = px.shape[0]
    n_s = 0
    for i in range(n):
        dx = px[i] - prx[i]
        dy = py[i] - pry[i]
        if dx * dx + dy * dy > 0.0:
            in_s[i] = 1
            n_s += 1
        else:
            in_s[i] = 0
    if 2 * n_s < n or n_s == n:                 # rigid mode only matters when most slip
        return False
    sx = 0.0
    sy = 0.0
    for i in range(n):
        sx += px[i]
        sy += py[i]
    ux = sx / n - fx / (n * kb)
    uy = sy / n - fy / (n * kb)
    gx = 0.0
    gy = 0.0
    rsx = 0.0                          # R_S: the non-friction forces on the moving beams
    rsy = 0.0
    hxx = 0.0                          # the Coulomb terms' curvature along the move (2 x 2)
    hxy = 0.0
    hyy = 0.0
    e_st = 0
    for i in range(n):
        if in_s[i] == 0:
            continue
        rx = kb * (ux - px[i])
        ry = kb * (uy - py[i])
        for k in range(indptr[i], indptr[i + 1]):
            j = nbr[k]
            rx += ke * (px[j] - px[i])
            ry += ke * (py[j] - py[i])
            if in_s[j] == 0:
                e_st += 1
        dx = px[i] - prx[i]
        dy = py[i] - pry[i]
        s = math.sqrt(dx * dx + dy * dy)
        gx += rx - cap[i] * dx / s
        gy += ry - cap[i] * dy / s
        rsx += rx
        rsy += ry
        w = cap[i] / s                 # cap |d + t| curves as cap / |d| across d
        ux_ = dx / s
        uy_ = dy / s
        hxx += w * uy_ * uy_           # w (I - u u^T), its diagonal never negative
        hxy -= w * ux_ * uy_
        hyy += w * ux_ * ux_
    d = kb * n_s * (1.0 - n_s / n) + ke * e_st
    if not d > 0.0:
        return False
    axx = d + hxx                      # t = H^-1 g, H the energy's Hessian along the move
    ayy = d + hyy
    # det H >= d^2 > 0 (hxx hyy >= hxy^2 up to rounding: a beam that only just slipped has a
    # huge cap / |d| and the products lose every digit); not finite: no step
    det = d * d + d * (hxx + hyy) + max(hxx * hyy - hxy * hxy, 0.0)
    if not (det > 0.0 and det < math.inf):
        return False
    tx = (ayy * gx - hxy * gy) / det
    ty = (axx * gy - hxy * gx) / det
    # E(p + t 1_S) - E(p) along the step, halved up to twice until it decreases: the smooth
    # terms are exactly quadratic in t (slope -R_S, curvature d), the Coulomb terms are summed
    # over the moving beams only; the beams move once, by the accepted t
    for _ in range(3):
        de = 0.5 * d * (tx * tx + ty * ty) - (tx * rsx + ty * rsy)
        for i in range(n):
            if in_s[i] == 1:
                dx = px[i] - prx[i]
                dy = py[i] - pry[i]
                ax = dx + tx
                ay = dy + ty
                de += cap[i] * (math.sqrt(ax * ax + ay * ay) - math.sqrt(dx * dx + dy * dy))
        if de < 0.0:
            for i in range(n):
                if in_s[i] == 1:
                    px[i] += tx
                    py[i] += ty
            return True
        tx *= 0.5
        ty *= 0.5
    return False


@njit(cache=True, nogil=True)
def solve_increment(px: np.ndarray, py: np.ndarray, prx: np.ndarray, pry: np.ndarray,
                    fz: np.ndarray, indptr: np.ndarray, nbr: np.ndarray, kb: float, ke: float,
                    fx: float, fy: float, mu: float, omega: float, tol_n: float, max_iter: int,
                    collective: bool) -> tuple[int, float, int]:
    """One load increment at total friction (fx, fy), from reference tips (prx, pry).

    Updates ``px, py`` in place; returns (sweeps, last sweep's max K_i |dp^i| [N], beam updates
    skipped as provably stuck).

    The reference's sweeps, with shortcuts that leave every value bit for bit the same: the
    sum of the tips for the next sweep's U and the count of slipping beams that the collective
    step starts with are taken in the sweep (same order, same values; the step is called only
    when it would not return at once), and a beam is skipped while it provably stays stuck.
    A beam that stuck at its last update (p^i = p_ref^i, ``dn`` inside the cone by
    ``tau cap - dn``) sticks again while what moved since cannot have used up that slack: its
    q - p_ref changes by at most tau (k_b |dU| + k_e sum_j |dp^j|) + |1 - omega| |its own last
    move| (q = p + tau r, r's own term -K_i dp^i), bounded with the path lengths of U and of
    its neighbours since (``upath``, ``nq``). It is skipped while that bound plus a rounding
    allowance far above the arithmetic's (1e-9 of its cone; (1e-10 + 1e-14 N) x the positions'
    scale) stays below the slack: its update would have left p^i = p_ref^i, moving nothing.
    The bound assumes what ``build_network`` / ``frame_numba.build_beams`` build: symmetric
    neighbour lists (j in i's list iff i in j's) of at most 4 neighbours per beam.
    """
    n = px.shape[0]
    cap = np.empty(n)
    for i in range(n):
        cap[i] = mu * fz[i]
    in_s = np.zeros(n, dtype=np.int64)
    kks = np.empty(n)                  # block curvature K_i and step tau_i, fixed per increment
    taus = np.empty(n)
    for i in range(n):
        kks[i] = kb * (1.0 - 1.0 / n) + ke * (indptr[i + 1] - indptr[i])
        taus[i] = omega / kks[i] if kks[i] > 0.0 else 0.0
    # skipping provably stuck beams (see above): beam i is skipped while
    # thr_i > kbg upath + keg nq_i + allowance, thr_i = its slack / tau_i + those terms then
    kbg = kb * (1.0 + 1e-12)
    keg = ke * (1.0 + 1e-12)
    wmv = abs(1.0 - omega) * (1.0 + 1e-12)
    thr = np.full(n, -np.inf)
    nq = np.zeros(n)                   # path length of beam i's neighbours this increment
    upath = 0.0                        # ... of U
    pmax = 0.0
    for i in range(n):
        pmax = max(pmax, abs(px[i]), abs(py[i]))
    pmax += (abs(fx) + abs(fy)) / (n * kb)
    eps_w = (kb + 4.0 * ke) * (1e-10 + 1e-14 * n)
    err = 0.0
    it = 0
    skipped = 0
    sx = 0.0
    sy = 0.0
    for i in range(n):
        sx += px[i]
        sy += py[i]
    while it < max_iter:
        it += 1
        ux = sx / n - fx / (n * kb)
        uy = sy / n - fy / (n * kb)
        sx = 0.0
        sy = 0.0
        err = 0.0
        n_s = 0                        # beams off their reference after the sweep
        allowance = eps_w * (pmax + n * upath)   # |positions| <= pmax + total path
        for i in range(n):
            kk = kks[i]
            if not kk > 0.0 or thr[i] > kbg * upath + keg * nq[i] + allowance:
                sx += px[i]            # unchanged, at its reference
                sy += py[i]
                if kk > 0.0:
                    skipped += 1
                continue
            lo = indptr[i]
            hi = indptr[i + 1]
            rx = kb * (ux - px[i])
            ry = kb * (uy - py[i])
            for k in range(lo, hi):
                j = nbr[k]
                rx += ke * (px[j] - px[i])
                ry += ke * (py[j] - py[i])
            tau = taus[i]
            dx = px[i] + tau * rx - prx[i]
            dy = py[i] + tau * ry - pry[i]
            dn = math.sqrt(dx * dx + dy * dy)
            stick = dn <= tau * cap[i]
            if stick:
                nx_ = prx[i]
                ny_ = pry[i]
            else:
                scale = 1.0 - tau * cap[i] / dn
                nx_ = prx[i] + dx * scale
                ny_ = pry[i] + dy * scale
                ox = nx_ - prx[i]
                oy = ny_ - pry[i]
                if ox * ox + oy * oy > 0.0:
                    n_s += 1
            ddx = nx_ - px[i]
            ddy = ny_ - py[i]
            mv = math.sqrt(ddx * ddx + ddy * ddy)
            step = kk * mv
            if step > err:
                err = step
            px[i] = nx_
            py[i] = ny_
            ux += ddx / n
            uy += ddy / n
            sx += nx_
            sy += ny_
            if stick:
                thr[i] = (cap[i] * (1.0 - 1e-9) - (dn + wmv * mv) / tau
                          + kbg * upath + keg * nq[i])
            else:
                thr[i] = -np.inf
            if mv > 0.0:
                upath += mv / n
                for k in range(lo, hi):
                    nq[nbr[k]] += mv
        if err <= tol_n:
            break
        # the collective step returns at once unless most beams slip (2 n_s >= n, n_s < n)
        if collective and 2 * n_s >= n and n_s != n and collective_step(
                px, py, prx, pry, cap, indptr, nbr, kb, ke, fx, fy, in_s):
            thr[:] = -np.inf           # moved by the collective step: evaluate all again
            sx = 0.0
            sy = 0.0
            for i in range(n):
                sx += px[i]
                sy += py[i]
    return it, err, skipped


@njit(cache=True, nogil=True)
def solve_ramp(px: np.ndarray, py: np.ndarray, fz: np.ndarray, indptr: np.ndarray,
               nbr: np.ndarray, kb: float, ke: float, f0x: float, f0y: float, f1x: float,
               f1y: float, n_steps: int, mu: float, omega: float, tol_n: float, max_iter: int,
               collective: bool) -> tuple[int, float, int, int]:
    """Ramp the total friction from F0 to F1 in ``n_steps`` equal increments (Algorithm 1, l. 2-4).

    Returns (total sweeps, last increment's error [N], increments that hit ``max_iter``, beam
    updates skipped as provably stuck: 0 in the reference, which evaluates every beam).
    """
    total = 0
    err = 0.0
    unconverged = 0
    skipped = 0
    for s in range(1, n_steps + 1):
        a = s / n_steps
        fx = f0x + a * (f1x - f0x)
        fy = f0y + a * (f1y - f0y)
        prx = px.copy()
        pry = py.copy()
        it, err, sk = solve_increment(px, py, prx, pry, fz, indptr, nbr, kb, ke, fx, fy, mu,
                                      omega, tol_n, max_iter, collective)
        total += it
        skipped += sk
        if err > tol_n:
            unconverged += 1
    return total, err, unconverged, skipped
