"""Effect ``camera``: floor-camera frames under the transparent floor (SFI Sec. 2), drawn by
the project's renderer (:mod:`shoe_floor_ros.core.vision.render`) and stored PNG-compressed.

For the bag the camera is downscaled (``width_px``, default 256 px over the same 0.3 m x 0.3 m
field: 1.2 mm/px) and records only the stance of one step (``step``) of one foot (``foot``, default
the scene's first), at ``fps`` (112 in the paper). The shoe lies on the floor with its sole centred
in the field and moves forward by the true heel displacement while it slips. With ``friction``
declared, each dot in contact is displaced by the tip deflection of its nearest beam
(dot - layout = tip - root = -delta) and labelled slipping where that beam slips, so the frames
carry the true deformation / slip field (nearest 100 Hz sample to each frame).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np
from scipy.spatial import cKDTree

from shoe_floor_ros.core.pressure.stance_contour import SoleOutlineConfig, stance_contour
from shoe_floor_ros.core.vision.camera_model import CameraModel
from shoe_floor_ros.core.vision.render import Renderer, RenderOptions

NAME = "camera"
OUTPUTS = ("camera",)


@dataclass(frozen=True)
class Params:
    width_px: int = 256
    fps: float = 112.0
    foot: str = ""
    step: int = 0
    noise_std: float = 2.0
    png_level: int = 9

    def __post_init__(self) -> None:
        if not (16 <= self.width_px <= 1024 and self.fps > 0 and 0 <= self.png_level <= 9):
            raise ValueError("width_px in 16..1024, fps > 0, png_level in 0..9")


def inputs(params: Params) -> tuple[tuple[str, ...], tuple[str, ...]]:
    return ("kinematics",), ("friction",)


@dataclass
class CameraFrames:
    foot: str
    stamp_ns: list[int]
    png: list[bytes]
    width_px: int


def camera_for(width_px: int) -> CameraModel:
    scale = 0.3e-3 * 1024 / width_px
    f = 2000.0 * width_px / 1024
    c = (width_px - 1) / 2
    return CameraModel(width_px=width_px, height_px=width_px, fx_px=f, fy_px=f, cx_px=c, cy_px=c,
                       scale_m_per_px=scale)


def run(ctx: Any, params: Params, products: dict[str, dict[str, Any]]) -> None:
    sc = ctx.scene
    foot = params.foot or sc.feet[0]
    if foot not in sc.feet:
        raise ValueError(f"camera: foot {foot!r} is not in the scene's feet {sc.feet}")
    kin = products[foot]["kinematics"]
    step = min(params.step, len(kin.heel_strike_s) - 1)
    t0, t1 = float(kin.heel_strike_s[step]) - 0.02, float(kin.toe_off_s[step]) + 0.02
    renderer = Renderer(camera=camera_for(params.width_px))
    fric = products[foot].get("friction")
    dots = renderer.layout.dots_m
    outline = SoleOutlineConfig(length_m=renderer.layout.params.length_m)
    n_frames = int(np.floor((t1 - t0) * params.fps)) + 1
    stamps: list[int] = []
    pngs: list[bytes] = []
    for k in range(n_frames):
        t = t0 + k / params.fps
        s = (t - kin.heel_strike_s[step]) / kin.stance_s
        disp = float(np.interp(t, kin.t_s, kin.heel_displacement_m)) if 0 <= s <= 1 else 0.0
        pose = (-0.5 * outline.length_m + disp, 0.0, 0.0)
        poly = None
        if 0.0 <= s <= 1.0:
            cp = stance_contour(outline, float(s))
            poly = np.stack([cp.x_m + cp.origin_in_shoe_x_m, cp.y_m + cp.origin_in_shoe_y_m], axis=1)
        disp_dots, slip_dots = None, None
        if fric is not None and poly is not None:
            i = int(np.clip(np.round(t * sc.rate_hz), 0, kin.n - 1))
            r = fric.results[i]
            bpoly = products[foot]["pressure"].polygons[i]   # friction implies pressure
            if r is not None and r.network.n_beams and bpoly is not None:
                fr = r.network
                # beam centres in the shoe frame (contact frame B of sample i)
                bx = fr.x_m + float(bpoly.origin_in_shoe_x_m)
                by = fr.y_m + float(bpoly.origin_in_shoe_y_m)
                dist, j = cKDTree(np.stack([bx, by], axis=1)).query(dots)
                near = dist <= fr.grid.cell_size_m
                disp_dots = np.where(near[:, None],
                                     -np.stack([r.deflection_x_m[j], r.deflection_y_m[j]], axis=1),
                                     0.0)
                slip_dots = near & ~r.stick[j]
        opts = RenderOptions(noise_std=params.noise_std, seed=int(ctx.rng(NAME).integers(2**31)) + k)
        img, _ = renderer.render(pose, poly, disp_dots, dot_slip=slip_dots, options=opts)
        ok, buf = cv2.imencode(".png", img, [cv2.IMWRITE_PNG_COMPRESSION, params.png_level])
        if not ok:
            raise RuntimeError("camera: PNG encoding failed")
        stamps.append(int(sc.start_stamp_ns + round(t * 1e9)))
        pngs.append(buf.tobytes())
    products["*"]["camera"] = CameraFrames(foot, stamps, pngs, params.width_px)
