"""A randomised population of stances for validating the slip alerts.

Trials of ``stances_per_trial`` consecutive stances of one walker on one floor (so an online COF
estimate can learn from a trial's earlier slides). Per trial: floor (dry, wet, soap, oil-like),
its true static / kinetic COF and their speed dependence, and the COF *given to the analysis*:
the true one times a factor in [1 - mismatch, 1 + mismatch] (a tribometer reading; default
+-25 %). Per stance: walking speed, body weight, sole hardness and thickness, the sole's shape,
the shear demand of braking and push-off, heel-strike speed, leg compliance, how fast the body
follows a sliding foot and how the walker reacts. Slips are not drawn: they emerge (heel-strike
slips, push-off slips, slip-and-recover, partial slip without global slip) and the outcome is
counted by :mod:`.events`. The split is by trial seed: even seeds tune, odd seeds test.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from shoe_floor_ros.sim.truth.foundation import SoleShape
from shoe_floor_ros.sim.truth.stance import StanceParams

# floor: (mu_static range, mu_kinetic / mu_static range, speed gain range, weight)
FLOORS: dict[str, tuple[tuple[float, float], tuple[float, float], tuple[float, float], float]] = {
    "dry": ((0.60, 1.00), (0.70, 0.90), (-0.15, 0.0), 0.30),
    "wet": ((0.20, 0.34), (0.70, 0.90), (0.0, 0.2), 0.25),
    "soap": ((0.10, 0.22), (0.50, 0.80), (0.0, 0.3), 0.25),
    "oil": ((0.14, 0.28), (0.60, 0.85), (0.2, 0.6), 0.20),
}
SPLITS = ("tune", "test")


@dataclass(frozen=True)
class Trial:
    seed: int
    floor: str
    mu_static: float
    mu_kinetic: float
    configured_mu_static: float    # what the analysis is told
    configured_mu_kinetic: float
    stances: tuple[StanceParams, ...]

    @property
    def split(self) -> str:
        return split_of(self.seed)

    @property
    def cof_error(self) -> float:
        """configured / true - 1."""
        return self.configured_mu_kinetic / self.mu_kinetic - 1.0


def split_of(seed: int) -> str:
    return SPLITS[seed % 2]


def _u(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(rng.uniform(lo, hi))


def draw_trial(seed: int, stances_per_trial: int = 4, mismatch: float = 0.25) -> Trial:
    rng = np.random.default_rng([12, seed])
    names = list(FLOORS)
    w = np.array([FLOORS[n][3] for n in names])
    floor = names[int(rng.choice(len(names), p=w / w.sum()))]
    (s_lo, s_hi), (k_lo, k_hi), (g_lo, g_hi), _ = FLOORS[floor]
    mu_s = _u(rng, s_lo, s_hi)
    mu_k = mu_s * _u(rng, k_lo, k_hi)
    gain = _u(rng, g_lo, g_hi)
    err = _u(rng, -mismatch, mismatch)
    mass = _u(rng, 50.0, 110.0)
    shore = _u(rng, 40.0, 85.0)
    thick = _u(rng, 0.004, 0.010)
    cautious = floor != "dry" and rng.random() < 0.35   # a walker who knows the floor is slippery
    stances = []
    for _ in range(stances_per_trial):
        speed = _u(rng, 0.9, 1.7)
        demand = (0.85 if cautious else 1.0) * (speed / 1.3) ** 0.5
        shape = SoleShape(heel_round_m=_u(rng, 0.002, 0.006), arch_m=_u(rng, 0.001, 0.005),
                          toe_spring_m=_u(rng, 0.003, 0.009), camber_m=_u(rng, 0.0005, 0.0025),
                          alpha=_u(rng, 1.0, 1.6),
                          depth_ref_m=0.003 + 0.004 * (85.0 - shore) / 45.0)
        stances.append(StanceParams(
            body_mass_kg=mass, speed_m_s=speed, shore_a=shore, sole_thickness_m=thick,
            mu_static=mu_s, mu_kinetic=mu_k, mu_speed_gain=gain,
            mu_speed_ref_m_s=_u(rng, 0.1, 0.5),
            braking_rcof=demand * _u(rng, 0.15, 0.27), push_rcof=demand * _u(rng, 0.14, 0.26),
            lateral_rcof=_u(rng, 0.01, 0.06),
            fz_peak1_bw=_u(rng, 1.05, 1.30), fz_valley_bw=_u(rng, 0.60, 0.85),
            fz_peak2_bw=_u(rng, 1.00, 1.20), heel_velocity_m_s=_u(rng, 0.0, 0.04),
            leg_stiffness_n_m=math.exp(_u(rng, math.log(3000.0), math.log(12000.0))),
            leg_damping_n_s_m=_u(rng, 20.0, 120.0),
            follow_tau_s=math.exp(_u(rng, math.log(0.05), math.log(0.8))),
            react_disp_m=_u(rng, 0.01, 0.04), react_delay_s=_u(rng, 0.10, 0.25),
            react_gain=_u(rng, 0.1, 0.8),
            theta_hs_rad=_u(rng, 0.2, 0.4), theta_to_rad=-_u(rng, 0.4, 0.7), shape=shape))
    f = 1.0 + err
    return Trial(seed, floor, mu_s, mu_k, mu_s * f, mu_k * f, tuple(stances))


def population(n_trials: int, first_seed: int = 0, stances_per_trial: int = 4,
               mismatch: float = 0.25) -> list[Trial]:
    """``n_trials`` trials (seeds ``first_seed`` ...); tuning/test by :func:`split_of`."""
    return [draw_trial(s, stances_per_trial, mismatch)
            for s in range(first_seed, first_seed + n_trials)]
