"""Numba kernels of one stateful friction frame around the solve (SFI Sec. 3.2, Algorithm 1).

The per-frame work of :class:`~shoe_floor_ros.core.friction.solver.StatefulFrictionSolver` with
the ``numba`` backend, compiled, so a frame costs one call for the beams and one for the step:

- :func:`build_beams`: the beams of a pressure field (cells inside the contact, row-major, f_z^i
  = max(p, 0) c^2, 4-neighbour CSR lists in the order +x, -x, +y, -y); its NumPy reference is
  :func:`~shoe_floor_ros.core.friction.network.build_network`;
- :func:`stateful_step`: carried deflections by cell key (one merge walk: the beams come in key
  order), the load increments (:func:`.solver_numba.solve_ramp`), the state from the tips, the
  stored state for the next frame and the balance-corrected friction; its reference is the
  same solver with ``backend="python"`` (``_carried``, ``_state_from_tips``, ``_store``,
  ``_rebalance``). Whether the correction applies is decided in Python
  (``solver._rebalances`` on CPython's ``math.hypot``, which libm's differs from in the last bit).

Both agree with their references bit for bit (``test/test_friction_frame.py``): the sums are
NumPy's pairwise ones (:func:`pairwise_sum`), the rest the same operations in the same order.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from shoe_floor_ros.core.friction.solver_numba import solve_ramp

KEY_OFFSET = 1 << 20          # = network._KEY_OFFSET (cell keys in the contact frame)


@njit(cache=True, nogil=True)
def build_beams(values: np.ndarray, mask: np.ndarray, origin_x_m: float, origin_y_m: float,
                c: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                   np.ndarray, np.ndarray, bool]:
    """(ix, iy, x_m, y_m, fz_n, nb_indptr, nb_index, finite) of the cells where ``mask``;
    ``finite`` False: a value inside the contact is NaN/Inf (the arrays are then not to be used)."""
    ny, nx = mask.shape
    index = np.full((ny, nx), -1, dtype=np.int64)
    n = 0
    finite = True
    for iy in range(ny):
        for ix in range(nx):
            if mask[iy, ix]:
                if not np.isfinite(values[iy, ix]):
                    finite = False
                index[iy, ix] = n
                n += 1
    ixs = np.empty(n, dtype=np.int64)
    iys = np.empty(n, dtype=np.int64)
    x = np.empty(n)
    y = np.empty(n)
    fz = np.empty(n)
    indptr = np.zeros(n + 1, dtype=np.int64)
    nbr = np.empty(4 * n, dtype=np.int64)
    k = 0
    m = 0
    for iy in range(ny):
        for ix in range(nx):
            if not mask[iy, ix]:
                continue
            ixs[k] = ix
            iys[k] = iy
            fz[k] = max(values[iy, ix], 0.0) * c * c
            x[k] = origin_x_m + (ix + 0.5) * c
            y[k] = origin_y_m + (iy + 0.5) * c
            if ix + 1 < nx and index[iy, ix + 1] >= 0:
                nbr[m] = index[iy, ix + 1]
                m += 1
            if ix - 1 >= 0 and index[iy, ix - 1] >= 0:
                nbr[m] = index[iy, ix - 1]
                m += 1
            if iy + 1 < ny and index[iy + 1, ix] >= 0:
                nbr[m] = index[iy + 1, ix]
                m += 1
            if iy - 1 >= 0 and index[iy - 1, ix] >= 0:
                nbr[m] = index[iy - 1, ix]
                m += 1
            k += 1
            indptr[k] = m
    return ixs, iys, x, y, fz, indptr, nbr[:m].copy(), finite


@njit(cache=True, nogil=True)
def cell_keys(x_m: np.ndarray, y_m: np.ndarray, c: float) -> np.ndarray:
    """Cell keys in the contact frame (``BeamNetwork.keys``: y-major, so the row-major beams of
    :func:`build_beams` come in increasing key order)."""
    n = x_m.shape[0]
    keys = np.empty(n, dtype=np.int64)
    for i in range(n):
        kx = np.int64(math.floor(x_m[i] / c)) + KEY_OFFSET
        ky = np.int64(math.floor(y_m[i] / c)) + KEY_OFFSET
        keys[i] = ky * (2 * KEY_OFFSET) + kx
    return keys


@njit(cache=True, nogil=True)
def _block_sum(a: np.ndarray, lo: int, n: int) -> float:
    """NumPy's leaf of the pairwise sum (n <= 128): sequential below 8, else 8 lanes."""
    if n < 8:
        res: float = 0.0
        for i in range(lo, lo + n):
            res += a[i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - n % 8:
        j = lo + i
        r0 += a[j]
        r1 += a[j + 1]
        r2 += a[j + 2]
        r3 += a[j + 3]
        r4 += a[j + 4]
        r5 += a[j + 5]
        r6 += a[j + 6]
        r7 += a[j + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@njit(cache=True, nogil=True)
def pairwise_sum(a: np.ndarray, lo: int, n: int) -> float:
    """``a[lo:lo + n].sum()`` as NumPy sums a contiguous float64 array (halves split at a
    multiple of 8 down to blocks of <= 128, :func:`_block_sum`), so this module's sums are bit
    for bit its NumPy reference's. Iterative (a compiled, cached kernel must not recurse)."""
    if n <= 128:
        return _block_sum(a, lo, n)
    los = np.empty(64, dtype=np.int64)
    ns = np.empty(64, dtype=np.int64)
    stage = np.empty(64, dtype=np.int64)
    vals = np.empty(64)
    top = 0
    nv = 0
    los[0], ns[0], stage[0] = lo, n, 0
    while top >= 0:
        m = ns[top]
        if m <= 128:
            vals[nv] = _block_sum(a, los[top], m)
            nv += 1
            top -= 1
            continue
        n2 = m // 2
        n2 -= n2 % 8
        if stage[top] == 0:
            stage[top] = 1
            los[top + 1], ns[top + 1], stage[top + 1] = los[top], n2, 0
            top += 1
        elif stage[top] == 1:
            stage[top] = 2
            los[top + 1], ns[top + 1], stage[top + 1] = los[top] + n2, m - n2, 0
            top += 1
        else:
            nv -= 1
            vals[nv - 1] = vals[nv - 1] + vals[nv]
            top -= 1
    total: float = vals[0]
    return total


@njit(cache=True, nogil=True)
def state_from_tips(px: np.ndarray, py: np.ndarray, fz: np.ndarray, indptr: np.ndarray,
                    nbr: np.ndarray, kb: float, ke: float, fx: float, fy: float, mu: float,
                    tol_n: float) -> tuple[Any, ...]:
    """(f_f x, f_f y, delta x, delta y, stick, capacity, F_f - sum f_f (x, y), stick margins,
    their sum) from the tip positions (``solver._state_from_tips`` up to the cone projection;
    the balance correction is ``solver._rebalance``, in Python)."""
    n = px.shape[0]
    ux = pairwise_sum(px, 0, n) / n - fx / (n * kb)
    uy = pairwise_sum(py, 0, n) / n - fy / (n * kb)
    ffx = np.empty(n)
    ffy = np.empty(n)
    dxm = np.empty(n)
    dym = np.empty(n)
    caps = np.empty(n)
    stick = np.empty(n, dtype=np.bool_)
    margin = np.zeros(n)
    for i in range(n):
        dxm[i] = ux - px[i]
        dym[i] = uy - py[i]
        nsx = 0.0
        nsy = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            j = nbr[k]
            nsx += px[j] - px[i]
            nsy += py[j] - py[i]
        rx = kb * dxm[i] + ke * nsx
        ry = kb * dym[i] + ke * nsy
        cap = mu * fz[i]
        caps[i] = cap
        rn = math.hypot(rx, ry)
        scale = cap / (rn if rn > 0 else 1.0) if rn > cap else 1.0
        ffx[i] = -rx * scale
        ffy[i] = -ry * scale
        stick[i] = rn < cap - 10.0 * tol_n
        if stick[i]:                       # scale 1: |f_f| = hypot(-rx, -ry) = rn, bit for bit
            margin[i] = cap - rn
    dx_n = fx - pairwise_sum(ffx, 0, n)
    dy_n = fy - pairwise_sum(ffy, 0, n)
    return ffx, ffy, dxm, dym, stick, pairwise_sum(caps, 0, n), dx_n, dy_n, margin, \
        pairwise_sum(margin, 0, n)


@njit(cache=True, nogil=True)
def carry_sorted(keys: np.ndarray, prev_keys: np.ndarray, prev_dx: np.ndarray,
                 prev_dy: np.ndarray, carry: bool, px: np.ndarray, py: np.ndarray) -> bool:
    """With ``carry``, tips ``-delta`` of the beams whose key is in ``prev_keys`` (sorted) into
    ``px, py`` (which hold 0 elsewhere), as ``np.searchsorted(prev_keys, keys)`` finds them
    (``solver.StatefulFrictionSolver._carried``). Returns whether
    ``keys`` are increasing (always for :func:`build_beams`' beams, then one merge walk; else a
    search per beam)."""
    n = keys.shape[0]
    m = prev_keys.shape[0]
    ordered = True
    for i in range(1, n):
        if keys[i] < keys[i - 1]:
            ordered = False
            break
    if m == 0 or not carry:
        return ordered
    if ordered:
        p = 0
        for i in range(n):
            while p < m and prev_keys[p] < keys[i]:
                p += 1
            q = min(p, m - 1)
            if prev_keys[q] == keys[i]:
                px[i] = -prev_dx[q]            # root at 0: tip = root - delta
                py[i] = -prev_dy[q]
        return True
    pos = np.searchsorted(prev_keys, keys)
    for i in range(n):
        q = min(max(pos[i], 0), m - 1)
        if prev_keys[q] == keys[i]:
            px[i] = -prev_dx[q]
            py[i] = -prev_dy[q]
    return False


@njit(cache=True, nogil=True)
def stateful_step(fz: np.ndarray, indptr: np.ndarray, nbr: np.ndarray, x_m: np.ndarray,
                  y_m: np.ndarray, c: float, kb: float, ke: float, prev_keys: np.ndarray,
                  prev_dx: np.ndarray, prev_dy: np.ndarray, carry: bool, f0x: float, f0y: float,
                  fx: float, fy: float, n_steps: int, mu: float, omega: float, tol_n: float,
                  max_iter: int, collective: bool) -> tuple[Any, ...]:
    """One frame from the carried state (a beam new to the contact starts undeformed).

    Returns :func:`state_from_tips`'s ten values, then (sweeps, last error, unconverged
    increments, sorted keys, their delta x, delta y: the state to carry into the next frame),
    then the friction with the balance correction applied (``solver._rebalance``'s arrays, or
    the uncorrected ones when there is no stick margin): the caller, which decides whether the
    correction applies with CPython's ``math.hypot``, picks one of the two; then
    :func:`summaries`."""
    n = fz.shape[0]
    keys = cell_keys(x_m, y_m, c)
    px = np.zeros(n)
    py = np.zeros(n)
    ordered = carry_sorted(keys, prev_keys, prev_dx, prev_dy, carry, px, py)
    it, err, unconv, _skipped = solve_ramp(px, py, fz, indptr, nbr, kb, ke, f0x, f0y, fx, fy,
                                           n_steps, mu, omega, tol_n, max_iter, collective)
    ffx, ffy, dxm, dym, stick, cap_sum, dx_n, dy_n, margin, total_margin = state_from_tips(
        px, py, fz, indptr, nbr, kb, ke, fx, fy, mu, tol_n)
    bfx, bfy = ffx, ffy
    if total_margin > 0.0:
        bfx = np.empty(n)
        bfy = np.empty(n)
        for i in range(n):
            w = margin[i] / total_margin
            bfx[i] = ffx[i] + dx_n * w
            bfy[i] = ffy[i] + dy_n * w
    if ordered:
        skeys, sdx, sdy = keys, dxm.copy(), dym.copy()
    else:
        order = np.argsort(keys, kind="mergesort")
        skeys, sdx, sdy = keys[order], dxm[order], dym[order]
    n_stick, slip_fz, max_def = summaries(fz, stick, dxm, dym)
    return (ffx, ffy, dxm, dym, stick, cap_sum, dx_n, dy_n, margin, total_margin, it, err, unconv,
            skeys, sdx, sdy, bfx, bfy, n_stick, slip_fz, max_def)


@njit(cache=True, nogil=True)
def summaries(fz: np.ndarray, stick: np.ndarray, dxm: np.ndarray,
              dym: np.ndarray) -> tuple[int, float, float]:
    """(stick beams, sum f_z of the slipping ones, max |delta^i|) as ``FrictionResult`` takes
    them from its arrays (``stick.sum()``, ``fz_n[~stick].sum()``: pairwise over the slipping
    beams in order, ``np.max(np.hypot(...))``: NaN if any is)."""
    n = fz.shape[0]
    slipping = np.empty(n)
    m = 0
    n_stick = 0
    max_def = 0.0
    nan = False
    for i in range(n):
        if stick[i]:
            n_stick += 1
        else:
            slipping[m] = fz[i]
            m += 1
        h = math.hypot(dxm[i], dym[i])
        if h > max_def:
            max_def = h
        elif math.isnan(h):
            nan = True
    return n_stick, pairwise_sum(slipping, 0, m), math.nan if nan else max_def
