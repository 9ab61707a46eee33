"""MOS: visco-elastic heel/toe contact law and a reduced dynamic heel-slip model.

Contact law (MOS, "Methods"): F_y = k |y_f|^2.45 + C |y_f|^1.8 dy_f/dt + 50 with
heel k = 3.8e8, C = 2.0e7 and toe k = 8.4e8, C = 9.0e7 (SI: N, m, s). Horizontal F_x = COF_A F_y
when sliding.

Readings (documented in docs/simulator.md):

* Unilateral: the law acts only with penetration y_f > 0 and is clamped at 0 N, so the damping term
  can never pull the foot down. The 50 N constant is faded in over the first ``offset_ramp_m`` of
  penetration (0.1 mm) so the force is continuous at first contact.
* The paper's 8-segment ADAMS model is reduced to three bodies, enough for the reported trends:
  a heel point (effective foot+shank mass) with vertical penetration and horizontal slide, and the
  body centre of mass (CM) moving horizontally. The stance leg is a straight strut from the CM
  (height ``leg_height_m``) to the heel: it loads the heel vertically with the normal-walking
  vertical force profile and pushes it forward with F_drive = F_y tan(theta),
  tan(theta) = (x_heel - x_cm) / H, braking the CM by the same force. At heel strike the heel is
  ``lead_time_s * CMV_x`` ahead of the CM and still moves forward at ``heel_speed_ratio * CMV_x``.
  ``lead_time_s`` and ``heel_speed_ratio`` are the calibration (fitted to MOS's slip
  boundary at 1.61 m/s and 0.08 m displacement at COF_A 0.1, 1.81 m/s; see docs/simulator.md).

Integration (stable for stiff contact): fixed-step backward Euler. Vertical: the implicit
equation for the new penetration is solved by a safeguarded Newton iteration (bisection
fallback, bracketed, bounded iterations), so large stiffness and large steps stay bounded.
Horizontal: implicit Coulomb (velocity-level stick/slip decision), unconditionally stable.
``step_heel_numba`` is the same stepper compiled with numba (``cache=True``); tests check that it
agrees with the plain-Python reference ``step_heel``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from shoe_floor_ros.core import checks

G_M_S2 = 9.81


@dataclass(frozen=True)
class ContactLaw:
    """F_y = k |y|^2.45 + C |y|^1.8 dy/dt + offset (MOS), unilateral."""

    k: float
    c: float
    offset_n: float = 50.0
    offset_ramp_m: float = 1.0e-4
    k_exp: float = 2.45
    c_exp: float = 1.8

    def force_n(self, y_m: float | np.ndarray, ydot_m_s: float | np.ndarray) -> np.ndarray:
        return contact_force(np.asarray(y_m, float), np.asarray(ydot_m_s, float), self.k, self.c,
                             self.offset_n, self.offset_ramp_m, self.k_exp, self.c_exp)


HEEL = ContactLaw(k=3.8e8, c=2.0e7)
TOE = ContactLaw(k=8.4e8, c=9.0e7)


def contact_force(y, ydot, k, c, offset_n, ramp_m, k_exp, c_exp):  # type: ignore[no-untyped-def]
    """Vectorised unilateral contact force [N] (0 without penetration, never negative)."""
    yp = np.maximum(y, 0.0)
    f = k * yp ** k_exp + c * yp ** c_exp * ydot + offset_n * np.minimum(1.0, yp / ramp_m)
    return np.where(y > 0.0, np.maximum(f, 0.0), 0.0)


def _force(y: float, v: float, k: float, c: float, off: float, ramp: float, ke: float,
           ce: float) -> float:
    if y <= 0.0:
        return 0.0
    f = k * y ** ke + c * y ** ce * v + off * min(1.0, y / ramp)
    return f if f > 0.0 else 0.0


def _dforce_dy(y: float, y0: float, dt: float, k: float, c: float, off: float, ramp: float,
               ke: float, ce: float) -> float:
    """d/dy1 of F(y1, (y1 - y0)/dt) (ignoring the clamp; used for Newton only)."""
    if y <= 0.0:
        return 0.0
    v = (y - y0) / dt
    d = k * ke * y ** (ke - 1.0) + c * (ce * y ** (ce - 1.0) * v + y ** ce / dt)
    if y < ramp:
        d += off / ramp
    return d


def _solve_vertical(y0: float, v0: float, load_n: float, m: float, dt: float, k: float, c: float,
                    off: float, ramp: float, ke: float, ce: float) -> float:
    """Backward Euler: m ((y1 - y0)/dt - v0)/dt = load - F(y1, (y1 - y0)/dt); returns y1.

    g(y1) is negative far below and positive far above, so a bracket always exists; Newton steps
    that leave it are replaced by bisection. At most 100 iterations.
    """
    def g(y1: float) -> float:
        return m * ((y1 - y0) / dt - v0) / dt - load_n + _force(y1, (y1 - y0) / dt, k, c, off, ramp,
                                                                 ke, ce)
    lo = min(y0, 0.0) - 1.0
    y = y0 + dt * v0 + dt * dt * load_n / m
    if y <= 0.0:
        return y  # no contact at the end of the step: free flight is the exact implicit solution
    hi = y  # penetrating free flight: the contact force can only push back (g(y) >= 0)
    for _ in range(100):
        gy = g(y)
        if gy > 0.0:
            hi = y
        else:
            lo = y
        if abs(gy) < 1e-9 * (1.0 + abs(load_n)) or hi - lo < 1e-15:
            break
        dg = m / (dt * dt) + _dforce_dy(y, y0, dt, k, c, off, ramp, ke, ce)
        yn = y - gy / dg
        if not (lo < yn < hi):
            yn = 0.5 * (lo + hi)
        y = yn
    return y


def step_heel(state: np.ndarray, load_n: float, dt: float, mu: float, heel_mass_kg: float,
              body_mass_kg: float, leg_height_m: float, k: float, c: float, off: float,
              ramp: float, ke: float, ce: float) -> tuple[float, float, bool]:
    """One backward-Euler step in place. state = [y, vy, x_heel, v_heel, x_cm, v_cm].

    Returns (vertical force F_y, friction force on the heel F_x (+ = forward), sliding).
    """
    y0, vy0, xh, vh, xc, vc = state[0], state[1], state[2], state[3], state[4], state[5]
    m = heel_mass_kg
    y1 = _solve_vertical(y0, vy0, load_n + m * G_M_S2, m, dt, k, c, off, ramp, ke, ce)
    vy1 = (y1 - y0) / dt
    fy = _force(y1, vy1, k, c, off, ramp, ke, ce)
    tan_theta = max(xh - xc, 0.0) / leg_height_m  # only a leg ahead of the CM pushes the heel
    drive = fy * tan_theta                         # forward, and brakes the CM
    f_stick = -(drive + m * vh / dt)             # friction that would stop the heel this step
    cap = mu * fy
    if abs(f_stick) <= cap:
        fx = f_stick
        vh1 = 0.0
        sliding = False
    else:
        fx = -cap if f_stick < 0.0 else cap
        vh1 = vh + dt * (drive + fx) / m
        sliding = True
    vc1 = vc - dt * drive / body_mass_kg
    state[0] = y1
    state[1] = vy1
    state[2] = xh + dt * vh1
    state[3] = vh1
    state[4] = xc + dt * vc1
    state[5] = vc1
    return fy, fx, sliding


_force_nb = njit(cache=True)(_force)
_dforce_dy_nb = njit(cache=True)(_dforce_dy)


@njit(cache=True)
def _solve_vertical_nb(y0, v0, load_n, m, dt, k, c, off, ramp, ke, ce):  # type: ignore[no-untyped-def]
    lo = min(y0, 0.0) - 1.0
    y = y0 + dt * v0 + dt * dt * load_n / m
    if y <= 0.0:
        return y
    hi = y
    for _ in range(100):
        gy = m * ((y - y0) / dt - v0) / dt - load_n + _force_nb(y, (y - y0) / dt, k, c, off, ramp,
                                                                ke, ce)
        if gy > 0.0:
            hi = y
        else:
            lo = y
        if abs(gy) < 1e-9 * (1.0 + abs(load_n)) or hi - lo < 1e-15:
            break
        dg = m / (dt * dt) + _dforce_dy_nb(y, y0, dt, k, c, off, ramp, ke, ce)
        yn = y - gy / dg
        if not (lo < yn < hi):
            yn = 0.5 * (lo + hi)
        y = yn
    return y


@njit(cache=True)
def _run_nb(state, loads, dt, mu, mh, mb, H, k, c, off, ramp, ke, ce, out):  # type: ignore[no-untyped-def]
    g = 9.81
    for i in range(loads.shape[0]):
        y0, vy0, xh, vh, xc, vc = state[0], state[1], state[2], state[3], state[4], state[5]
        y1 = _solve_vertical_nb(y0, vy0, loads[i] + mh * g, mh, dt, k, c, off, ramp, ke, ce)
        vy1 = (y1 - y0) / dt
        fy = _force_nb(y1, vy1, k, c, off, ramp, ke, ce)
        drive = fy * max(xh - xc, 0.0) / H
        f_stick = -(drive + mh * vh / dt)
        cap = mu * fy
        if abs(f_stick) <= cap:
            fx = f_stick
            vh1 = 0.0
            sl = 0.0
        else:
            fx = -cap if f_stick < 0.0 else cap
            vh1 = vh + dt * (drive + fx) / mh
            sl = 1.0
        vc1 = vc - dt * drive / mb
        state[0] = y1
        state[1] = vy1
        state[2] = xh + dt * vh1
        state[3] = vh1
        state[4] = xc + dt * vc1
        state[5] = vc1
        out[i, 0] = fy
        out[i, 1] = fx
        out[i, 2] = sl
        out[i, 3] = state[2]
        out[i, 4] = vh1
        out[i, 5] = y1
        out[i, 6] = vc1


@dataclass(frozen=True)
class HeelSlipParams:
    """Reduced heel-slip model (MOS). Calibration: ``lead_time_s``, ``heel_speed_ratio``."""

    cof_a: float = 0.1
    cm_velocity_m_s: float = 1.61
    body_mass_kg: float = 80.0
    heel_mass_fraction: float = 0.06       # foot + shank (Winter's tables: 0.0145 + 0.0465)
    leg_height_m: float = 0.9
    lead_time_s: float = 0.0980            # heel ahead of CM at HS = lead_time * CMV_x
    heel_speed_ratio: float = 0.2834       # heel forward speed at HS / CMV_x
    heel_strike_velocity_m_s: float = 0.3  # downward heel speed at contact
    duration_s: float = 0.4
    dt_s: float = 1.0e-4
    law: ContactLaw = HEEL
    load_rise_s: float = 0.1               # vertical load rises to 1.15 BW (weight acceptance)

    def __post_init__(self) -> None:
        checks.positive(self, "body_mass_kg", "heel_mass_fraction", "leg_height_m", "duration_s",
                        "dt_s", "load_rise_s", label="heel_contact: ")
        checks.non_negative(self, "cof_a", label="heel_contact: ")


@dataclass
class HeelSlipResult:
    t_s: np.ndarray                 # time after heel strike [s]
    normal_force_n: np.ndarray      # F_y on the heel
    friction_force_n: np.ndarray    # horizontal force on the heel (+ forward; braking < 0)
    sliding: np.ndarray             # bool
    heel_displacement_m: np.ndarray
    heel_velocity_m_s: np.ndarray
    penetration_m: np.ndarray
    cm_velocity_m_s: np.ndarray
    cof_a: float = 0.0

    @property
    def final_displacement_m(self) -> float:
        return float(self.heel_displacement_m[-1])


def load_profile_n(t_s: np.ndarray, body_mass_kg: float, rise_s: float) -> np.ndarray:
    """Vertical leg load during weight acceptance: smooth rise to 1.15 BW, then 0.8 BW plateau."""
    bw = body_mass_kg * G_M_S2
    s = np.clip(t_s / rise_s, 0.0, 1.0)
    rise = 1.15 * bw * (3 * s**2 - 2 * s**3)
    s2 = np.clip((t_s - rise_s) / (2 * rise_s), 0.0, 1.0)
    return rise - 0.35 * bw * (3 * s2**2 - 2 * s2**3)


def simulate_heel_slip(p: HeelSlipParams, use_numba: bool = True) -> HeelSlipResult:
    """Integrate the reduced seed-001 model from heel strike for ``duration_s``."""
    n = max(1, round(p.duration_s / p.dt_s))
    t = (np.arange(n) + 1) * p.dt_s
    loads = load_profile_n(t, p.body_mass_kg, p.load_rise_s)
    mh = p.heel_mass_fraction * p.body_mass_kg
    v = p.cm_velocity_m_s
    state = np.array([0.0, p.heel_strike_velocity_m_s, p.lead_time_s * v, p.heel_speed_ratio * v,
                      0.0, v])
    x0 = state[2]
    law = p.law
    args = (law.k, law.c, law.offset_n, law.offset_ramp_m, law.k_exp, law.c_exp)
    out = np.zeros((n, 7))
    if use_numba:
        _run_nb(state, loads, p.dt_s, p.cof_a, mh, p.body_mass_kg, p.leg_height_m, *args, out)
    else:
        for i in range(n):
            fy, fx, sl = step_heel(state, float(loads[i]), p.dt_s, p.cof_a, mh, p.body_mass_kg,
                                   p.leg_height_m, *args)
            out[i] = (fy, fx, float(sl), state[2], state[3], state[0], state[5])
    return HeelSlipResult(t, out[:, 0], out[:, 1], out[:, 2] > 0.5, out[:, 3] - x0, out[:, 4],
                          out[:, 5], out[:, 6], p.cof_a)


def heel_displacement_400ms_m(cof_a: float, cm_velocity_m_s: float, **kw: Any) -> float:
    """MOS's outcome: forward heel displacement 400 ms after heel strike [m]."""
    return simulate_heel_slip(HeelSlipParams(cof_a=cof_a, cm_velocity_m_s=cm_velocity_m_s,
                                             duration_s=0.4, **kw)).final_displacement_m


def slip_boundary_cof(cm_velocity_m_s: float, threshold_m: float = 0.03, lo: float = 0.02,
                      hi: float = 0.6, tol: float = 1e-3, **kw: float) -> float:
    """Largest COF_A at which the heel still slides ``threshold_m`` within 400 ms (bisection)."""
    if heel_displacement_400ms_m(hi, cm_velocity_m_s, **kw) >= threshold_m:
        return hi
    if heel_displacement_400ms_m(lo, cm_velocity_m_s, **kw) < threshold_m:
        return lo
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if heel_displacement_400ms_m(mid, cm_velocity_m_s, **kw) >= threshold_m:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)
