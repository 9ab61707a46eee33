"""One stance of the truth model: rolling foundation + brush contact + foot on leg compliance.

docs/validation.md describes the model. Inputs are physical (:class:`StanceParams`); slip is not
scheduled anywhere: the leg pushes the foot with the walking shear demand ``P(S) = -r(S) F_z(S)``
(the ground reaction an unperturbed step would need), the bristles hold it while they can, and
the foot slides where they cannot. Integrated at 1 ms x ``substeps`` (chosen from the contact
stiffness so that omega dt <= 0.25, semi-implicit: stable for any load and COF).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import PchipInterpolator

from shoe_floor_ros.core import checks
from shoe_floor_ros.sim.truth import brush_numba, brush_numpy
from shoe_floor_ros.sim.truth.foundation import (
    Elements,
    SoleShape,
    element_loads,
    elements_for,
    foundation_stiffness,
    pitch_profile,
    pressure_at,
)

G_M_S2 = 9.81
SLIDING_SPEED_M_S = 0.05          # truth: the foot slides above this speed
BACKENDS: dict[str, Callable[..., None]] = {"numba": brush_numba.integrate,
                                            "numpy": brush_numpy.integrate}


def youngs_from_shore_a_pa(shore_a: float) -> float:
    """Young's modulus from Shore A (Qi, Joyce & Boyce 2003, Rubber Chem. Technol. 76) - a
    different relation from the detector's (Gent's, core.friction.material)."""
    s = float(shore_a)
    return 1e6 * 0.0981 * (56.0 + 7.62336 * s) / (0.137505 * (254.0 - 2.54 * s))


@dataclass(frozen=True)
class StanceParams:
    """Physical parameters of one stance (SI units)."""

    body_mass_kg: float = 80.0
    speed_m_s: float = 1.3
    shore_a: float = 70.0
    sole_thickness_m: float = 0.005
    mu_static: float = 0.9
    mu_kinetic: float = 0.7
    mu_speed_gain: float = 0.0       # mu_k(v) = mu_k (1 + gain (1 - exp(-v / v_ref)))
    mu_speed_ref_m_s: float = 0.3
    braking_rcof: float = 0.20       # peak shear demand / F_z in weight acceptance
    push_rcof: float = 0.20          # ... in push-off
    lateral_rcof: float = 0.04
    fz_peak1_bw: float = 1.15
    fz_valley_bw: float = 0.75
    fz_peak2_bw: float = 1.10
    heel_velocity_m_s: float = 0.02  # forward foot speed at heel strike
    leg_stiffness_n_m: float = 6000.0
    leg_damping_n_s_m: float = 60.0
    follow_tau_s: float = 0.3        # the body follows a sliding foot with this time constant
    react_disp_m: float = 0.02       # the walker reacts once the foot slid this far ...
    react_delay_s: float = 0.15      # ... after this delay ...
    react_gain: float = 0.3          # ... reducing the shear demand to this fraction
    theta_hs_rad: float = 0.30
    theta_to_rad: float = -0.55
    shape: SoleShape = field(default_factory=SoleShape)

    def __post_init__(self) -> None:
        pos = ("body_mass_kg", "speed_m_s", "sole_thickness_m", "mu_static", "mu_kinetic",
               "mu_speed_ref_m_s", "fz_peak1_bw", "fz_valley_bw", "fz_peak2_bw",
               "leg_stiffness_n_m", "follow_tau_s", "react_disp_m")
        checks.positive(self, *pos, label="StanceParams.")
        checks.non_negative(self, "braking_rcof", "push_rcof", "lateral_rcof", "heel_velocity_m_s",
                            "leg_damping_n_s_m", "react_delay_s", "react_gain", label="StanceParams.")
        if self.mu_kinetic > self.mu_static:
            raise ValueError(f"mu_kinetic {self.mu_kinetic} > mu_static {self.mu_static}")
        if not 0.0 < self.shore_a < 100.0:
            raise ValueError(f"shore_a must be in (0, 100), got {self.shore_a}")

    @property
    def body_weight_n(self) -> float:
        return self.body_mass_kg * G_M_S2

    @property
    def stance_s(self) -> float:
        return 0.65 * (1.3 / self.speed_m_s) ** 0.6

    @property
    def foot_mass_kg(self) -> float:
        return 1.2 + 0.015 * self.body_mass_kg


_FZ_S = np.array([0.0, 0.03, 0.12, 0.24, 0.50, 0.76, 0.90, 0.97, 1.0])
_RX_S = np.array([0.0, 0.02, 0.10, 0.20, 0.35, 0.50, 0.65, 0.80, 0.90, 0.95, 1.0])


def normal_force_n(p: StanceParams, s: np.ndarray) -> np.ndarray:
    a, v, b = p.fz_peak1_bw, p.fz_valley_bw, p.fz_peak2_bw
    knots = np.array([0.0, 0.25 * a, 0.85 * a, a, v, b, 0.7 * b, 0.15 * b, 0.0])
    return np.maximum(PchipInterpolator(_FZ_S, knots)(np.clip(s, 0, 1)), 0.0) * p.body_weight_n


def demand_ratio(p: StanceParams, s: np.ndarray) -> np.ndarray:
    """(n, 2) shear demand / F_z in the ground-reaction convention (braking: x < 0): the
    ratio an unperturbed step would need, not a slip schedule."""
    rb, rp = p.braking_rcof, p.push_rcof
    # inverted-pendulum reading (F_x / F_z ~ (x_foot - x_com) / h): largest just after heel
    # strike, falling as the body passes over the foot, rising again through push-off to toe-off
    rx = np.array([-0.7 * rb, -rb, -0.8 * rb, -0.58 * rb, -0.3 * rb, 0.0, 0.35 * rp, 0.7 * rp,
                   0.9 * rp, rp, 1.1 * rp])
    sc = np.clip(s, 0, 1)
    ry = p.lateral_rcof * np.sin(np.pi * sc) * np.where(sc < 0.5, 1.0, -0.5)
    return np.stack([PchipInterpolator(_RX_S, rx)(sc), ry], axis=1)


@dataclass
class StanceTruth:
    """One integrated stance. Per output sample (``rate_hz``, from heel strike) and per ms."""

    params: StanceParams
    rate_hz: float
    elements: Elements
    k_w: float
    t_s: np.ndarray                 # (n,) since heel strike
    grf_n: np.ndarray               # (n, 3) floor force on the sole, shoe frame
    element_normal_n: np.ndarray    # (n, e)
    element_shear_n: np.ndarray     # (n, e, 2)
    theta_rad: np.ndarray           # (n,)
    depth_m: np.ndarray             # (n,)
    load_scale: np.ndarray          # (n,) continuum -> measured F_z factor
    foot_disp_m: np.ndarray         # (n, 2) sole displacement on the floor since heel strike
    foot_vel_m_s: np.ndarray        # (n, 2)
    slide_fraction: np.ndarray      # (n,) share of loaded elements sliding
    slide_load_fraction: np.ndarray  # (n,) share of F_z carried by sliding elements
    speed_ms: np.ndarray            # (n_ms,) foot speed per ms
    disp_ms: np.ndarray             # (n_ms, 2)
    slide_load_ms: np.ndarray       # (n_ms,)

    @property
    def n(self) -> int:
        return int(self.t_s.size)

    @property
    def sliding(self) -> np.ndarray:
        """Truth per sample: the foot slides (speed > 0.05 m/s)."""
        return np.hypot(self.foot_vel_m_s[:, 0], self.foot_vel_m_s[:, 1]) > SLIDING_SPEED_M_S

    @property
    def heel_displacement_m(self) -> np.ndarray:
        return np.hypot(self.foot_disp_m[:, 0], self.foot_disp_m[:, 1])

    def wrench(self) -> np.ndarray:
        """(n, 6) total wrench on the sole in the shoe frame about its origin (noise-free)."""
        el = self.elements
        fz = self.element_normal_n
        fx = self.element_shear_n[:, :, 0]
        fy = self.element_shear_n[:, :, 1]
        return np.stack([fx.sum(1), fy.sum(1), fz.sum(1), (el.y_m * fz).sum(1),
                         -(el.x_m * fz).sum(1), (el.x_m * fy - el.y_m * fx).sum(1)], axis=1)

    def pressure_at(self, i: int, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
        """Continuous truth pressure [Pa] of sample ``i`` at shoe-frame points."""
        return pressure_at(self.params.shape, self.k_w, float(self.theta_rad[i]),
                           float(self.depth_m[i]), float(self.load_scale[i]), x_m, y_m)

    def unit_average_pa(self, i: int, x_m: np.ndarray, y_m: np.ndarray, side_m: float = 0.01,
                        sub: int = 4) -> np.ndarray:
        """Pressure averaged over square units of ``side_m`` centred at the points (a PSECR unit
        reads the mean over its area, not the value at its centre)."""
        off = (np.arange(sub) + 0.5) / sub * side_m - 0.5 * side_m
        ox, oy = np.meshgrid(off, off)
        xs = np.asarray(x_m, float)[:, None] + ox.ravel()[None, :]
        ys = np.asarray(y_m, float)[:, None] + oy.ravel()[None, :]
        return self.pressure_at(i, xs, ys).mean(axis=1)


def substeps_for(p: StanceParams, elements: Elements, max_substeps: int = 64) -> tuple[int, float]:
    """(substeps per ms, bristle damping time constant) from the contact's shear stiffness."""
    k_total = bristle_stiffness_n_m(p, elements) * elements.n
    omega = math.sqrt(k_total / p.foot_mass_kg)
    sub = int(min(max_substeps, max(2, math.ceil(1e-3 * omega / 0.25))))
    return sub, 2.0 * 0.2 / omega          # damping ratio 0.2 on the stuck foot


