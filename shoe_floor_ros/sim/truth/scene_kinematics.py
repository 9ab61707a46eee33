"""Scene gait ``contact_truth``: the base ``kinematics`` product from the truth model, so the
existing effects (``contact_pressure`` -> ``ft``, ``psecr``, ``sensor_noise``, ``camera``) and the
bag writer (:mod:`shoe_floor_ros.sim.bagout`) turn it into every signal the graph consumes.

Each step of each foot is one :func:`~.stance.simulate_stance` with the scene's subject, sole and
floor (``floor.mu_static`` / ``mu_dynamic`` are the *true* COF here; the analysis is given its
own). ``global_slip`` is the truth criterion (foot speed > 0.05 m/s), ``slip_fraction`` the share
of loaded brush elements sliding, ``heel_displacement_m`` the sole's travel since heel strike.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from shoe_floor_ros.sim.gait import Kinematics, sample_times
from shoe_floor_ros.sim.scene import Scene
from shoe_floor_ros.sim.truth.stance import StanceParams, StanceTruth, simulate_stance


@dataclass
class TruthKinematics(Kinematics):
    stances: list[StanceTruth] = field(default_factory=list)
    stance_of: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))   # (n,) or -1
    index_in: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))    # (n,)


def stance_params(scene: Scene) -> StanceParams:
    mu_s, mu_k = scene.floor.mu
    return StanceParams(body_mass_kg=scene.subject.mass_kg, speed_m_s=scene.subject.speed_m_s,
                        shore_a=scene.sole.shore_a, sole_thickness_m=scene.sole.thickness_m,
                        mu_static=mu_s, mu_kinetic=mu_k)


def truth_kinematics(scene: Scene, foot: str) -> TruthKinematics:
    if scene.gait.stance_s is not None:
        raise ValueError("gait 'contact_truth' derives the stance duration from the walking "
                         "speed; remove gait.stance_s")
    if abs(1000.0 / scene.rate_hz - round(1000.0 / scene.rate_hz)) > 1e-9:
        raise ValueError(f"gait 'contact_truth' needs a rate dividing 1000 Hz, got {scene.rate_hz}")
    p = stance_params(scene)
    t, stamp, stance, cycle = sample_times(scene)
    n = t.size
    offset = 0.5 * cycle if foot != scene.feet[0] else 0.0
    hs = scene.gait.first_heel_strike_s + offset + cycle * np.arange(scene.steps)
    truth = simulate_stance(p, scene.rate_hz)
    contact = np.zeros(n, bool)
    sfrac = np.zeros(n)
    step = np.full(n, -1, np.int64)
    grf = np.zeros((n, 3))
    gslip = np.zeros(n, bool)
    sfr = np.zeros(n)
    vel = np.zeros((n, 2))
    disp = np.zeros(n)
    owner = np.full(n, -1, np.int64)
    idx = np.zeros(n, np.int64)
    slid = truth.sliding
    for j, a in enumerate(hs):
        k0 = round(a * scene.rate_hz)
        for k in range(truth.n):
            i = k0 + k
            if i >= n:
                break
            contact[i] = truth.grf_n[k, 2] > 0.0
            sfrac[i] = truth.t_s[k] / stance
            step[i] = j
            grf[i] = truth.grf_n[k]
            gslip[i] = slid[k]
            sfr[i] = truth.slide_fraction[k]
            vel[i] = truth.foot_vel_m_s[k]
            disp[i] = truth.heel_displacement_m[k]
            owner[i] = j
            idx[i] = k
    return TruthKinematics(foot, t, stamp, contact, sfrac, step, grf, gslip, sfr, vel, disp,
                           p.mu_static, p.mu_kinetic, hs, hs + stance, stance,
                           [truth] * scene.steps, owner, idx)
