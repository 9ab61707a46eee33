"""Normal load of the truth model: a rigid-ish curved sole rolling heel -> toe on a non-linear
elastic foundation (docs/validation.md, "Pressure").

The sole (shoe frame: x forward from the heel tip, y left) has a height profile ``h(x, y)``: a
rounded heel, a raised arch, a toe spring and a transverse camber (edges higher than the centre
line). The foot pitches from heel-first (toe up, ``theta > 0``) through flat foot to heel-off
(``theta < 0``); at each instant the sole sits at the depth ``d`` for which the foundation carries
the measured normal force::

    p(x, y) = k_w max(0, d - h(x, y) - x tan(theta)) ** alpha,   sum_e p_e A_e = F_z

``alpha`` in [1, 1.6] (1 = Winkler, 1.5 = Hertz-like). So the field is a truncated power of a
rolling plane against a curved sole: it is not log-normal x Legendre (the estimator's family),
its contour is wherever the sole touches (not the estimator's stance contour), and its peak moves
continuously from heel to toe. ``d`` is found per ms by Newton's method (:func:`solve_depth`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.interpolate import PchipInterpolator

from shoe_floor_ros.core.pressure.stance_contour import SoleOutlineConfig, sole_half_width


@dataclass(frozen=True)
class SoleShape:
    length_m: float = 0.27
    heel_round_m: float = 0.004      # heel rise at its tip
    arch_m: float = 0.003            # arch rise at 45 % of the length
    toe_spring_m: float = 0.006      # toe rise at the tip
    camber_m: float = 0.0015         # edge rise at |y| = 45 mm
    alpha: float = 1.3               # foundation exponent
    depth_ref_m: float = 0.004       # flat-foot penetration at 1 body weight (softness)
    element_m: float = 0.01          # brush element pitch

    def height_m(self, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
        L = self.length_m
        x = np.asarray(x_m, float) / L
        y = np.asarray(y_m, float)
        heel = self.heel_round_m * np.clip(1.0 - x / 0.12, 0.0, 1.0) ** 2
        arch = self.arch_m * np.exp(-(((x - 0.45) / 0.12) ** 2))
        toe = self.toe_spring_m * np.clip((x - 0.82) / 0.18, 0.0, 1.0) ** 2
        camber = self.camber_m * (y / 0.045) ** 2
        return heel + arch + toe + camber


@dataclass
class Elements:
    """Brush elements: centres in the shoe frame, area, sole height."""

    x_m: np.ndarray
    y_m: np.ndarray
    area_m2: float
    height_m: np.ndarray

    @property
    def n(self) -> int:
        return int(self.x_m.size)


def elements_for(shape: SoleShape) -> Elements:
    """Element centres on a square grid inside the sole outline."""
    outline = SoleOutlineConfig(length_m=shape.length_m)
    c = shape.element_m
    xs = np.arange(0.5 * c, shape.length_m, c)
    ys = np.arange(-0.06 + 0.5 * c, 0.06, c)
    gx, gy = np.meshgrid(xs, ys)
    gx, gy = gx.ravel(), gy.ravel()
    inside = np.abs(gy) <= sole_half_width(outline, gx)
    x, y = gx[inside], gy[inside]
    return Elements(x, y, c * c, shape.height_m(x, y))


PITCH_S = np.array([0.0, 0.08, 0.20, 0.30, 0.55, 0.75, 0.90, 1.0])


def pitch_profile(theta_hs_rad: float, theta_to_rad: float) -> PchipInterpolator:
    """theta(S): toe up at heel strike, flat from ~20 % to ~55 %, heel up to toe-off."""
    th = np.array([theta_hs_rad, 0.45 * theta_hs_rad, 0.02 * theta_hs_rad, 0.0, 0.0,
                   0.35 * theta_to_rad, 0.7 * theta_to_rad, theta_to_rad])
    return PchipInterpolator(PITCH_S, th)


def foundation_stiffness(shape: SoleShape, body_weight_n: float) -> float:
    """k_w such that a flat foot carrying one body weight sinks ``depth_ref_m`` (nominal area)."""
    nominal_area = 0.018
    return body_weight_n / (nominal_area * shape.depth_ref_m ** shape.alpha)


NEWTON_ITERATIONS = 60


def solve_depth(z_m: np.ndarray, fz_n: np.ndarray, k_w: float, alpha: float, area_m2: float,
                backend: str = "numba") -> np.ndarray:
    """Depth d per row of ``z_m`` (rows: instants, columns: elements' h + x tan theta) with
    ``sum k_w max(0, d - z)^alpha A = F_z`` (-inf where F_z <= 0).

    Newton from above: F(d) is convex and increasing for alpha >= 1, so from a start with
    F(d) >= F_z (the depth one element alone would need) the iterates decrease monotonically
    to the root. numba kernel :func:`_depth_nb`; plain NumPy reference :func:`_depth_numpy`
    (the same iteration, vectorised over rows; tested to agree)."""
    if not alpha >= 1.0:
        raise ValueError(f"alpha must be >= 1 (convex foundation), got {alpha}")
    z = np.ascontiguousarray(z_m, dtype=np.float64)
    f = np.ascontiguousarray(fz_n, dtype=np.float64)
    if backend == "numba":
        return _depth_nb(z, f, float(k_w * area_m2), float(alpha), NEWTON_ITERATIONS)
    if backend == "numpy":
        return _depth_numpy(z, f, float(k_w * area_m2), float(alpha), NEWTON_ITERATIONS)
    raise ValueError(f"backend must be numba or numpy, got {backend!r}")


def _depth_numpy(z: np.ndarray, fz: np.ndarray, ka: float, alpha: float, iters: int
                 ) -> np.ndarray:
    pos = fz > 0.0
    zmin = z.min(axis=1)
    d = zmin + (np.where(pos, fz, 0.0) / ka) ** (1.0 / alpha)
    active = pos.copy()
    for _ in range(iters):
        pen = np.maximum(d[:, None] - z, 0.0)
        f = ka * np.sum(pen ** alpha, axis=1) - fz
        fp = ka * alpha * np.sum(pen ** (alpha - 1.0) * (pen > 0.0), axis=1)
        step = np.where(active & (fp > 0.0), f / np.where(fp > 0.0, fp, 1.0), 0.0)
        d = d - step
        active = active & (np.abs(f) > 1e-12 * np.maximum(fz, 1.0))
        if not active.any():
            break
    return np.where(pos, d, -np.inf)


@njit(cache=True)
def _depth_nb(z: np.ndarray, fz: np.ndarray, ka: float, alpha: float,
              iters: int) -> np.ndarray:  # pragma: no cover - compiled
    n, m = z.shape
    out = np.empty(n)
    for r in range(n):
        if not fz[r] > 0.0:
            out[r] = -np.inf
            continue
        zmin = z[r, 0]
        for j in range(m):
            if z[r, j] < zmin:
                zmin = z[r, j]
        d = zmin + (fz[r] / ka) ** (1.0 / alpha)
        for _ in range(iters):
            f = 0.0
            fp = 0.0
            for j in range(m):
                p = d - z[r, j]
                if p > 0.0:
                    f += p ** alpha
                    fp += p ** (alpha - 1.0)
            f = ka * f - fz[r]
            fp = ka * alpha * fp
            if fp > 0.0:
                d -= f / fp
            if abs(f) <= 1e-12 * max(fz[r], 1.0):
                break
        out[r] = d
    return out


def element_loads(el: Elements, shape: SoleShape, theta_rad: np.ndarray, fz_n: np.ndarray,
                  k_w: float, backend: str = "numba") -> tuple[np.ndarray, np.ndarray]:
    """(normal force per instant and element [N], depth per instant [m]); rows sum to F_z up to
    the solver's tolerance, then rescaled exactly."""
    z = el.height_m[None, :] + el.x_m[None, :] * np.tan(theta_rad)[:, None]
    d = solve_depth(z, fz_n, k_w, shape.alpha, el.area_m2, backend)
    pen = np.maximum(np.where(np.isfinite(d), d, -1.0)[:, None] - z, 0.0)
    n = k_w * el.area_m2 * pen ** shape.alpha
    tot = n.sum(axis=1)
    n *= np.where(tot > 0, fz_n / np.where(tot > 0, tot, 1.0), 0.0)[:, None]
    return n, d


def pressure_at(shape: SoleShape, k_w: float, theta_rad: float, depth_m: float, scale: float,
                x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
    """Continuous pressure [Pa] at shoe-frame points (0 outside the sole outline)."""
    outline = SoleOutlineConfig(length_m=shape.length_m)
    x = np.asarray(x_m, float)
    y = np.asarray(y_m, float)
    if not np.isfinite(depth_m):
        return np.zeros(np.shape(x))
    pen = np.maximum(depth_m - shape.height_m(x, y) - x * np.tan(theta_rad), 0.0)
    inside = np.abs(y) <= sole_half_width(outline, x)
    return np.where(inside, scale * k_w * pen ** shape.alpha, 0.0)