def bristle_stiffness_n_m(p: StanceParams, elements: Elements) -> float:
    """Shear stiffness of one element: G A / h with G = E / 3 (incompressible rubber)."""
    return youngs_from_shore_a_pa(p.shore_a) / 3.0 * elements.area_m2 / p.sole_thickness_m


def simulate_stance(p: StanceParams, rate_hz: float = 100.0, backend: str = "numba"
                    ) -> StanceTruth:
    """Integrate one stance (heel strike at t = 0 to toe-off at ``p.stance_s``)."""
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {sorted(BACKENDS)}, got {backend!r}")
    out_every = 1000.0 / rate_hz
    if abs(out_every - round(out_every)) > 1e-9 or out_every < 1:
        raise ValueError(f"rate_hz must divide 1000 Hz, got {rate_hz}")
    every = round(out_every)
    el = elements_for(p.shape)
    n_ms = math.floor(p.stance_s * 1000.0) + 1
    t_ms = np.arange(n_ms) * 1e-3
    s = t_ms / p.stance_s
    fz = normal_force_n(p, s)
    theta = pitch_profile(p.theta_hs_rad, p.theta_to_rad)(np.clip(s, 0, 1))
    k_w = foundation_stiffness(p.shape, p.body_weight_n)
    normal, depth = element_loads(el, p.shape, theta, fz, k_w, backend)
    demand = -demand_ratio(p, s) * fz[:, None]            # leg force on the foot
    k_el = np.full(el.n, bristle_stiffness_n_m(p, el))
    sub, tau_b = substeps_for(p, el)
    n_out = (n_ms - 1) // every + 1
    u = np.zeros((n_ms, 2))
    v = np.zeros((n_ms, 2))
    f = np.zeros((n_ms, 2))
    sl = np.zeros(n_ms)
    sll = np.zeros(n_ms)
    fel = np.zeros((n_out, el.n, 2))
    BACKENDS[backend](np.ascontiguousarray(normal), np.ascontiguousarray(demand), k_el,
                      p.mu_static, p.mu_kinetic, p.mu_speed_gain, p.mu_speed_ref_m_s,
                      p.foot_mass_kg, p.leg_stiffness_n_m, p.leg_damping_n_s_m, p.follow_tau_s,
                      tau_b, p.react_disp_m, p.react_delay_s, p.react_gain,
                      p.heel_velocity_m_s, 0.0, sub, every, u, v, f, sl, sll, fel)
    idx = np.arange(n_out) * every
    cont = k_w * el.area_m2 * np.maximum(
        np.where(np.isfinite(depth), depth, -1.0)[:, None] - el.height_m[None, :]
        - el.x_m[None, :] * np.tan(theta)[:, None], 0.0) ** p.shape.alpha
    tot = cont.sum(axis=1)
    scale = np.where(tot > 0, normal.sum(axis=1) / np.where(tot > 0, tot, 1.0), 0.0)
    grf = np.concatenate([f[idx], fz[idx, None]], axis=1)
    speed = np.hypot(v[:, 0], v[:, 1])
    return StanceTruth(p, rate_hz, el, k_w, t_ms[idx], grf, normal[idx], fel, theta[idx],
                       depth[idx], scale[idx], u[idx], v[idx], sl[idx], sll[idx], speed, u, sll)
