"""Effect ``sensor_noise``: white Gaussian noise on the F/T and/or PSECR readings (fixed seed).

``targets`` chooses the sensors; each target is a required input, so noise on a sensor the scene
does not have is a clear error. PSECR force stays >= 0 (a rubber sensor does not read tension).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

NAME = "sensor_noise"
OUTPUTS = ("sensor_noise",)
TARGETS = ("ft", "psecr")


@dataclass(frozen=True)
class Params:
    targets: tuple[str, ...] = ("ft", "psecr")
    force_std_n: float = 1.0
    torque_std_n_m: float = 0.02
    psecr_std_n: float = 0.2

    def __post_init__(self) -> None:
        for t in self.targets:
            if t not in TARGETS:
                raise ValueError(f"targets: unknown sensor {t!r} (known: {', '.join(TARGETS)})")
        if min(self.force_std_n, self.torque_std_n_m, self.psecr_std_n) < 0:
            raise ValueError("noise standard deviations must be >= 0")


def inputs(params: Params) -> tuple[tuple[str, ...], tuple[str, ...]]:
    return tuple(params.targets), ()


def run(ctx: Any, params: Params, products: dict[str, dict[str, Any]]) -> None:
    for foot in ctx.scene.feet:
        p = products[foot]
        if "ft" in params.targets:
            ft = p["ft"]
            rng = ctx.rng(NAME + "/ft", foot)
            std = np.array([params.force_std_n] * 3 + [params.torque_std_n_m] * 3)
            ft.hindfoot = ft.hindfoot + rng.standard_normal(ft.hindfoot.shape) * std
            ft.forefoot = ft.forefoot + rng.standard_normal(ft.forefoot.shape) * std
            # the total is the sum of what the sensors measure
            h = _to_shoe(ft.hindfoot_pose, ft.hindfoot)
            f = _to_shoe(ft.forefoot_pose, ft.forefoot)
            ft.total = h + f
        if "psecr" in params.targets:
            ps = p["psecr"]
            rng = ctx.rng(NAME + "/psecr", foot)
            ps.force_n = np.maximum(ps.force_n + rng.standard_normal(ps.force_n.shape)
                                    * params.psecr_std_n, 0.0)
        p["sensor_noise"] = params


def _to_shoe(pose: Any, w: np.ndarray) -> np.ndarray:
    r = np.asarray(pose._r)
    f = w[:, :3] @ r.T
    t = w[:, 3:] @ r.T + np.cross(np.asarray(pose.position_m, float), f)
    return np.concatenate([f, t], axis=1)
