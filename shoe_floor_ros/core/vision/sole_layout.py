"""The sole's painted-dot layout (SFI Sec. 2): 3 mm dots on a grid, 25 landmarks of 6 mm.

Everything is in the shoe frame ``shoe_<foot>`` (docs/topics.md): origin at the rearmost point of
the sole outline, x forward along the long axis, y left, metres. The outline is a smooth,
slightly asymmetric (medial/lateral) shoe shape; the small dots sit on a regular grid inside it;
the landmarks sit at seeded pseudo-random positions with a minimum separation, so their pattern
has no rotational or mirror symmetry and registration is unambiguous. Small dots too close to a
landmark are left out. :func:`make_sole_layout` is deterministic for given parameters.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.interpolate import PchipInterpolator


@dataclass(frozen=True)
class SoleLayoutParams:
    length_m: float = 0.27
    heel_half_width_m: float = 0.034
    forefoot_half_width_m: float = 0.050
    dot_diameter_m: float = 3.0e-3
    dot_pitch_m: float = 8.0e-3
    edge_margin_m: float = 4.0e-3
    landmark_diameter_m: float = 6.0e-3
    n_landmarks: int = 25
    landmark_min_separation_m: float = 0.02
    landmark_clearance_m: float = 3.0e-3   # free ring between a landmark and the nearest dot
    seed: int = 7


@dataclass(frozen=True)
class SoleLayout:
    params: SoleLayoutParams
    outline_m: np.ndarray      # (M, 2) closed polygon, counter-clockwise, shoe frame
    dots_m: np.ndarray         # (N, 2) small-dot centres, shoe frame
    landmarks_m: np.ndarray    # (25, 2) landmark centres, shoe frame

    @property
    def n_dots(self) -> int:
        return len(self.dots_m)

    @property
    def dot_radius_m(self) -> float:
        return 0.5 * self.params.dot_diameter_m

    @property
    def landmark_radius_m(self) -> float:
        return 0.5 * self.params.landmark_diameter_m


def points_in_polygon(pts: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Even-odd point-in-polygon test, vectorised over points (N, 2) for a polygon (M, 2)."""
    pts = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
    poly = np.asarray(poly, dtype=np.float64).reshape(-1, 2)
    if len(poly) < 3 or len(pts) == 0:
        return np.zeros(len(pts), dtype=bool)
    x, y = pts[:, 0:1], pts[:, 1:2]
    x0, y0 = poly[:, 0], poly[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    cond = (y0 > y) != (y1 > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
    inside: np.ndarray = (np.count_nonzero(cond & (x < xc), axis=1) % 2) == 1
    return inside


def distance_to_polygon(pts: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Unsigned distance of points (N, 2) to the edges of a closed polygon (M, 2)."""
    pts = np.asarray(pts, dtype=np.float64).reshape(-1, 1, 2)
    a = np.asarray(poly, dtype=np.float64).reshape(1, -1, 2)
    b = np.roll(a, -1, axis=1)
    ab = b - a
    t = np.clip(np.sum((pts - a) * ab, axis=2) / np.maximum(np.sum(ab * ab, axis=2), 1e-30), 0, 1)
    d = pts - (a + t[..., None] * ab)
    dist: np.ndarray = np.sqrt(np.min(np.sum(d * d, axis=2), axis=1))
    return dist


def sole_outline(p: SoleLayoutParams, n_per_side: int = 80) -> np.ndarray:
    """Shoe-shaped outline: heel at x = 0, toe at x = length; lateral side a little fuller."""
    L = p.length_m
    fx = np.array([0.0, 0.02, 0.07, 0.13, 0.19, 0.22, 0.245, 0.262, 0.27]) / 0.27
    left = np.array([0.85, 0.9, 1.0, 0.80, 1.0, 0.98, 0.85, 0.70, 0.6])    # medial (arch) side
    right = np.array([0.9, 0.95, 1.0, 0.95, 1.02, 0.96, 0.80, 0.65, 0.55])  # lateral side
    hw = np.array([p.heel_half_width_m, p.heel_half_width_m, p.heel_half_width_m,
                   0.5 * (p.heel_half_width_m + p.forefoot_half_width_m),
                   p.forefoot_half_width_m, p.forefoot_half_width_m, p.forefoot_half_width_m,
                   p.forefoot_half_width_m, p.forefoot_half_width_m])
    s = 0.5 - 0.5 * np.cos(np.linspace(0.0, np.pi, n_per_side))  # denser at both tips
    x = s * L
    # elliptic caps at heel and toe (radius ~ the local half width)
    rh, rt = 0.9 * p.heel_half_width_m, 0.6 * p.forefoot_half_width_m
    cap = (np.sqrt(np.clip(1 - (1 - np.minimum(x, rh) / rh) ** 2, 0, 1))
           * np.sqrt(np.clip(1 - (1 - np.minimum(L - x, rt) / rt) ** 2, 0, 1)))
    yl = PchipInterpolator(fx * L, left * hw)(x) * cap
    yr = -PchipInterpolator(fx * L, right * hw)(x) * cap
    # counter-clockwise: along the right side forward, back along the left side
    pts = np.vstack([np.column_stack([x, yr]), np.column_stack([x[::-1], yl[::-1]])[1:-1]])
    return pts


@lru_cache(maxsize=16)
def make_sole_layout(params: SoleLayoutParams = SoleLayoutParams()) -> SoleLayout:
    """Deterministic dot + landmark layout for ``params`` (cached; arrays must not be modified)."""
    p = params
    outline = sole_outline(p)
    rng = np.random.default_rng(p.seed)
    # landmarks: seeded candidates inside the outline (margin), greedy minimum separation
    lm_margin = p.edge_margin_m + p.landmark_diameter_m
    lms: list[np.ndarray] = []
    tries = 0
    while len(lms) < p.n_landmarks:
        tries += 1
        if tries > 200_000:
            raise ValueError(f"cannot place {p.n_landmarks} landmarks {p.landmark_min_separation_m} m "
                             "apart inside the sole: lower the separation")
        c = rng.uniform([0, -p.forefoot_half_width_m], [p.length_m, p.forefoot_half_width_m])
        if not points_in_polygon(c[None], outline)[0]:
            continue
        if distance_to_polygon(c[None], outline)[0] < lm_margin:
            continue
        if lms and np.min(np.hypot(*(np.array(lms) - c).T)) < p.landmark_min_separation_m:
            continue
        lms.append(c)
    landmarks = np.array(lms)
    # small dots on a grid inside the outline, away from the edge and the landmarks
    xs = np.arange(p.dot_pitch_m / 2, p.length_m, p.dot_pitch_m)
    ys = np.arange(-p.forefoot_half_width_m, p.forefoot_half_width_m + 1e-12, p.dot_pitch_m)
    ys = ys - np.mean(ys)
    grid = np.array(np.meshgrid(xs, ys)).reshape(2, -1).T
    inside = points_in_polygon(grid, outline)
    grid = grid[inside]
    grid = grid[distance_to_polygon(grid, outline) >= p.edge_margin_m + p.dot_diameter_m / 2]
    clear = 0.5 * (p.landmark_diameter_m + p.dot_diameter_m) + p.landmark_clearance_m
    dl = np.hypot(grid[:, None, 0] - landmarks[None, :, 0], grid[:, None, 1] - landmarks[None, :, 1])
    dots = grid[np.min(dl, axis=1) >= clear]
    for a in (outline, dots, landmarks):
        a.setflags(write=False)
    return SoleLayout(p, outline, dots, landmarks)


def transform_points(xy: np.ndarray, pose: tuple[float, float, float]) -> np.ndarray:
    """Shoe-frame points -> floor points for the planar sole pose (x_m, y_m, heading_rad)."""
    x0, y0, th = pose
    c, s = np.cos(th), np.sin(th)
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    out = np.empty_like(xy)
    out[:, 0] = x0 + c * xy[:, 0] - s * xy[:, 1]
    out[:, 1] = y0 + s * xy[:, 0] + c * xy[:, 1]
    return out


def inverse_transform_points(xy: np.ndarray, pose: tuple[float, float, float]) -> np.ndarray:
    """Floor points -> shoe-frame points for the planar sole pose (x_m, y_m, heading_rad)."""
    x0, y0, th = pose
    c, s = np.cos(th), np.sin(th)
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    dx, dy = xy[:, 0] - x0, xy[:, 1] - y0
    out = np.empty_like(xy)
    out[:, 0] = c * dx + s * dy
    out[:, 1] = -s * dx + c * dy
    return out
