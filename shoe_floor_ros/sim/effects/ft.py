"""Effect ``ft``: forefoot and hindfoot 6-DOF F/T sensors and their sum (SFI Sec. 2).

The true field splits the ground reaction between the sensors: cells behind ``split_x_m`` (shoe
frame) load the hindfoot sensor, the rest the forefoot one. Shear per cell is the friction truth
when ``friction`` is declared, else proportional to the cell's normal force. Each sensor's wrench
is expressed in its own frame (pose in the shoe frame, :class:`~shoe_floor_ros.core.ft.
wrench_transform.SensorPose`, the ft_driver defaults); the total wrench is in the shoe frame about
its origin, so COP = (-T_y / F_z, T_x / F_z). Sensors are tared: zero in swing.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from shoe_floor_ros.core.ft.wrench_transform import SensorPose

NAME = "ft"
OUTPUTS = ("ft",)


@dataclass(frozen=True)
class Params:
    hindfoot_position_m: tuple[float, float, float] = (0.05, 0.0, 0.017)
    forefoot_position_m: tuple[float, float, float] = (0.19, 0.0, 0.012)
    hindfoot_rpy_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)
    forefoot_rpy_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)
    split_x_m: float = 0.12

    def __post_init__(self) -> None:
        SensorPose(tuple(self.hindfoot_position_m), tuple(self.hindfoot_rpy_rad))  # type: ignore[arg-type]
        SensorPose(tuple(self.forefoot_position_m), tuple(self.forefoot_rpy_rad))  # type: ignore[arg-type]


def inputs(params: Params) -> tuple[tuple[str, ...], tuple[str, ...]]:
    return ("kinematics", "pressure"), ("friction",)


@dataclass
class FtReadings:
    hindfoot: np.ndarray     # (n, 6) sensor frame [N, N m]
    forefoot: np.ndarray     # (n, 6)
    total: np.ndarray        # (n, 6) shoe frame about the shoe origin
    hindfoot_pose: SensorPose
    forefoot_pose: SensorPose


def _from_shoe(pose: SensorPose, w: np.ndarray) -> np.ndarray:
    r = np.asarray(pose._r)
    f = w[:, :3]
    t = w[:, 3:] - np.cross(np.asarray(pose.position_m, float), f)
    return np.concatenate([f @ r, t @ r], axis=1)   # rows: R^T f


def run(ctx: Any, params: Params, products: dict[str, dict[str, Any]]) -> None:
    hp = SensorPose(tuple(params.hindfoot_position_m), tuple(params.hindfoot_rpy_rad))  # type: ignore[arg-type]
    fp = SensorPose(tuple(params.forefoot_position_m), tuple(params.forefoot_rpy_rad))  # type: ignore[arg-type]
    for foot in ctx.scene.feet:
        kin = products[foot]["kinematics"]
        pres = products[foot]["pressure"]
        fric = products[foot].get("friction")
        n = kin.n
        parts = np.zeros((2, n, 6))          # [hind, fore] about the shoe origin, shoe frame
        for i in range(n):
            fld = pres.fields[i]
            if fld is None:
                continue
            fr = pres.frames[i]
            iy, ix = np.nonzero(fld.mask)
            g = fld.grid
            xb = g.origin_x_m + (ix + 0.5) * g.cell_size_m
            yb = g.origin_y_m + (iy + 0.5) * g.cell_size_m
            xs = xb + fr.origin_in_shoe_x_m
            ys = yb + fr.origin_in_shoe_y_m
            fz = fld.values[iy, ix] * g.cell_area_m2
            res = fric.results[i] if fric is not None else None
            if res is not None:
                # beams follow np.nonzero(mask) order (build_network), same as here
                fx, fy = res.friction_x_n, res.friction_y_n
            elif hasattr(pres, "shear_n"):          # truth model: its own per-cell shear
                fx, fy = pres.shear_n(i)
            else:
                tot = fz.sum()
                share = fz / tot if tot > 0 else fz
                fx, fy = share * kin.grf_n[i, 0], share * kin.grf_n[i, 1]
            hind = xs < params.split_x_m
            for k, m in enumerate((hind, ~hind)):
                parts[k, i] = (fx[m].sum(), fy[m].sum(), fz[m].sum(), (ys[m] * fz[m]).sum(),
                               -(xs[m] * fz[m]).sum(), (xs[m] * fy[m] - ys[m] * fx[m]).sum())
        products[foot]["ft"] = FtReadings(_from_shoe(hp, parts[0]), _from_shoe(fp, parts[1]),
                                          parts[0] + parts[1], hp, fp)
