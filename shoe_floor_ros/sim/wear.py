"""WEAR: Archard wear progression of an outsole with the maximum-wear-per-iteration cap.

Archard (WEAR Eq. 1): Δh_i = k p_i s per node and iteration. As in the paper the sliding
distance of each iteration is chosen so that the largest nodal wear of the iteration equals the
cap (0.2 mm default: "needed to achieve stability", smaller "unnecessarily long"); the last
iteration is shortened to land on the requested total distance. Worn volume is then exactly
k F_N s in total (Archard's law), whatever the cap.

Contact pressure per iteration (reading; WEAR used LS-Dyna FE): a Winkler elastic layer of the
sole's thickness h and Young's modulus E (Gent, from Shore A), p = (E / h) max(0, d), pressed
with the protocol's normal load (40 N) at each of the shoe angles 17°, 7°, 2° (heel down, sagittal
plane; WEAR Sec. 2.2) for a third of the iteration's sliding distance. The penetration
d(x, y) = δ - x tan(angle) + ρ(x) - w(x, y) includes the heel's rounded profile ρ (toe spring and
heel bevel of a real outsole, ``bevel_m`` over ``bevel_length_m``) and the wear w so far, so worn
areas recede and load spreads: the worn region grows with distance, mostly at the posterior heel.
δ is found by bisection so that Σ p A = F_N.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from shoe_floor_ros.core import checks
from shoe_floor_ros.core.friction.material import shore_a_to_youngs_pa
from shoe_floor_ros.core.pressure.stance_contour import SoleOutlineConfig, sole_half_width


@dataclass(frozen=True)
class WearParams:
    wear_coefficient_m3_per_n_m: float = 0.0085e-9   # S1: 0.0085 mm^3/(N m)
    normal_load_n: float = 40.0
    angles_deg: tuple[float, ...] = (17.0, 7.0, 2.0)
    max_wear_per_iteration_m: float = 0.2e-3        # the cap (WEAR)
    sliding_distance_m: float = 2000.0
    cell_size_m: float = 0.004
    shore_a: float = 70.0
    thickness_m: float = 0.005
    bevel_m: float = 0.004                          # heel bevel height at the rear tip
    bevel_length_m: float = 0.04
    sole_length_m: float = 0.27
    worn_threshold_m: float = 0.1e-3                # a node counts as worn beyond this
    max_iterations: int = 100000

    def __post_init__(self) -> None:
        checks.positive(self, "wear_coefficient_m3_per_n_m", "normal_load_n",
                        "max_wear_per_iteration_m", "cell_size_m", "thickness_m", "sole_length_m",
                        label="wear: ")
        checks.non_negative(self, "sliding_distance_m", label="wear: ")
        if not self.angles_deg or any(not (0 <= a < 80) for a in self.angles_deg):
            raise ValueError("wear: angles_deg must be a non-empty list in [0, 80)")


@dataclass
class WearResult:
    x_m: np.ndarray                 # (nx,) node x in the shoe frame
    y_m: np.ndarray                 # (ny,)
    inside: np.ndarray              # (ny, nx) node on the sole
    wear_m: np.ndarray              # (ny, nx) wear depth
    iterations: int
    distance_m: float
    max_step_wear_m: float          # largest nodal wear of any iteration
    history_distance_m: list[float] = field(default_factory=list)
    history_worn_area_m2: list[float] = field(default_factory=list)
    history_max_pressure_pa: list[float] = field(default_factory=list)
    cell_area_m2: float = 0.0

    @property
    def volume_m3(self) -> float:
        return float(self.wear_m.sum()) * self.cell_area_m2

    def worn_area_m2(self, threshold_m: float) -> float:
        return float((self.wear_m > threshold_m).sum()) * self.cell_area_m2

    def worn_centroid_x_m(self, threshold_m: float) -> float:
        m = self.wear_m > threshold_m
        if not m.any():
            return float("nan")
        xs = np.broadcast_to(self.x_m[None, :], m.shape)
        return float(xs[m].mean())


def sole_nodes(p: WearParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    cfg = SoleOutlineConfig(length_m=p.sole_length_m)
    nx = int(np.ceil(p.sole_length_m / p.cell_size_m))
    xs = (np.arange(nx) + 0.5) * p.cell_size_m
    hw = sole_half_width(cfg, xs)
    ny = int(np.ceil(2 * hw.max() / p.cell_size_m)) + 1
    ys = (np.arange(ny) - (ny - 1) / 2) * p.cell_size_m
    inside = np.abs(ys)[:, None] < hw[None, :]
    return xs, ys, inside


def contact_pressure_pa(p: WearParams, xs: np.ndarray, inside: np.ndarray, wear_m: np.ndarray,
                        angle_deg: float, winkler_pa_per_m: float) -> np.ndarray:
    """Winkler pressure with Σ p A = F_N at one shoe angle (heel down)."""
    bevel = p.bevel_m * np.clip(1.0 - xs / p.bevel_length_m, 0.0, 1.0) ** 2
    base = (-xs * math.tan(math.radians(angle_deg)) - bevel)[None, :] - wear_m
    base = np.where(inside, base, -np.inf)
    area = p.cell_size_m ** 2

    def excess(delta: float) -> float:
        return float(np.maximum(base + delta, 0.0).sum()) * winkler_pa_per_m * area - p.normal_load_n

    top = float(base[inside].max())
    lo, hi = -top, -top + 1e-3
    while excess(hi) < 0:
        hi += 2 * (hi - lo)
    delta = brentq(excess, lo, hi, xtol=1e-15, rtol=1e-12)
    return np.maximum(base + delta, 0.0) * winkler_pa_per_m


def simulate_wear(p: WearParams) -> WearResult:
    """Iterate Archard's law with the per-iteration cap until ``sliding_distance_m``."""
    xs, ys, inside = sole_nodes(p)
    wear = np.zeros(inside.shape)
    winkler = shore_a_to_youngs_pa(p.shore_a) / p.thickness_m
    k = p.wear_coefficient_m3_per_n_m
    dist = 0.0
    it = 0
    max_step = 0.0
    res = WearResult(xs, ys, inside, wear, 0, 0.0, 0.0, cell_area_m2=p.cell_size_m ** 2)
    n_ang = len(p.angles_deg)
    while dist < p.sliding_distance_m - 1e-9 and it < p.max_iterations:
        pressures = [contact_pressure_pa(p, xs, inside, wear, a, winkler) for a in p.angles_deg]
        # wear per metre of sliding this iteration (each angle for 1/n of the distance)
        rate = np.asarray(sum(k * pr for pr in pressures), dtype=float) / n_ang
        peak = float(rate.max())
        if not peak > 0:
            break
        s = min(p.max_wear_per_iteration_m / peak, p.sliding_distance_m - dist)
        step = rate * s
        wear = wear + step
        max_step = max(max_step, float(step.max()))
        dist += s
        it += 1
        res.history_distance_m.append(dist)
        res.history_worn_area_m2.append(float((wear > p.worn_threshold_m).sum()) * p.cell_size_m ** 2)
        res.history_max_pressure_pa.append(max(float(pr.max()) for pr in pressures))
    res.wear_m = wear
    res.iterations = it
    res.distance_m = dist
    res.max_step_wear_m = max_step
    return res
