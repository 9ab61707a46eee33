"""Synthetic contact patches and stance GRF profiles for tests and ``shoe-floor bench friction``.

Not a simulator (that is ``shoe_floor_ros/sim``): just enough shape to exercise the beam-spring
model the way SFI Sec. 4 describes the stance. A footprint of length l_s along x (contact
frame B, SFI Sec. 3.1), pressure = longitudinal heel/toe log-normal terms (Eq. 1) times a
lateral (1 - u^2) profile that is zero at both edges (the Eq. 2 edge constraints), scaled so that
sum p c^2 equals the normal force.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from shoe_floor_ros.core.interfaces import GridField, GridSpec

if TYPE_CHECKING:   # the predictor imports this module's helpers: no import cycle at run time
    from shoe_floor_ros.core.friction.alerts import Alert
    from shoe_floor_ros.core.friction.predictor import SlipPredictorConfig
    from shoe_floor_ros.core.friction.solver import FrictionResult


def _lognormal(x: np.ndarray, peak_m: float, sigma: float) -> np.ndarray:
    mu = np.log(max(peak_m, 1e-6)) + sigma * sigma          # mode of a log-normal = exp(mu - s^2)
    out = np.zeros_like(x)
    pos = x > 0
    out[pos] = np.exp(-(np.log(x[pos]) - mu) ** 2 / (2 * sigma * sigma)) / (x[pos] * sigma)
    return out


def footprint_field(length_m: float, width_m: float, cell_size_m: float, normal_force_n: float,
                    heel_fraction: float = 1.0, sigma: float = 0.4,
                    x0_m: float = 0.0) -> GridField:
    """Pressure [Pa] over a rounded footprint ``length_m`` x ``width_m`` starting at ``x0_m``.

    ``heel_fraction`` of the load is in a rear log-normal peak (at 30 % of the length), the rest
    in a front one (toe, at 25 % from the front).
    """
    length_m = max(length_m, cell_size_m)
    half_w = 0.5 * width_m
    grid = GridSpec.covering(x0_m, x0_m + length_m, -half_w, half_w, cell_size_m)
    xc, yc = grid.centres()
    s = np.clip((xc - x0_m) / length_m, 0.0, 1.0)
    # superellipse half-width: blunt heel and toe
    hw = half_w * np.power(np.clip(1.0 - np.abs(2.0 * s - 1.0) ** 4, 0.0, 1.0), 0.25)
    hw = np.maximum(hw, 0.5 * cell_size_m)
    u = yc / hw
    mask = (np.abs(u) < 1.0) & (xc > x0_m) & (xc < x0_m + length_m)
    xl = xc - x0_m
    fx = (heel_fraction * _lognormal(xl, 0.3 * length_m, sigma)
          + (1.0 - heel_fraction) * _lognormal(length_m - xl, 0.25 * length_m, sigma))
    p = np.where(mask, fx * np.clip(1.0 - u * u, 0.0, None) + 1e-3 * fx.max(), 0.0)
    total = p.sum() * grid.cell_area_m2
    if total > 0:
        p *= normal_force_n / total
    return GridField(grid, p, mask)


@dataclass
class StanceSample:
    t_s: float                 # time since heel strike
    fx_n: float                # friction demand on the shoe (braking < 0)
    fy_n: float
    fz_n: float
    contact_length_m: float
    heel_fraction: float
    contact_x0_m: float = 0.0      # rear edge of the contact in the frame fixed at heel strike


def normal_walking_fz(t_s: np.ndarray, stance_s: float = 0.65, body_weight_n: float = 785.0
                      ) -> np.ndarray:
    """Double-hump vertical GRF of level walking (heel-strike and push-off peaks ~1.1 BW)."""
    s = t_s / stance_s
    f = 1.1 * np.exp(-((s - 0.22) / 0.12) ** 2) + 1.1 * np.exp(-((s - 0.78) / 0.12) ** 2)
    f = np.maximum(f, 0.75 * np.sin(np.pi * np.clip(s, 0, 1)))
    return body_weight_n * f * np.clip(s / 0.03, 0.05, 1.0) * np.clip((1 - s) / 0.03, 0.0, 1.0)


def stance(rcof: np.ndarray, fz_n: np.ndarray, dt_s: float = 0.01, stance_s: float = 0.65,
           lateral_ratio: float = 0.15) -> list[StanceSample]:
    """Samples of a stance from an RCOF profile and a vertical force (demand = rcof * F_z).

    The shear is braking (F_x < 0) in the first half and propulsive after, with a small lateral
    part. The contact grows from the heel to full length by 25 % of stance, the load moves from
    the heel to the toe, and from 60 % of stance the heel lifts (the rear edge moves forward).
    """
    out = []
    for k, (r, fz) in enumerate(zip(rcof, fz_n, strict=True)):
        t = k * dt_s
        s = t / stance_s
        length = 0.04 + (0.24 - 0.04) * min(1.0, s / 0.25)
        x0 = 0.16 * float(np.clip((s - 0.6) / 0.4, 0.0, 1.0))
        heel = float(np.clip(1.0 - (s - 0.15) / 0.6, 0.0, 1.0))
        sign = -1.0 if s < 0.5 else 1.0
        shear = r * fz
        fx = sign * shear / np.hypot(1.0, lateral_ratio)
        out.append(StanceSample(t, float(fx), float(fx * lateral_ratio * sign), float(fz),
                                length - x0, heel, x0))
    return out


# --- the three gaits of SFI Sec. 4 (synthetic GRF profiles with the paper's features) ---

def _bump(t: np.ndarray, t0: float, w: float) -> np.ndarray:
    return np.exp(-((t - t0) / w) ** 2)


def gait_profiles(kind: str, dt_s: float = 0.01, stance_s: float = 0.65
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(t_s, rcof, fz_n)`` of a stance for ``kind``:

    - ``normal``: level walking, braking RCOF peak ~0.22 at S ~ 10 %, push-off ~0.2;
    - ``delayed_slip``: soap; RCOF rises to ~0.1 at 70 ms after heel strike and ~0.13 just after,
      then falls (slip ends ~45 % of stance);
    - ``slip_and_stop``: shear from heel strike with a normal force that drops shortly after
      heel strike (SFI Fig. 12);
    - ``slip_and_stop_normal_fz``: the same friction force with the normal-walking F_z (the
      paper's what-if: the model predicts termination earlier).
    """
    t = np.arange(0.0, stance_s, dt_s)
    fz_walk = normal_walking_fz(t, stance_s)
    if kind == "normal":
        rcof = 0.22 * _bump(t, 0.065, 0.035) + 0.2 * _bump(t, 0.55, 0.045)
        return t, rcof, fz_walk
    if kind == "delayed_slip":
        rcof = np.interp(t, [0.0, 0.02, 0.068, 0.10, 0.20, 0.268, 0.33, 0.65],
                         [0.0, 0.02, 0.10, 0.13, 0.11, 0.10, 0.04, 0.02])
        fz = fz_walk * (1.0 - 0.25 * _bump(t, 0.12, 0.05))
        return t, rcof, fz
    if kind.startswith("slip_and_stop"):
        fz_slip = fz_walk * (1.0 - 0.55 * _bump(t, 0.07, 0.06))
        rcof_slip = np.interp(t, [0.0, 0.035, 0.07, 0.113, 0.14, 0.20, 0.65],
                              [0.3, 0.164, 0.14, 0.10, 0.07, 0.05, 0.03])
        shear = rcof_slip * fz_slip
        if kind == "slip_and_stop_normal_fz":
            return t, shear / np.maximum(fz_walk, 1e-9), fz_walk
        return t, rcof_slip, fz_slip
    raise ValueError(f"unknown gait {kind!r}")


