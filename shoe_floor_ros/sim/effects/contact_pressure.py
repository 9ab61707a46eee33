"""Effect ``contact_pressure``: the truth model's normal-load and shear fields (gait
``contact_truth``; docs/validation.md) as the ``pressure`` product the sensor effects read.

Per sample: the field on the brush-element grid (10 mm cells) in a contact frame B whose origin
is the rear of the loaded region, the loaded region's outline, and the per-cell shear (the F/T
effect uses it instead of a load-proportional split). ``at_points`` returns the pressure
averaged over a ``unit_side_m`` square around each point (a PSECR unit reads the mean over its
area). There are no log-normal x Legendre parameters (``params`` is None per sample).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from shoe_floor_ros.core.interfaces import ContactPolygon, GridField, GridSpec
from shoe_floor_ros.core.pressure.contact_frame import ContactFrame
from shoe_floor_ros.core.pressure.stance_contour import SoleOutlineConfig, outline_between

NAME = "contact_pressure"
OUTPUTS = ("pressure",)


@dataclass(frozen=True)
class Params:
    unit_side_m: float = 0.01

    def __post_init__(self) -> None:
        if not 0.0 < self.unit_side_m <= 0.05:
            raise ValueError(f"unit_side_m must be in (0, 0.05], got {self.unit_side_m}")


def inputs(params: Params) -> tuple[tuple[str, ...], tuple[str, ...]]:
    return ("kinematics",), ()


@dataclass
class ContactPressureTruth:
    kin: Any
    unit_side_m: float
    polygons: list[ContactPolygon | None]
    fields: list[GridField | None]
    frames: list[ContactFrame | None]
    params: list[None]

    def _at(self, i: int) -> tuple[Any, int] | None:
        j = int(self.kin.stance_of[i])
        if j < 0:
            return None
        return self.kin.stances[j], int(self.kin.index_in[i])

    def at_points(self, i: int, x_shoe_m: np.ndarray, y_shoe_m: np.ndarray) -> np.ndarray:
        """Pressure [Pa] averaged over a unit square around each shoe-frame point."""
        got = self._at(i)
        if got is None or self.fields[i] is None:
            return np.zeros(np.shape(x_shoe_m))
        tr, k = got
        return tr.unit_average_pa(k, np.asarray(x_shoe_m, float), np.asarray(y_shoe_m, float),
                                  self.unit_side_m)

    def shear_n(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """Per-cell floor shear on the sole [N], cells in ``np.nonzero(mask)`` order."""
        got = self._at(i)
        fld = self.fields[i]
        if got is None or fld is None:
            return np.zeros(0), np.zeros(0)
        tr, k = got
        iy, ix = np.nonzero(fld.mask)
        lut = _cell_lut(tr, fld)
        e = lut[iy, ix]
        return tr.element_shear_n[k, e, 0], tr.element_shear_n[k, e, 1]


def _cell_lut(tr: Any, fld: GridField) -> np.ndarray:
    el = tr.elements
    c = fld.grid.cell_size_m
    lut = np.full(fld.grid.shape, -1, np.int64)
    ix = np.floor(el.x_m / c).astype(int)
    iy = np.floor((el.y_m + 0.06) / c).astype(int)
    lut[iy, ix] = np.arange(el.n)
    return lut


def run(ctx: Any, params: Params, products: dict[str, dict[str, Any]]) -> None:
    for foot in ctx.scene.feet:
        kin = products[foot]["kinematics"]
        if not hasattr(kin, "stances"):
            raise ValueError("effect 'contact_pressure' needs gait kind 'contact_truth'")
        polys: list[ContactPolygon | None] = []
        fields: list[GridField | None] = []
        frames: list[ContactFrame | None] = []
        for i in range(kin.n):
            j = int(kin.stance_of[i])
            tr = kin.stances[j] if j >= 0 else None
            k = int(kin.index_in[i])
            if tr is None or not tr.grf_n[k, 2] > 0.0:
                polys.append(None)
                fields.append(None)
                frames.append(None)
                continue
            el = tr.elements
            c = float(np.sqrt(el.area_m2))
            loaded = tr.element_normal_n[k] > 0.0
            x0 = max(0.0, float(el.x_m[loaded].min()) - 0.5 * c)
            x1 = min(tr.params.shape.length_m, float(el.x_m[loaded].max()) + 0.5 * c)
            poly = outline_between(SoleOutlineConfig(length_m=tr.params.shape.length_m), x0, x1)
            frame = ContactFrame.from_polygon(poly)
            nx = round(tr.params.shape.length_m / c)
            grid = GridSpec(-x0, -0.06, c, nx, round(0.12 / c))
            vals = np.zeros(grid.shape)
            ix = np.floor(el.x_m / c).astype(int)
            iy = np.floor((el.y_m + 0.06) / c).astype(int)
            vals[iy, ix] = tr.element_normal_n[k] / el.area_m2
            polys.append(poly)
            fields.append(GridField(grid, vals, vals > 0.0))
            frames.append(frame)
        products[foot]["pressure"] = ContactPressureTruth(kin, params.unit_side_m, polys, fields,
                                                          frames, [None] * kin.n)
