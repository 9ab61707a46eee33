"""Effect ``wear``: WEAR Archard wear of the outsole after ``sliding_distance_m``
(:mod:`shoe_floor_ros.sim.wear`), applied to the walking scene.

Provides ``sole_wear`` (the :class:`~shoe_floor_ros.sim.wear.WearResult` plus an attenuation
map). Coupling reading: a tread worn by w carries less of the load,
p -> p (1 - ``load_loss`` min(1, w / ``tread_depth_m``)), renormalised to F_z by ``pressure``
(worn tread no longer grips into the floor; WEAR Sec. 4 "running-in", drainage loss).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.interpolate import RegularGridInterpolator

from shoe_floor_ros.sim.wear import WearParams, WearResult, simulate_wear

NAME = "wear"
OUTPUTS = ("sole_wear",)


@dataclass(frozen=True)
class Params:
    sliding_distance_m: float = 2000.0
    wear_coefficient_mm3_per_n_m: float = 0.0085
    max_wear_per_iteration_m: float = 0.2e-3
    cell_size_m: float = 0.004
    tread_depth_m: float = 0.003
    load_loss: float = 0.5

    def __post_init__(self) -> None:
        if not (self.tread_depth_m > 0 and 0 <= self.load_loss <= 1):
            raise ValueError("tread_depth_m must be > 0 and load_loss in [0, 1]")


def inputs(params: Params) -> tuple[tuple[str, ...], tuple[str, ...]]:
    return (), ()


@dataclass
class SoleWear:
    result: WearResult
    tread_depth_m: float
    load_loss: float

    def __post_init__(self) -> None:
        r = self.result
        self._interp = RegularGridInterpolator((r.y_m, r.x_m), r.wear_m, bounds_error=False,
                                               fill_value=0.0)

    def wear_at(self, x_shoe_m: np.ndarray, y_shoe_m: np.ndarray) -> np.ndarray:
        pts = np.stack([np.ravel(y_shoe_m), np.ravel(x_shoe_m)], axis=1)
        return self._interp(pts).reshape(np.shape(x_shoe_m))

    def attenuation(self, x_shoe_m: np.ndarray, y_shoe_m: np.ndarray) -> np.ndarray:
        w = self.wear_at(x_shoe_m, y_shoe_m)
        return 1.0 - self.load_loss * np.minimum(1.0, w / self.tread_depth_m)


def run(ctx: Any, params: Params, products: dict[str, dict[str, Any]]) -> None:
    sc = ctx.scene
    res = simulate_wear(WearParams(
        wear_coefficient_m3_per_n_m=params.wear_coefficient_mm3_per_n_m * 1e-9,
        max_wear_per_iteration_m=params.max_wear_per_iteration_m,
        sliding_distance_m=params.sliding_distance_m, cell_size_m=params.cell_size_m,
        shore_a=sc.sole.shore_a, thickness_m=sc.sole.thickness_m))
    for foot in sc.feet:
        products[foot]["sole_wear"] = SoleWear(res, params.tread_depth_m, params.load_loss)
