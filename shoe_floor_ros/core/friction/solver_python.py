"""Pure-Python reference of the beam-spring solver (SFI Algorithm 1): Python loops over the beams.

The same algorithm, statement for statement, as :mod:`.solver_numba` (tests check they agree:
to 1e-9, and bit for bit over stateful sequences); it is the baseline of
``shoe-floor bench friction``. (The compiled sweep skips the beams that provably stay stuck,
which changes no value, see ``solver_numba.solve_increment``; this reference evaluates all.)
Formulation (docs/friction.md):
unknowns are the beam tip positions p^i on the floor; the rigid sole top (beam roots) sits at
U = mean(p) - F_f / (N k_b), which makes sum_i f_f^i = F_f hold exactly (the paper's evenly
distributed boundary force f_d^i). Non-friction force on tip i:
r^i = k_b (U - p^i) + k_e sum_j (p^j - p^i)  (bending f_b^i + boundary f_d^i + springs f_e^i),
friction f_f^i = -r^i. One load increment minimises the convex energy

    E(p) = 1/2 k_b sum |U - p^i|^2 + 1/2 k_e sum_edges |p^i - p^j|^2 + F_f . U
           + sum_i mu f_z^i |p^i - p_ref^i|

by projected (block) Gauss-Seidel with relaxation omega: per beam a step of length
tau = omega / K_i, K_i = k_b (1 - 1/N) + k_e n_i (the block's curvature), q = p^i + tau r^i, then
the Coulomb projection (the proximal map of tau mu f_z |.|): stick (p^i = p_ref^i) while
|q - p_ref^i| <= tau mu f_z^i, else slip to p_ref^i + (q - p_ref^i)(1 - tau mu f_z^i / |q - p_ref^i|).
With omega = 1 this is the exact block minimiser and the stick test is the paper's
|f_e + f_b + f_d| < mu f_z; at a fixed point slipping beams have |f_f^i| = mu f_z^i.
After each sweep, when at least half of the beams slip, an optional collective step moves all
slipping beams together along the energy's Newton direction (accepted only if E decreases):
the rigid mode that plain Gauss-Seidel converges slowly when most of the patch slips.
"""

from __future__ import annotations

import math

import numpy as np


def energy(px: np.ndarray, py: np.ndarray, prx: np.ndarray, pry: np.ndarray, cap: np.ndarray,
           indptr: np.ndarray, nbr: np.ndarray, kb: float, ke: float, fx: float, fy: float) -> float:
    """Incremental potential E(p) of one load increment (see the module docstring)."""
    n = px.shape[0]
    sx = 0.0
    sy = 0.0
    for i in range(n):
        sx += px[i]
        sy += py[i]
    ux = sx / n - fx / (n * kb)
    uy = sy / n - fy / (n * kb)
    e = fx * ux + fy * uy
    for i in range(n):
        dx = ux - px[i]
        dy = uy - py[i]
        e += 0.5 * kb * (dx * dx + dy * dy)
        for k in range(indptr[i], indptr[i + 1]):
            j = nbr[k]
            if j > i:
                ex = px[j] - px[i]
                ey = py[j] - py[i]
                e += 0.5 * ke * (ex * ex + ey * ey)
        sx_ = px[i] - prx[i]
        sy_ = py[i] - pry[i]
        e += cap[i] * math.sqrt(sx_ * sx_ + sy_ * sy_)
    return float(e)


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


def solve_increment(px: np.ndarray, py: np.ndarray, prx: np.ndarray, pry: np.ndarray,
                    fz: np.ndarray, indptr: np.ndarray, nbr: np.ndarray, kb: float, ke: float,
                    fx: float, fy: float, mu: float, omega: float, tol_n: float, max_iter: int,
                    collective: bool) -> tuple[int, float]:
    """One load increment at total friction (fx, fy), from reference tips (prx, pry).

    Updates ``px, py`` in place; returns (sweeps, last sweep's max K_i |dp^i| [N]).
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
    err = 0.0
    it = 0
    while it < max_iter:
        it += 1
        sx = 0.0
        sy = 0.0
        for i in range(n):
            sx += px[i]
            sy += py[i]
        ux = sx / n - fx / (n * kb)
        uy = sy / n - fy / (n * kb)
        err = 0.0
        for i in range(n):
            kk = kks[i]
            if not kk > 0.0:
                continue
            rx = kb * (ux - px[i])
            ry = kb * (uy - py[i])
            for k in range(indptr[i], indptr[i + 1]):
                j = nbr[k]
                rx += ke * (px[j] - px[i])
                ry += ke * (py[j] - py[i])
            tau = taus[i]
            dx = px[i] + tau * rx - prx[i]
            dy = py[i] + tau * ry - pry[i]
            dn = math.sqrt(dx * dx + dy * dy)
            if dn <= tau * cap[i]:
                nx_ = prx[i]
                ny_ = pry[i]
            else:
                scale = 1.0 - tau * cap[i] / dn
                nx_ = prx[i] + dx * scale
                ny_ = pry[i] + dy * scale
            ddx = nx_ - px[i]
            ddy = ny_ - py[i]
            step = kk * math.sqrt(ddx * ddx + ddy * ddy)
            if step > err:
                err = step
            px[i] = nx_
            py[i] = ny_
            ux += ddx / n
            uy += ddy / n
        if err <= tol_n:
            break
        if collective:
            collective_step(px, py, prx, pry, cap, indptr, nbr, kb, ke, fx, fy, in_s)
    return it, err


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
        it, err = solve_increment(px, py, prx, pry, fz, indptr, nbr, kb, ke, fx, fy, mu, omega,
                                  tol_n, max_iter, collective)
        total += it
        if err > tol_n:
            unconverged += 1
    return total, err, unconverged, skipped
