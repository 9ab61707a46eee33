"""Plain NumPy reference of the brush-contact kernel (same algorithm as :mod:`.brush_numba`).

Per sub-step (dt = 1 ms / ``substeps``; the normal loads and the leg demand are held per ms):

1. foot velocity, semi-implicit: ``v' = (v + dt/m (F_el + P_leg)) / (1 + dt (c_leg + C_b)/m)``
   with ``F_el`` the bristles' elastic force of the previous sub-step, ``P_leg = g P(t) - k_leg
   (u - r)`` the leg force (demand ``P`` scaled by the walker's reaction ``g``; ``r`` the body's
   follow point, ``dr/dt = (u - r) / tau_follow``) and ``C_b`` the stuck bristles' damping;
2. ``u += dt v'``;
3. each bristle (root on the sole, tip on the floor; deflection d = root - tip): trial
   ``d + dt v'``; capacity ``mu_s N`` if it was stuck, ``mu_k(|v|) N`` if sliding; over the
   capacity it slides (tip dragged, |k d| = capacity), else it sticks; unloaded bristles detach
   (d = 0). ``mu_k(v) = mu_k0 (1 + gain (1 - exp(-|v| / v_ref)))``.

The walker's reaction: once the foot has slid ``react_disp_m`` from where it landed, after
``react_delay_s`` the demand gain decays from 1 towards ``react_gain`` (time constant 50 ms).
"""

from __future__ import annotations

import math

import numpy as np

REACT_TAU_S = 0.05


def integrate(normal_n: np.ndarray, demand_n: np.ndarray, k_el: np.ndarray, mu_s: float,
              mu_k0: float, mu_gain: float, v_ref: float, mass_kg: float, k_leg: float,
              c_leg: float, tau_follow_s: float, tau_bristle_s: float, react_disp_m: float,
              react_delay_s: float, react_gain: float, v0x: float, v0y: float, substeps: int,
              out_every: int, u_ms: np.ndarray, v_ms: np.ndarray, f_ms: np.ndarray,
              slide_ms: np.ndarray, slide_load_ms: np.ndarray, f_el_out: np.ndarray) -> None:
    """Integrate one stance; fills the ``*_ms`` outputs (per ms) and ``f_el_out`` (per output
    sample: every ``out_every`` ms, per element, floor force on the sole [N])."""
    n_ms, n_e = normal_n.shape
    dt = 1e-3 / substeps
    dx = np.zeros(n_e)
    dy = np.zeros(n_e)
    sliding = np.zeros(n_e, dtype=np.bool_)
    fx = np.zeros(n_e)
    fy = np.zeros(n_e)
    ux = uy = rx = ry = 0.0
    vx, vy = v0x, v0y
    gain = 1.0
    react_t = -1.0
    t = 0.0
    for k in range(n_ms):
        nk = normal_n[k]
        loaded = nk > 0.0
        px, py = demand_n[k, 0], demand_n[k, 1]
        for _ in range(substeps):
            t += dt
            if react_t < 0.0 and math.hypot(ux, uy) >= react_disp_m:
                react_t = t + react_delay_s
            if react_t >= 0.0 and t >= react_t:
                gain += (react_gain - gain) * dt / REACT_TAU_S
            stuck = loaded & ~sliding
            cb = tau_bristle_s * float(k_el[stuck].sum())
            fel_x = float(fx.sum())
            fel_y = float(fy.sum())
            lx = gain * px - k_leg * (ux - rx)
            ly = gain * py - k_leg * (uy - ry)
            den = 1.0 + dt * (c_leg + cb) / mass_kg
            vx = (vx + dt / mass_kg * (fel_x + lx)) / den
            vy = (vy + dt / mass_kg * (fel_y + ly)) / den
            ux += dt * vx
            uy += dt * vy
            rx += dt * (ux - rx) / tau_follow_s
            ry += dt * (uy - ry) / tau_follow_s
            speed = math.hypot(vx, vy)
            mu_k = mu_k0 * (1.0 + mu_gain * (1.0 - math.exp(-speed / v_ref)))
            tx = dx + dt * vx
            ty = dy + dt * vy
            cap = np.where(sliding, mu_k, mu_s) * nk
            el = k_el * np.hypot(tx, ty)
            over = loaded & (el > cap)
            scale = np.where(over, cap / np.where(el > 0.0, el, 1.0), 1.0)
            dx = np.where(loaded, tx * scale, 0.0)
            dy = np.where(loaded, ty * scale, 0.0)
            sliding = over
            fx = -k_el * dx
            fy = -k_el * dy
        stuck = loaded & ~sliding
        cb = tau_bristle_s * float(k_el[stuck].sum())
        u_ms[k, 0], u_ms[k, 1] = ux, uy
        v_ms[k, 0], v_ms[k, 1] = vx, vy
        f_ms[k, 0] = fx.sum() - cb * vx
        f_ms[k, 1] = fy.sum() - cb * vy
        n_loaded = int(loaded.sum())
        slide_ms[k] = float(sliding.sum()) / n_loaded if n_loaded else 0.0
        total = float(nk.sum())
        slide_load_ms[k] = float(nk[sliding].sum()) / total if total > 0.0 else 0.0
        if k % out_every == 0:
            j = k // out_every
            if j < f_el_out.shape[0]:
                f_el_out[j, :, 0] = fx - np.where(stuck, tau_bristle_s * k_el * vx, 0.0)
                f_el_out[j, :, 1] = fy - np.where(stuck, tau_bristle_s * k_el * vy, 0.0)
