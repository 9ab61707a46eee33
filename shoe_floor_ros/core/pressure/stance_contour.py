"""Contact contour without vision: a configured sole outline clipped by the stance phase.

Heel contact (S = 0) -> flat foot (from ``flat_foot_from`` ~ 25 % of stance, SFI Fig. 8) ->
heel off (``heel_off_from``) -> toe (S = 1). Before flat foot the contact runs from the rear of the
sole to a front cut moving forward; after heel off it runs from a rear cut moving forward to the
toe. The polygon is returned in the contact frame B (origin at the rear cut on the shoe's centre
line, heading 0), with its pose in the shoe frame, source ``STANCE_MODEL``.

Also here: :class:`StancePhaseTracker`, the stance fraction S from the total normal force (heel
strike / toe-off thresholds with hysteresis, duration from the previous stance).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from shoe_floor_ros.core.checks import positive
from shoe_floor_ros.core.interfaces import ContactPolygon, ContourSource
from shoe_floor_ros.core.pressure.outline_numba import outline_between_nb


@dataclass
class SoleOutlineConfig:
    length_m: float = 0.27
    heel_width_m: float = 0.065
    ball_width_m: float = 0.095
    heel_round_m: float = 0.035       # rounding length at the heel
    toe_round_m: float = 0.06         # rounding length at the toe
    points_per_side: int = 40
    flat_foot_from: float = 0.25      # stance fraction at which the whole sole is down
    heel_off_from: float = 0.60
    initial_contact_fraction: float = 0.12   # contact length / sole length at heel strike
    final_contact_fraction: float = 0.22     # at toe-off

    def __post_init__(self) -> None:
        # the rounding lengths divide in the outline (0 was a ZeroDivisionError per frame)
        positive(self, "length_m", "heel_width_m", "ball_width_m", "heel_round_m", "toe_round_m",
                 label="outline.")
        if not 0 <= self.flat_foot_from <= self.heel_off_from <= 1:
            raise ValueError("need 0 <= flat_foot_from <= heel_off_from <= 1")
        if self.points_per_side < 3:
            raise ValueError("points_per_side must be >= 3")


def sole_half_width(cfg: SoleOutlineConfig, x_m: np.ndarray) -> np.ndarray:
    """Half-width of the outline at shoe-frame x (0 at both tips)."""
    x = np.asarray(x_m, float)
    L = cfg.length_m
    t = np.clip((x / L - 0.2) / 0.5, 0.0, 1.0)
    hw = 0.5 * (cfg.heel_width_m + (cfg.ball_width_m - cfg.heel_width_m) * t * t * (3 - 2 * t))
    r_h = np.sqrt(np.clip(1.0 - (1.0 - np.clip(x / cfg.heel_round_m, 0, 1)) ** 2, 0.0, 1.0))
    r_t = np.sqrt(np.clip(1.0 - (1.0 - np.clip((L - x) / cfg.toe_round_m, 0, 1)) ** 2, 0.0, 1.0))
    return np.where((x >= 0) & (x <= L), hw * r_h * r_t, 0.0)


def outline_between(cfg: SoleOutlineConfig, x0_m: float, x1_m: float,
                    use_numba: bool = True) -> ContactPolygon:
    """The outline clipped to shoe x in [x0, x1], expressed in B (origin (x0, 0)).

    ``use_numba``: one call of :func:`.outline_numba.outline_between_nb` (bit-identical);
    ``False``: this NumPy reference."""
    n = cfg.points_per_side
    if use_numba:
        x, y = outline_between_nb(float(x0_m), float(x1_m), int(n), float(cfg.length_m),
                                  float(cfg.heel_width_m), float(cfg.ball_width_m),
                                  float(cfg.heel_round_m), float(cfg.toe_round_m))
        return ContactPolygon(x, y, ContourSource.STANCE_MODEL, float(x0_m), 0.0, 0.0)
    xs = np.linspace(x0_m, x1_m, n)
    hw = sole_half_width(cfg, xs)
    # counter-clockwise: right branch y- forward, then left branch y+ backward; skip the
    # zero-width tips of the upper branch so no vertex is repeated
    xu, yu = xs[::-1], hw[::-1]
    keep = yu > 0
    x = np.concatenate([xs, xu[keep]]) - x0_m
    y = np.concatenate([-hw, yu[keep]])
    return ContactPolygon(x, y, ContourSource.STANCE_MODEL, float(x0_m), 0.0, 0.0)


def stance_contour(cfg: SoleOutlineConfig, stance_fraction: float,
                   use_numba: bool = True) -> ContactPolygon:
    """Contact part of the outline at stance fraction S in [0, 1] (clipped); ``use_numba``: as
    :func:`outline_between`."""
    s = min(max(float(stance_fraction) if math.isfinite(stance_fraction) else 0.5, 0.0), 1.0)
    L = cfg.length_m
    x0, x1 = 0.0, L
    if s < cfg.flat_foot_from and cfg.flat_foot_from > 0:
        a = cfg.initial_contact_fraction + (1 - cfg.initial_contact_fraction) * s / cfg.flat_foot_from
        x1 = a * L
    elif s > cfg.heel_off_from and cfg.heel_off_from < 1:
        t = (s - cfg.heel_off_from) / (1 - cfg.heel_off_from)
        x0 = t * (1 - cfg.final_contact_fraction) * L
    return outline_between(cfg, x0, x1, use_numba)


@dataclass
class StancePhaseConfig:
    heel_strike_n: float = 50.0       # F_z rising through this: heel strike
    toe_off_n: float = 30.0           # F_z falling through this: toe off (hysteresis)
    default_stance_s: float = 0.65
    min_stance_s: float = 0.2
    max_stance_s: float = 2.0


class StancePhaseTracker:
    """Online stance fraction S = (t - t_HS) / T_prev from the vertical force (None in swing)."""

    def __init__(self, cfg: StancePhaseConfig | None = None) -> None:
        self.cfg = cfg or StancePhaseConfig()
        self.in_stance = False
        self.t_strike_ns = 0
        self.stance_s = self.cfg.default_stance_s

    def update(self, stamp_ns: int, normal_force_n: float) -> float | None:
        c = self.cfg
        if not math.isfinite(normal_force_n):
            return self.fraction(stamp_ns) if self.in_stance else None
        if not self.in_stance and normal_force_n >= c.heel_strike_n:
            self.in_stance, self.t_strike_ns = True, int(stamp_ns)
        elif self.in_stance and normal_force_n < c.toe_off_n:
            dur = (int(stamp_ns) - self.t_strike_ns) * 1e-9
            if c.min_stance_s <= dur <= c.max_stance_s:
                self.stance_s = dur
            self.in_stance = False
        return self.fraction(stamp_ns) if self.in_stance else None

    def fraction(self, stamp_ns: int) -> float:
        return min(max((int(stamp_ns) - self.t_strike_ns) * 1e-9 / self.stance_s, 0.0), 1.0)
