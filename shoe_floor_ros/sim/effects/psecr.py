"""Effect ``psecr``: the 32-unit PSECR array (seed 000 Sec. 2) sampled from the true pressure.

Unit force = true pressure at the unit centre x unit area; raw counts = force x
``counts_per_n``; a unit above ``saturation_n`` reads the saturation value with STATUS_SATURATED.
Layout: ``core.psecr.layout.default_layout`` (config/psecr_layout.yaml), mirrored for the right
foot; overridable with ``layout_file``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from shoe_floor_ros.core.psecr.layout import PsecrLayout, default_layout, load_layout

NAME = "psecr"
OUTPUTS = ("psecr",)
STATUS_OK, STATUS_SATURATED = 0, 1


@dataclass(frozen=True)
class Params:
    unit_area_m2: float = 1.0e-4     # 10 mm x 10 mm units
    counts_per_n: float = 40.0
    saturation_n: float = 100.0
    layout_file: str = ""

    def __post_init__(self) -> None:
        if not (self.unit_area_m2 > 0 and self.counts_per_n > 0 and self.saturation_n > 0):
            raise ValueError("unit_area_m2, counts_per_n and saturation_n must be > 0")


def inputs(params: Params) -> tuple[tuple[str, ...], tuple[str, ...]]:
    return ("kinematics", "pressure"), ()


@dataclass
class PsecrReadings:
    layout: PsecrLayout
    force_n: np.ndarray      # (n, units)
    status: np.ndarray       # (n, units) uint8
    counts_per_n: float

    @property
    def raw(self) -> np.ndarray:
        return np.round(self.force_n * self.counts_per_n)


def run(ctx: Any, params: Params, products: dict[str, dict[str, Any]]) -> None:
    for foot in ctx.scene.feet:
        lay = load_layout(params.layout_file, foot) if params.layout_file else default_layout(foot)
        pres = products[foot]["pressure"]
        kin = products[foot]["kinematics"]
        x, y = np.asarray(lay.x_m), np.asarray(lay.y_m)
        force = np.zeros((kin.n, lay.n_units))
        for i in range(kin.n):
            if pres.fields[i] is not None:
                force[i] = pres.at_points(i, x, y) * params.unit_area_m2
        status = np.where(force > params.saturation_n, STATUS_SATURATED, STATUS_OK).astype(np.uint8)
        force = np.minimum(force, params.saturation_n)
        products[foot]["psecr"] = PsecrReadings(lay, force, status, params.counts_per_n)
