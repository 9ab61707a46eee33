"""Ground reaction force profiles and stance kinematics (SFI Sec. 4; MOS).

Forces are the ground reaction ON the shoe in the shoe frame (x forward, y left, F_z > 0 in
contact; braking shear at heel strike is F_x < 0), sampled at the sensor rate (100 Hz).

* ``normal``: double-hump vertical force (1.15 BW at S = 23 %, 0.75 BW at 50 %, 1.12 BW at 77 %),
  braking then propulsive F_x (peak RCOF in weight acceptance ~0.22, MOS: 0.246 +- 0.014),
  small medio-lateral F_y. Monotone cubic (PCHIP) through the knots below.
* ``delayed_slip`` (SFI Sec. 4): the required COF rises to mu_dynamic at 70 ms after
  heel strike (partial slip from S = 8 %), then whole-patch slip with
  RCOF from mu_dynamic up to 1.3 mu_dynamic at the peak slide speed (a speed-strengthening
  lubricated contact) until 45 % of stance; the normal force drops during the slip (up to 25 %);
  after the slip the required COF stays below 0.9 mu_dynamic.
* ``slip_and_stop``: slips from heel strike and stops after 130 ms, with the same sliding
  friction, normal-force drop and post-slip limit.
* ``heel_slip``: the first 400 ms come from the seed-001 heel model (effect ``heel_contact``),
  then the normal profile, its shear held below 0.9 COF_A (the post-slip limit).

During global slip the heel slides forward with a half-sine speed profile (peak
``slip_peak_speed_m_s``); the heel displacement is its integral.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import PchipInterpolator

from shoe_floor_ros.sim.scene import Scene

G_M_S2 = 9.81
_S = np.array([0.0, 0.03, 0.10, 0.23, 0.50, 0.77, 0.90, 0.97, 1.0])
_FZ = np.array([0.0, 0.30, 0.85, 1.15, 0.75, 1.12, 0.70, 0.15, 0.0])
_SX = np.array([0.0, 0.03, 0.12, 0.30, 0.50, 0.70, 0.85, 0.97, 1.0])
_FX = np.array([0.0, -0.07, -0.19, -0.10, 0.0, 0.12, 0.20, 0.04, 0.0])
_SY = np.array([0.0, 0.10, 0.50, 0.90, 1.0])
_FY = np.array([0.0, 0.03, -0.05, -0.04, 0.0])   # left foot: +y lateral at HS, medial (-y) after
_fz = PchipInterpolator(_S, _FZ)
_fx = PchipInterpolator(_SX, _FX)
_fy = PchipInterpolator(_SY, _FY)

SLIP_ONSET_S = {"delayed_slip": 0.070, "slip_and_stop": 0.0}   # after heel strike [s]
SLIP_END = {"delayed_slip": ("stance", 0.45), "slip_and_stop": ("time", 0.130)}
# delayed slip before the onset: required COF / mu_dynamic against the time since heel strike [s]
# (the shape of core.friction.synthetic's delayed-slip RCOF, reaching the cone at the onset)
PRE_ONSET_TAU = (0.0, 0.020, SLIP_ONSET_S["delayed_slip"])
PRE_ONSET_RATIO = (0.0, 0.2, 1.0)
SLIP_SPEED_GAIN = 0.3     # sliding RCOF / mu_dynamic - 1 at the peak slide speed
POST_SLIP_RATIO = 0.9     # after a slip, required COF <= this x mu_dynamic


def _cap_after_slip(grf: np.ndarray, after: np.ndarray, mu_d: float) -> None:
    """After a slip the walker keeps the demand below the floor's COF (a cautious push-off):
    |F_t| <= POST_SLIP_RATIO mu_d F_z on the ``after`` samples, direction kept (in place)."""
    shear = np.hypot(grf[:, 0], grf[:, 1])
    cap = POST_SLIP_RATIO * mu_d * grf[:, 2]
    scale = np.where(after & (shear > cap), cap / np.maximum(shear, 1e-12), 1.0)
    grf[:, 0] *= scale
    grf[:, 1] *= scale


def normal_profile_bw(stance_fraction: np.ndarray, foot: str = "left") -> np.ndarray:
    """(n, 3) normal-walking GRF in body weights at stance fractions S in [0, 1]."""
    s = np.clip(np.asarray(stance_fraction, float), 0.0, 1.0)
    side = 1.0 if foot == "left" else -1.0
    return np.stack([_fx(s), side * _fy(s), np.maximum(_fz(s), 0.0)], axis=1)


def stance_duration_s(speed_m_s: float) -> float:
    """0.65 s at 1.3 m/s (SFI: slip-and-stop 130 ms ~ S 20 %), shorter when faster."""
    return 0.65 * (1.3 / speed_m_s) ** 0.6


@dataclass
class Kinematics:
    """Per-sample stance state of one foot (the base product every effect may read)."""

    foot: str
    t_s: np.ndarray                # (n,) time since the first sample [s]
    stamp_ns: np.ndarray           # (n,) int64 host-clock stamps (fixed epoch)
    in_contact: np.ndarray         # (n,) bool
    stance_fraction: np.ndarray    # (n,) 0..1 (0 in swing)
    step_index: np.ndarray         # (n,) int (-1 in swing)
    grf_n: np.ndarray              # (n, 3) ground reaction on the shoe, shoe frame [N]
    global_slip: np.ndarray        # (n,) bool
    slip_fraction: np.ndarray      # (n,) prescribed slipping fraction of the patch
    slip_velocity_m_s: np.ndarray  # (n, 2) heel velocity on the floor
    heel_displacement_m: np.ndarray  # (n,) since this step's heel strike
    mu_static: float
    mu_dynamic: float
    heel_strike_s: np.ndarray      # (steps,)
    toe_off_s: np.ndarray
    stance_s: float

    @property
    def n(self) -> int:
        return int(self.t_s.size)

    @property
    def available_cof(self) -> np.ndarray:
        """mu in force: static while the patch holds; in global slip the sliding COF, i.e. the
        prescribed shear / F_z (mu_dynamic, strengthened with the slide speed)."""
        fz = self.grf_n[:, 2]
        sliding = np.hypot(self.grf_n[:, 0], self.grf_n[:, 1]) / np.where(fz > 0, fz, 1.0)
        return np.where(self.global_slip & (fz > 0), np.maximum(sliding, self.mu_dynamic),
                        self.mu_static)


def sample_times(scene: Scene) -> tuple[np.ndarray, np.ndarray, float, float]:
    """(t_s, stamp_ns, stance_s, cycle_s) for the whole scene (both feet, fixed epoch)."""
    g = scene.gait
    stance = g.stance_s or stance_duration_s(scene.subject.speed_m_s)
    swing = g.swing_s or 0.613 * stance
    cycle = stance + swing
    offset = 0.5 * cycle if len(scene.feet) > 1 else 0.0
    end = g.first_heel_strike_s + (scene.steps - 1) * cycle + offset + stance + 0.1
    n = int(np.ceil(end * scene.rate_hz)) + 1
    k = np.arange(n, dtype=np.int64)
    stamp = scene.start_stamp_ns + np.round(k * (1e9 / scene.rate_hz)).astype(np.int64)
    return k / scene.rate_hz, stamp, stance, cycle


def build_kinematics(scene: Scene, foot: str, heel: object | None = None) -> Kinematics:
    """Stance state for ``foot``; ``heel`` is the heel_contact product (gait ``heel_slip``).
    Gait ``contact_truth`` comes from the independent truth model (:mod:`.truth`)."""
    if scene.gait.kind == "contact_truth":
        from shoe_floor_ros.sim.truth.scene_kinematics import truth_kinematics
        return truth_kinematics(scene, foot)
    t, stamp, stance, cycle = sample_times(scene)
    n = t.size
    bw = scene.subject.mass_kg * G_M_S2
    mu_s, mu_d = scene.floor.mu
    g = scene.gait
    offset = 0.5 * cycle if foot != scene.feet[0] else 0.0
    hs = g.first_heel_strike_s + offset + cycle * np.arange(scene.steps)
    to = hs + stance
    contact = np.zeros(n, bool)
    sfrac = np.zeros(n)
    step = np.full(n, -1, np.int64)
    tau = np.zeros(n)                       # time since this step's heel strike
    for j, (a, b) in enumerate(zip(hs, to)):
        m = (t >= a) & (t <= b)
        contact |= m
        sfrac[m] = (t[m] - a) / stance
        step[m] = j
        tau[m] = t[m] - a
    grf = normal_profile_bw(sfrac, foot) * bw
    grf[~contact] = 0.0
    gslip = np.zeros(n, bool)
    sfr = np.zeros(n)
    vel = np.zeros((n, 2))
    disp = np.zeros(n)
    kind = g.kind
    peak_speed = {"delayed_slip": 0.6, "slip_and_stop": 0.5, "heel_slip": 0.0}.get(kind, 0.0)
    if kind in SLIP_ONSET_S:
        t_on = SLIP_ONSET_S[kind]
        how, val = SLIP_END[kind]
        t_end = val * stance if how == "stance" else val
        in_slip = contact & (tau >= t_on) & (tau <= t_end)
        gslip = in_slip
        ph = np.where(in_slip, (tau - t_on) / max(t_end - t_on, 1e-9), 0.0)
        bump = np.sin(np.pi * np.clip(ph, 0.0, 1.0))
        grf[:, 2] = np.where(in_slip, grf[:, 2] * (1.0 - 0.25 * bump), grf[:, 2])
        # friction on the shoe opposes the forward slide, no lateral shear; on the lubricated
        # floor it strengthens with the slide speed: RCOF = mu_d at the onset and the end, up
        # to (1 + SLIP_SPEED_GAIN) mu_d at the peak speed (SFI Sec. 4: ~0.13 after onset)
        grf[:, 0] = np.where(in_slip, -mu_d * (1.0 + SLIP_SPEED_GAIN * bump) * grf[:, 2], grf[:, 0])
        grf[:, 1] = np.where(in_slip, 0.0, grf[:, 1])
        _cap_after_slip(grf, contact & (tau > t_end), mu_d)
        vel[:, 0] = np.where(in_slip, peak_speed * bump, 0.0)
        sfr = np.where(in_slip, 1.0, 0.0)
        if kind == "delayed_slip":
            # the whole patch slips at RCOF ~ mu_dynamic (SFI Sec. 4), so before the onset
            # the required COF stays below it: the tangential force keeps the normal profile's
            # direction while its ratio to F_z rises to mu_dynamic at the onset
            pre = contact & (tau < t_on)
            ratio = mu_d * np.interp(tau, PRE_ONSET_TAU, PRE_ONSET_RATIO)
            shear = np.hypot(grf[:, 0], grf[:, 1])
            scale = np.where(pre & (shear > 0), ratio * grf[:, 2] / np.maximum(shear, 1e-12), 1.0)
            grf[:, 0] *= np.minimum(scale, 1.0)
            grf[:, 1] *= np.minimum(scale, 1.0)
            # partial slip from S = 8 % growing to the whole patch at onset (SFI Sec. 4)
            s_on = t_on / stance
            ramp = contact & (sfrac >= 0.08) & (tau < t_on)
            sfr = np.where(ramp, np.clip((sfrac - 0.08) / max(s_on - 0.08, 1e-9), 0, 1), sfr)
    elif kind == "heel_slip":
        if heel is None:
            raise ValueError("gait 'heel_slip' needs the heel_contact product")
        ht = np.asarray(heel.t_s)                              # type: ignore[attr-defined]
        w = contact & (tau <= ht[-1])
        fy_h = np.interp(tau, ht, heel.normal_force_n)          # type: ignore[attr-defined]
        fx_h = np.interp(tau, ht, heel.friction_force_n)        # type: ignore[attr-defined]
        sl = np.interp(tau, ht, heel.sliding.astype(float)) > 0.5  # type: ignore[attr-defined]
        vh = np.interp(tau, ht, heel.heel_velocity_m_s)         # type: ignore[attr-defined]
        # after the model window, blend into the normal profile over 50 ms
        blend = np.clip((tau - ht[-1]) / 0.05, 0.0, 1.0)
        wb = contact & (tau > ht[-1]) & (blend < 1.0)
        for c, v in ((2, heel.normal_force_n[-1]),   # type: ignore[attr-defined]
                     (0, heel.friction_force_n[-1]), (1, 0.0)):             # type: ignore[attr-defined]
            grf[:, c] = np.where(wb, (1 - blend) * v + blend * grf[:, c], grf[:, c])
        grf[:, 2] = np.where(w, fy_h, grf[:, 2])
        grf[:, 0] = np.where(w, fx_h, grf[:, 0])
        grf[:, 1] = np.where(w, 0.0, grf[:, 1])
        gslip = w & sl
        sfr = np.where(gslip, 1.0, 0.0)
        vel[:, 0] = np.where(w, vh, 0.0)
        mu_s = mu_d = float(heel.cof_a)                         # type: ignore[attr-defined]
        _cap_after_slip(grf, contact & (tau > ht[-1]), mu_d)
    # heel displacement: integral of the slide speed within each step (trapezoid)
    dt = 1.0 / scene.rate_hz
    for j in range(scene.steps):
        m = step == j
        if m.any():
            v = vel[m, 0]
            disp[m] = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * dt)])
    if kind == "heel_slip" and heel is not None:
        xh = np.interp(tau, heel.t_s, heel.heel_displacement_m)   # type: ignore[attr-defined]
        disp = np.where(contact & (tau <= heel.t_s[-1]), xh,       # type: ignore[attr-defined]
                        np.where(contact, np.nan, 0.0))
        # after the model window the heel stays where it stopped
        for j in range(scene.steps):
            m = step == j
            d = disp[m]
            last = 0.0
            for i in range(d.size):
                if np.isnan(d[i]):
                    d[i] = last
                else:
                    last = d[i]
            disp[m] = d
    return Kinematics(foot, t, stamp, contact, sfrac, step, grf, gslip, sfr, vel, disp, mu_s, mu_d,
                      hs, to, stance)
