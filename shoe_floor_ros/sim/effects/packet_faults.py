"""Effect ``packet_faults``: dropped samples (per stream, independent, fixed seed) and dead /
saturated PSECR units. Dropped samples are simply absent from the bag (and so from the emulators'
UDP stream); dead units read 0 with STATUS_DEAD.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

NAME = "packet_faults"
OUTPUTS = ("packet_faults",)
TARGETS = ("ft", "psecr")


@dataclass(frozen=True)
class Params:
    targets: tuple[str, ...] = ("ft", "psecr")
    drop_probability: float = 0.01
    dead_units: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        for t in self.targets:
            if t not in TARGETS:
                raise ValueError(f"targets: unknown sensor {t!r} (known: {', '.join(TARGETS)})")
        if not 0.0 <= self.drop_probability < 1.0:
            raise ValueError(f"drop_probability must be in [0, 1), got {self.drop_probability}")


@dataclass
class Faults:
    keep: dict[str, np.ndarray]    # stream ("ft/forefoot", "ft/hindfoot", "psecr") -> (n,) bool


def inputs(params: Params) -> tuple[tuple[str, ...], tuple[str, ...]]:
    return tuple(params.targets), ("sensor_noise",)


def run(ctx: Any, params: Params, products: dict[str, dict[str, Any]]) -> None:
    for foot in ctx.scene.feet:
        p = products[foot]
        n = p["kinematics"].n
        keep: dict[str, np.ndarray] = {}
        streams = (["ft/forefoot", "ft/hindfoot"] if "ft" in params.targets else []) + \
                  (["psecr"] if "psecr" in params.targets else [])
        for s in streams:
            keep[s] = ctx.rng(NAME + "/" + s, foot).random(n) >= params.drop_probability
        if "psecr" in params.targets and params.dead_units:
            ps = p["psecr"]
            idx = [u for u in params.dead_units if 0 <= u < ps.force_n.shape[1]]
            ps.dead[idx] = True          # the unit reads raw 0: psecr_reader flags it dead
        p["packet_faults"] = Faults(keep)