@dataclass
class StanceRun:
    samples: list[StanceSample]
    results: list[FrictionResult | None]   # per sample
    alerts: list[Alert]                    # every Alert, in order

    def first(self, kind: str) -> Alert | None:
        return next((a for a in self.alerts if a.type == kind), None)


def run_stance(kind: str, predictor_cfg: SlipPredictorConfig | None, cell_size_m: float = 0.004,
               width_m: float = 0.09, t0_ns: int = 1_000_000_000) -> StanceRun:
    """Feed a synthetic gait (:func:`gait_profiles`) through a :class:`SlipPredictor`."""
    from shoe_floor_ros.core.friction.predictor import SlipPredictor

    _t, rcof, fz = gait_profiles(kind)
    pred = SlipPredictor(predictor_cfg)
    samples = stance(rcof, fz)
    results: list[FrictionResult | None] = []
    alerts: list[Alert] = []
    for s in samples:
        fld = footprint_field(s.contact_length_m, width_m, cell_size_m, s.fz_n, s.heel_fraction,
                              x0_m=s.contact_x0_m)
        res, al = pred.update(t0_ns + round(s.t_s * 1e9), fld, s.fx_n, s.fy_n, s.fz_n)
        results.append(res)
        alerts += al
    return StanceRun(samples, results, alerts)
