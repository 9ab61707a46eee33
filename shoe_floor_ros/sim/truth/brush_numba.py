"""numba kernel of the brush contact; the algorithm and its reference: :mod:`.brush_numpy`
(tested to agree in ``test/test_truth_model.py``)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from shoe_floor_ros.sim.truth.brush_numpy import REACT_TAU_S


@njit(cache=True)
def integrate(normal_n: np.ndarray, demand_n: np.ndarray, k_el: np.ndarray, mu_s: float,
              mu_k0: float, mu_gain: float, v_ref: float, mass_kg: float, k_leg: float,
              c_leg: float, tau_follow_s: float, tau_bristle_s: float, react_disp_m: float,
              react_delay_s: float, react_gain: float, v0x: float, v0y: float, substeps: int,
              out_every: int, u_ms: np.ndarray, v_ms: np.ndarray, f_ms: np.ndarray,
              slide_ms: np.ndarray, slide_load_ms: np.ndarray,
              f_el_out: np.ndarray) -> None:  # pragma: no cover - compiled
    n_ms, n_e = normal_n.shape
    dt = 1e-3 / substeps
    dx = np.zeros(n_e)
    dy = np.zeros(n_e)
    sliding = np.zeros(n_e, dtype=np.bool_)
    ux = 0.0
    uy = 0.0
    rx = 0.0
    ry = 0.0
    vx = v0x
    vy = v0y
    gain = 1.0
    react_t = -1.0
    t = 0.0
    fel_x = 0.0
    fel_y = 0.0
    for k in range(n_ms):
        px = demand_n[k, 0]
        py = demand_n[k, 1]
        for _ in range(substeps):
            t += dt
            if react_t < 0.0 and math.hypot(ux, uy) >= react_disp_m:
                react_t = t + react_delay_s
            if react_t >= 0.0 and t >= react_t:
                gain += (react_gain - gain) * dt / REACT_TAU_S
            cb = 0.0
            for i in range(n_e):
                if normal_n[k, i] > 0.0 and not sliding[i]:
                    cb += k_el[i]
            cb *= tau_bristle_s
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
            fel_x = 0.0
            fel_y = 0.0
            for i in range(n_e):
                nk = normal_n[k, i]
                if nk <= 0.0:
                    dx[i] = 0.0
                    dy[i] = 0.0
                    sliding[i] = False
                    continue
                tx = dx[i] + dt * vx
                ty = dy[i] + dt * vy
                cap = (mu_k if sliding[i] else mu_s) * nk
                el = k_el[i] * math.hypot(tx, ty)
                if el > cap:
                    s = cap / el
                    tx *= s
                    ty *= s
                    sliding[i] = True
                else:
                    sliding[i] = False
                dx[i] = tx
                dy[i] = ty
                fel_x -= k_el[i] * tx
                fel_y -= k_el[i] * ty
        cb = 0.0
        n_loaded = 0
        n_slide = 0
        total = 0.0
        slid = 0.0
        for i in range(n_e):
            nk = normal_n[k, i]
            if nk > 0.0:
                n_loaded += 1
                total += nk
                if sliding[i]:
                    n_slide += 1
                    slid += nk
                else:
                    cb += k_el[i]
        cb *= tau_bristle_s
        u_ms[k, 0] = ux
        u_ms[k, 1] = uy
        v_ms[k, 0] = vx
        v_ms[k, 1] = vy
        f_ms[k, 0] = fel_x - cb * vx
        f_ms[k, 1] = fel_y - cb * vy
        slide_ms[k] = n_slide / n_loaded if n_loaded > 0 else 0.0
        slide_load_ms[k] = slid / total if total > 0.0 else 0.0
        if k % out_every == 0:
            j = k // out_every
            if j < f_el_out.shape[0]:
                for i in range(n_e):
                    stuck = normal_n[k, i] > 0.0 and not sliding[i]
                    damp = tau_bristle_s * k_el[i] if stuck else 0.0
                    f_el_out[j, i, 0] = -k_el[i] * dx[i] - damp * vx
                    f_el_out[j, i, 1] = -k_el[i] * dy[i] - damp * vy
