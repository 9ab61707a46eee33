"""Effect ``pressure``: the true normal-load field f_n(x, y) per sample (SFI Eq. 1-2).

Uses the project's forward model (:mod:`shoe_floor_ros.core.pressure.model`) on the stance
contour (:func:`shoe_floor_ros.core.pressure.stance_contour.stance_contour`: heel contact, flat
foot from 25 %, heel off from 60 %, toe). Heel/toe split of the load over stance:
w_H(S) = clip(1 - S / 0.8, 0, 1)^1.3 (single heel peak early, double heel/toe peak at midstance,
toe peak late, SFI Fig. 13 at S = 12 / 46 / 92 %); log-normal sigma 0.4 (Table 1's unlabelled
0.4, read as sigma); heel peak 35 mm from C1, toe (metatarsal) peak 70 mm behind C2, each held
inside the patch. With ``sole_wear`` declared the worn (recessed) sole carries less load there
(Winkler reading: p -> p * max(0, 1 - wear / static deflection)), renormalised to F_z.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from shoe_floor_ros.core.interfaces import ContactPolygon, GridField, GridSpec
from shoe_floor_ros.core.pressure.contact_frame import ContactFrame
from shoe_floor_ros.core.pressure.model import (
    PressureModelParams,
    default_grid,
    evaluate_on_frame,
    evaluate_points,
)
from shoe_floor_ros.core.pressure.stance_contour import SoleOutlineConfig, stance_contour

NAME = "pressure"
OUTPUTS = ("pressure",)


@dataclass(frozen=True)
class Params:
    cell_size_m: float = 0.005        # grid knob
    sigma: float = 0.4
    heel_peak_m: float = 0.035
    toe_peak_from_front_m: float = 0.07
    min_force_n: float = 1.0          # below: no field (swing / lift-off)
    sole_length_m: float = 0.27

    def __post_init__(self) -> None:
        if not (0.0005 <= self.cell_size_m <= 0.05):
            raise ValueError(f"cell_size_m must be in [0.5 mm, 50 mm], got {self.cell_size_m}")
        if not self.sigma > 0:
            raise ValueError("sigma must be > 0")


def inputs(params: Params) -> tuple[tuple[str, ...], tuple[str, ...]]:
    return ("kinematics",), ("sole_wear",)


@dataclass
class PressureTruth:
    """Per sample (None where no field): the contact polygon (in B, pose in shoe), model
    parameters and the field on its grid."""

    polygons: list[ContactPolygon | None]
    params: list[PressureModelParams | None]
    fields: list[GridField | None]
    frames: list[ContactFrame | None]
    scales: list[float]               # model -> pressure factor (normalises to F_z)
    attenuation: Any = None           # callable (x_shoe, y_shoe) -> factor, or None

    def at_points(self, i: int, x_shoe_m: np.ndarray, y_shoe_m: np.ndarray) -> np.ndarray:
        """True pressure [Pa] of sample ``i`` at shoe-frame points (continuum model)."""
        fr, pp, fld = self.frames[i], self.params[i], self.fields[i]
        if fr is None or pp is None or fld is None:
            return np.zeros(np.shape(x_shoe_m))
        xb = np.asarray(x_shoe_m, float) - fr.origin_in_shoe_x_m
        yb = np.asarray(y_shoe_m, float) - fr.origin_in_shoe_y_m
        p = evaluate_points(pp, fr, xb, yb) * self.scales[i]
        if self.attenuation is not None:
            p = p * self.attenuation(np.asarray(x_shoe_m, float), np.asarray(y_shoe_m, float))
        return p


def heel_share(stance_fraction: float) -> float:
    return float(np.clip(1.0 - stance_fraction / 0.8, 0.0, 1.0) ** 1.3)


def run(ctx: Any, params: Params, products: dict[str, dict[str, Any]]) -> None:
    outline = SoleOutlineConfig(length_m=params.sole_length_m)
    for foot in ctx.scene.feet:
        kin = products[foot]["kinematics"]
        wear = products[foot].get("sole_wear")
        atten = wear.attenuation if wear is not None else None
        polys: list[ContactPolygon | None] = []
        pars: list[PressureModelParams | None] = []
        fields: list[GridField | None] = []
        frames: list[ContactFrame | None] = []
        scales: list[float] = []
        for i in range(kin.n):
            fz = float(kin.grf_n[i, 2])
            if not kin.in_contact[i] or fz < params.min_force_n:
                polys.append(None)
                pars.append(None)
                fields.append(None)
                frames.append(None)
                scales.append(0.0)
                continue
            s = float(kin.stance_fraction[i])
            poly = stance_contour(outline, s)
            ls = poly.length_m
            wh = heel_share(s)
            pp = PressureModelParams.from_peaks(
                wh * fz, (1.0 - wh) * fz, min(params.heel_peak_m, 0.45 * ls),
                ls - min(params.toe_peak_from_front_m, 0.45 * ls), ls, params.sigma)
            frame = ContactFrame.from_polygon(poly)
            grid: GridSpec = default_grid(poly, params.cell_size_m)
            p, mask, _ = evaluate_on_frame(pp, frame, grid, None)
            if atten is not None:
                xs, ys = grid.centres()
                p = p * atten(xs + frame.origin_in_shoe_x_m, ys + frame.origin_in_shoe_y_m)
            total = float(p.sum()) * grid.cell_area_m2
            scale = fz / total if total > 0 else 0.0
            fld = GridField(grid, p * scale, mask)
            scales.append(scale)
            polys.append(poly)
            pars.append(pp)
            fields.append(fld)
            frames.append(frame)
        products[foot]["pressure"] = PressureTruth(polys, pars, fields, frames, scales, atten)
