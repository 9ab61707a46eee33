"""Synthetic floor-camera renderer with ground truth (SFI Sec. 2, Figs. 2(d), 6, 10).

Draws what the 1024x1024 camera under the transparent floor sees: the sole (lit, mid grey) over
a dark background, the 3 mm black dots and the 25 black 6 mm landmarks painted on it (each
displaced by the given deformation field), and the bright closed laser contour that the six line
lasers draw on the sole just above the floor = the contact contour. Optional effects: sensor
noise, blur, uneven lighting, lens distortion (through :class:`CameraModel`), a saturated
(blooming) laser line, a rectangular occluder and hidden landmarks. The same function draws the
simulator's camera frames (``shoe_floor_ros/sim``) and the vision tests' inputs.

Usage::

    from shoe_floor_ros.core.vision.render import RenderOptions, render_frame, contact_patch
    from shoe_floor_ros.core.vision.sole_layout import make_sole_layout
    layout = make_sole_layout()
    poly = contact_patch(layout, 0.0, 0.27)                  # flat foot, shoe frame [m]
    img, truth = render_frame((-0.13, 0.0, 0.1), poly, dot_disp_shoe_m=None,
                              options=RenderOptions(noise_std=2.0, seed=1))
    # img: uint8 (1024, 1024); truth.contour_px, truth.dot_px, truth.dot_ids, truth.dot_slip, ...

Inputs (all metric, SI):
- ``pose``: the shoe frame in the floor frame, (x_m, y_m, heading_rad).
- ``contact_polygon_shoe_m``: (M, 2) contact polygon in the shoe frame, or None for no contact
  (no laser contour is drawn; the sole is still visible unless ``options.draw_sole`` is False).
- ``dot_disp_shoe_m``: (N, 2) per-dot deformation in the shoe frame (current - layout), or None.
- ``landmark_disp_shoe_m``: (25, 2) the same for the landmarks, or None.
- ``prev_dot_floor_m``: (N, 2) the dots' floor positions in the previous frame; with it, a dot in
  contact whose floor position moved by more than ``slip_threshold_m`` is labelled slipping
  (motion relative to the floor). Without it, ``dot_slip`` (caller's labels) or all stick.

Ground truth (:class:`GroundTruth`) is in distorted pixels (what the image shows) and in floor
metres. ``dot_visible`` is False for dots outside the image, under the occluder or the laser line.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from shoe_floor_ros.core.vision.camera_model import CameraModel
from shoe_floor_ros.core.vision.sole_layout import (
    SoleLayout,
    SoleLayoutParams,
    make_sole_layout,
    points_in_polygon,
    sole_outline,
    transform_points,
)

_SHIFT = 4           # sub-pixel bits for cv2 drawing
_ONE = 1 << _SHIFT


@dataclass
class RenderOptions:
    """Appearance and effects. Grey levels are 0-255 before lighting and noise."""

    background_level: float = 70.0
    sole_level: float = 150.0
    dot_level: float = 15.0
    laser_level: float = 245.0
    laser_width_m: float = 0.9e-3      # laser line width on the sole (3 px at 0.3 mm/px)
    laser_width_px: float | None = None  # overrides laser_width_m when given
    noise_std: float = 2.0             # additive Gaussian sensor noise [grey levels]
    blur_sigma_px: float = 0.0         # Gaussian optical blur
    lighting_amplitude: float = 0.0    # uneven illumination: gain 1 +- this across the frame
    saturate_laser: bool = False       # laser line at 255, twice as wide, with blooming
    occlusion_px: tuple[float, float, float, float] | None = None  # (u0, v0, u1, v1) occluder
    occlusion_level: float = 60.0
    hidden_landmarks: tuple[int, ...] = ()  # landmark indices not drawn (lost landmark)
    draw_sole: bool = True
    slip_threshold_m: float = 0.05e-3  # floor motion per frame above which a dot slips (truth)
    seed: int | None = 0               # noise seed (None: fresh randomness)


@dataclass
class GroundTruth:
    pose: tuple[float, float, float]
    contour_px: np.ndarray          # (M, 2) laser centre line = contact polygon [px]; (0, 2) if none
    contour_floor_m: np.ndarray     # (M, 2) the same on the floor [m]
    dot_ids: np.ndarray             # (N,) index in layout.dots_m
    dot_px: np.ndarray              # (N, 2) dot centres [px] (distorted image)
    dot_floor_m: np.ndarray         # (N, 2) dot centres on the floor [m]
    dot_visible: np.ndarray         # (N,) bool
    dot_in_contact: np.ndarray      # (N,) bool: inside the contact polygon
    dot_slip: np.ndarray            # (N,) bool: in contact and moving relative to the floor
    landmark_px: np.ndarray         # (25, 2)
    landmark_floor_m: np.ndarray
    landmark_visible: np.ndarray    # (25,) bool
    dot_disp_shoe_m: np.ndarray     # (N, 2) the deformation that was drawn

    @property
    def has_contact(self) -> bool:
        return len(self.contour_px) >= 3


@dataclass
class Renderer:
    """Caches the per-camera lighting field; ``render`` = :func:`render_frame`."""

    camera: CameraModel = field(default_factory=CameraModel)
    layout: SoleLayout = field(default_factory=make_sole_layout)

    def render(self, pose: tuple[float, float, float], contact_polygon_shoe_m: np.ndarray | None,
               dot_disp_shoe_m: np.ndarray | None = None, *,
               landmark_disp_shoe_m: np.ndarray | None = None,
               prev_dot_floor_m: np.ndarray | None = None, dot_slip: np.ndarray | None = None,
               options: RenderOptions | None = None) -> tuple[np.ndarray, GroundTruth]:
        return render_frame(pose, contact_polygon_shoe_m, dot_disp_shoe_m,
                            landmark_disp_shoe_m=landmark_disp_shoe_m,
                            prev_dot_floor_m=prev_dot_floor_m, dot_slip=dot_slip,
                            options=options, camera=self.camera, layout=self.layout)


def contact_patch(layout: SoleLayout, x_from_m: float, x_to_m: float,
                  inset_m: float = 2.0e-3) -> np.ndarray:
    """A contact polygon in the shoe frame: the sole outline inset by ``inset_m`` and clipped to
    ``x_from_m <= x <= x_to_m`` (heel contact: 0..a, flat foot: 0..L, toe: b..L). (M, 2) CCW."""
    p = layout.params
    shrunk = SoleLayoutParams(length_m=p.length_m - 2 * inset_m,
                              heel_half_width_m=p.heel_half_width_m - inset_m,
                              forefoot_half_width_m=p.forefoot_half_width_m - inset_m)
    poly = sole_outline(shrunk, n_per_side=120) + np.array([inset_m, 0.0])
    for sign, lim in ((1.0, x_from_m), (-1.0, x_to_m)):
        poly = _clip_halfplane(poly, sign, lim)
        if len(poly) < 3:
            return np.zeros((0, 2))
    out: np.ndarray = poly
    return out


def _clip_halfplane(poly: np.ndarray, sign: float, lim: float) -> np.ndarray:
    """Sutherland-Hodgman: keep sign * (x - lim) >= 0."""
    out: list[np.ndarray] = []
    n = len(poly)
    for i in range(n):
        a, b = poly[i], poly[(i + 1) % n]
        da, db = sign * (a[0] - lim), sign * (b[0] - lim)
        if da >= 0:
            out.append(a)
        if (da >= 0) != (db >= 0):
            t = da / (da - db)
            out.append(a + t * (b - a))
    return np.array(out).reshape(-1, 2)


def _fixed(px: np.ndarray) -> np.ndarray:
    """Pixel coordinates -> cv2 fixed-point int32 points for drawing with ``shift``."""
    return np.round(px * _ONE).astype(np.int32).reshape(-1, 1, 2)


def _densify(poly: np.ndarray, step_m: float) -> np.ndarray:
    """Insert vertices so that no edge is longer than ``step_m`` (distortion bends edges)."""
    out = []
    n = len(poly)
    for i in range(n):
        a, b = poly[i], poly[(i + 1) % n]
        k = max(1, int(np.ceil(np.hypot(*(b - a)) / step_m)))
        t = np.arange(k)[:, None] / k
        out.append(a + t * (b - a))
    return np.vstack(out)


def _draw_discs(img: np.ndarray, centres_px: np.ndarray, radius_px: float, level: float) -> None:
    """Anti-aliased discs by exact-ish pixel coverage (1-px linear edge), vectorised, in place."""
    if len(centres_px) == 0:
        return
    h, w = img.shape
    half = int(np.ceil(radius_px + 2))
    off = np.arange(-half, half + 1)
    cu = np.round(centres_px[:, 0]).astype(np.int64)
    cv = np.round(centres_px[:, 1]).astype(np.int64)
    uu = cu[:, None, None] + off[None, None, :]
    vv = cv[:, None, None] + off[None, :, None]
    uu, vv = np.broadcast_arrays(uu, vv)
    du = uu - centres_px[:, 0, None, None]
    dv = vv - centres_px[:, 1, None, None]
    cov = np.clip(radius_px + 0.5 - np.sqrt(du * du + dv * dv), 0.0, 1.0).astype(np.float32)
    ok = (uu >= 0) & (uu < w) & (vv >= 0) & (vv < h) & (cov > 0)
    u, v, c = uu[ok], vv[ok], cov[ok]
    img[v, u] = img[v, u] * (1.0 - c) + level * c


def lighting_gain(width: int, height: int, amplitude: float) -> np.ndarray:
    """Smooth uneven illumination: a tilted plane plus a vignette, gain within 1 +- amplitude."""
    u = np.linspace(-1.0, 1.0, width, dtype=np.float32)
    v = np.linspace(-1.0, 1.0, height, dtype=np.float32)
    g = 0.5 * u[None, :] + 0.3 * v[:, None] - 0.2 * (u[None, :] ** 2 + v[:, None] ** 2)
    g /= max(float(np.max(np.abs(g))), 1e-9)
    gain: np.ndarray = 1.0 + amplitude * g
    return gain


def render_frame(pose: tuple[float, float, float], contact_polygon_shoe_m: np.ndarray | None,
                 dot_disp_shoe_m: np.ndarray | None = None, *,
                 landmark_disp_shoe_m: np.ndarray | None = None,
                 prev_dot_floor_m: np.ndarray | None = None, dot_slip: np.ndarray | None = None,
                 options: RenderOptions | None = None, camera: CameraModel | None = None,
                 layout: SoleLayout | None = None) -> tuple[np.ndarray, GroundTruth]:
    """Render one mono8 frame and its ground truth (see the module docstring for the inputs)."""
    o = options or RenderOptions()
    cam = camera or CameraModel()
    lay = layout or make_sole_layout()
    pose = (float(pose[0]), float(pose[1]), float(pose[2]))
    if not all(np.isfinite(pose)):
        raise ValueError(f"sole pose must be finite, got {pose}")
    n = lay.n_dots
    disp = np.zeros((n, 2)) if dot_disp_shoe_m is None else np.asarray(dot_disp_shoe_m, float)
    if disp.shape != (n, 2):
        raise ValueError(f"dot_disp_shoe_m must be ({n}, 2), got {disp.shape}")
    ldisp = (np.zeros_like(lay.landmarks_m) if landmark_disp_shoe_m is None
             else np.asarray(landmark_disp_shoe_m, float).reshape(lay.landmarks_m.shape))
    h, w = cam.height_px, cam.width_px
    px_per_m = 1.0 / cam.scale_m_per_px
    img: np.ndarray = np.full((h, w), o.background_level, dtype=np.float32)

    if o.draw_sole:
        outline_px = cam.floor_to_px(transform_points(_densify(lay.outline_m, 2e-3), pose))
        m = np.zeros((h, w), np.uint8)
        cv2.fillPoly(m, [_fixed(outline_px)], 255, cv2.LINE_AA, _SHIFT)
        a = m.astype(np.float32) * (1.0 / 255.0)
        img += a * (o.sole_level - o.background_level)

    dot_floor = transform_points(lay.dots_m + disp, pose)
    dot_px = cam.floor_to_px(dot_floor)
    lm_floor = transform_points(lay.landmarks_m + ldisp, pose)
    lm_px = cam.floor_to_px(lm_floor)
    lm_drawn = np.ones(len(lm_px), bool)
    lm_drawn[list(o.hidden_landmarks)] = False
    _draw_discs(img, dot_px, lay.dot_radius_m * px_per_m, o.dot_level)
    _draw_discs(img, lm_px[lm_drawn], lay.landmark_radius_m * px_per_m, o.dot_level)

    # visibility: inside the image (with a margin for the disc), not occluded, not under the laser
    r_dot = lay.dot_radius_m * px_per_m + 1.0
    vis = ((dot_px[:, 0] >= r_dot) & (dot_px[:, 0] < w - r_dot)
           & (dot_px[:, 1] >= r_dot) & (dot_px[:, 1] < h - r_dot))
    r_lm = lay.landmark_radius_m * px_per_m + 1.0
    lm_vis = (lm_drawn & (lm_px[:, 0] >= r_lm) & (lm_px[:, 0] < w - r_lm)
              & (lm_px[:, 1] >= r_lm) & (lm_px[:, 1] < h - r_lm))

    has_contact = contact_polygon_shoe_m is not None and len(contact_polygon_shoe_m) >= 3
    if has_contact:
        poly_shoe = np.asarray(contact_polygon_shoe_m, float).reshape(-1, 2)
        contour_floor = transform_points(_densify(poly_shoe, 1.5e-3), pose)
        contour_px = cam.floor_to_px(contour_floor)
        width = (o.laser_width_px if o.laser_width_px is not None
                 else o.laser_width_m * px_per_m) * (2.0 if o.saturate_laser else 1.0)
        m = np.zeros((h, w), np.uint8)
        cv2.polylines(m, [_fixed(contour_px)], True, 255, max(1, round(width)), cv2.LINE_AA, _SHIFT)
        a = m.astype(np.float32) * (1.0 / 255.0)
        level = 255.0 if o.saturate_laser else o.laser_level
        if o.saturate_laser:  # blooming halo around a saturated line
            a = np.maximum(a, 0.8 * cv2.GaussianBlur(a, (0, 0), 3.0))
            level = 300.0     # clipped to 255 below: the sensor saturates
        img = img * (1.0 - a) + level * a
        # dots touched by the laser line are not measurable
        lm_mask = m > 0
        k = int(np.ceil(r_dot))
        for pts, flag, kk in ((dot_px, vis, k), (lm_px, lm_vis, int(np.ceil(r_lm)))):
            cu = np.clip(np.round(pts[:, 0]).astype(int), 0, w - 1)
            cv_ = np.clip(np.round(pts[:, 1]).astype(int), 0, h - 1)
            for i in np.flatnonzero(flag):
                if lm_mask[max(cv_[i] - kk, 0):cv_[i] + kk + 1, max(cu[i] - kk, 0):cu[i] + kk + 1].any():
                    flag[i] = False
        in_contact = points_in_polygon(lay.dots_m + disp, poly_shoe)
    else:
        contour_floor = np.zeros((0, 2))
        contour_px = np.zeros((0, 2))
        in_contact = np.zeros(n, bool)

    if o.occlusion_px is not None:
        u0, v0, u1, v1 = o.occlusion_px
        cv2.rectangle(img, (int(u0), int(v0)), (int(u1), int(v1)), float(o.occlusion_level), -1)
        # an occluder in front of the floor hides the laser line, dots and landmarks alike
        for pts, r, flag in ((dot_px, r_dot, vis), (lm_px, r_lm, lm_vis)):
            hit = ((pts[:, 0] > u0 - r) & (pts[:, 0] < u1 + r) & (pts[:, 1] > v0 - r)
                   & (pts[:, 1] < v1 + r))
            flag &= ~hit

    if o.lighting_amplitude:
        img *= lighting_gain(w, h, o.lighting_amplitude)
    if o.blur_sigma_px > 0:
        img = cv2.GaussianBlur(img, (0, 0), o.blur_sigma_px)
    if o.noise_std > 0:
        rng = np.random.default_rng(o.seed)
        img += rng.standard_normal((h, w), dtype=np.float32) * np.float32(o.noise_std)
    out = np.clip(img, 0, 255).round().astype(np.uint8) if img.dtype != np.uint8 else img

    if prev_dot_floor_m is not None:
        moved = np.hypot(*(dot_floor - np.asarray(prev_dot_floor_m, float).reshape(n, 2)).T)
        slip = in_contact & (moved > o.slip_threshold_m)
    elif dot_slip is not None:
        slip = in_contact & np.asarray(dot_slip, bool).reshape(n)
    else:
        slip = np.zeros(n, bool)
    truth = GroundTruth(pose=pose, contour_px=contour_px, contour_floor_m=contour_floor,
                        dot_ids=np.arange(n), dot_px=dot_px, dot_floor_m=dot_floor,
                        dot_visible=vis, dot_in_contact=in_contact, dot_slip=slip,
                        landmark_px=lm_px, landmark_floor_m=lm_floor, landmark_visible=lm_vis,
                        dot_disp_shoe_m=disp)
    return out, truth


def walking_sequence(n: int, seed: int = 0, camera: CameraModel | None = None,
                     layout: SoleLayout | None = None, noise_std: float = 2.5,
                     blur_sigma_px: float = 0.7, lighting_amplitude: float = 0.12
                     ) -> list[tuple[np.ndarray, GroundTruth]]:
    """``n`` frames of one stance phase (heel contact -> flat foot -> toe-off), the shoe rolling
    slowly forward with a 0.3 mm heel-weighted shear; by default mild noise, blur and uneven
    lighting. For demos (``camera_source source:=synthetic``), benchmarks and tests."""
    lay = layout or make_sole_layout()
    out = []
    w = np.clip(1 - lay.dots_m[:, 0] / lay.params.length_m, 0, 1)[:, None]
    L = lay.params.length_m
    for i in range(n):
        s = i / max(n - 1, 1)
        x0, x1 = ((0.0, (0.22 + 0.78 * min(s / 0.3, 1.0)) * L) if s < 0.7
                  else (0.74 * L * (s - 0.7) / 0.3, L))
        pose = (-0.13 + 0.002 * s, 0.005, 0.08 + 0.02 * s)
        disp = 0.3e-3 * w * np.array([np.cos(3 * s), 0.4])
        opts = RenderOptions(noise_std=noise_std, blur_sigma_px=blur_sigma_px,
                             lighting_amplitude=lighting_amplitude, seed=seed + i)
        out.append(render_frame(pose, contact_patch(lay, x0, x1), disp, options=opts,
                                camera=camera, layout=lay))
    return out
