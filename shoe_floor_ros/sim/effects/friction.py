"""Effect ``friction``: the true friction / slip field per sample from the project's beam-spring
solver (:mod:`shoe_floor_ros.core.friction`, SFI Sec. 3.2) fed with the true pressure field
and the true shear. Live-mode solver (state carried from frame to frame, reset at heel strike);
mu in force is mu_static while the patch holds and the sliding COF in (prescribed) global slip
(``Kinematics.available_cof``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from shoe_floor_ros.core.friction.material import SoleMaterial
from shoe_floor_ros.core.friction.network import build_network
from shoe_floor_ros.core.friction.solver import (
    FrictionResult,
    FrictionSolverConfig,
    StatefulFrictionSolver,
)

NAME = "friction"
OUTPUTS = ("friction",)


@dataclass(frozen=True)
class Params:
    tolerance_n: float = 1e-4
    max_iterations: int = 300
    substeps: int = 1
    min_force_n: float = 20.0      # below: no solve (the field is flagged invalid)

    def __post_init__(self) -> None:
        if not self.tolerance_n > 0 or self.max_iterations < 1 or self.substeps < 1:
            raise ValueError("tolerance_n > 0, max_iterations >= 1 and substeps >= 1 are needed")


def inputs(params: Params) -> tuple[tuple[str, ...], tuple[str, ...]]:
    return ("kinematics", "pressure"), ()


@dataclass
class FrictionTruth:
    results: list[FrictionResult | None]

    def slip_fraction(self) -> np.ndarray:
        return np.array([r.slip_fraction if r is not None else 0.0 for r in self.results])


def run(ctx: Any, params: Params, products: dict[str, dict[str, Any]]) -> None:
    sc = ctx.scene
    material = SoleMaterial.from_shore_a(sc.sole.shore_a, sc.sole.thickness_m)
    cfg = FrictionSolverConfig(tolerance_n=params.tolerance_n,
                               max_iterations=params.max_iterations, substeps=params.substeps)
    for foot in sc.feet:
        kin = products[foot]["kinematics"]
        pres = products[foot]["pressure"]
        solver = StatefulFrictionSolver(cfg)
        cof = kin.available_cof
        out: list[FrictionResult | None] = []
        last_step = -2
        for i in range(kin.n):
            fld = pres.fields[i]
            if kin.step_index[i] != last_step:
                solver.reset()
                last_step = int(kin.step_index[i])
            if fld is None or kin.grf_n[i, 2] < params.min_force_n:
                out.append(None)
                continue
            net = build_network(fld, material)
            fx, fy = float(kin.grf_n[i, 0]), float(kin.grf_n[i, 1])
            # global slip sits on the cone of the sliding COF: a hair below keeps it there
            # despite rounding
            mu = float(cof[i]) * (1 - 1e-9) if kin.global_slip[i] else kin.mu_static
            out.append(solver.step(net, fx, fy, mu))
        products[foot]["friction"] = FrictionTruth(out)
