"""Effect ``psecr``: the 32-unit PSECR array (SFI Sec. 2) sampled from the true pressure.

Unit force = true pressure at the unit centre x unit area. Raw values are what the device would
send: the inverse of the reader's calibration (:class:`~shoe_floor_ros.core.psecr.calibration.
PsecrCalibration`, defaults = psecr_reader's), rounded to ADC counts, so a bag streamed by the
PSECR emulator and decoded by psecr_reader gives back the published ``force_n``. Published force
and status are the calibration applied to those raw values (saturated above the curve's top,
0 N with STATUS_DEAD for dead units). Layout: ``core.psecr.layout.default_layout``
(config/psecr_layout.yaml), mirrored for the right foot; overridable with ``layout_file``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from shoe_floor_ros.core.psecr.calibration import STATUS_DEAD, PsecrCalibration
from shoe_floor_ros.core.psecr.layout import PsecrLayout, default_layout, load_layout

NAME = "psecr"
OUTPUTS = ("psecr",)


@dataclass(frozen=True)
class Params:
    unit_area_m2: float = 1.0e-4     # 10 mm x 10 mm units
    layout_file: str = ""

    def __post_init__(self) -> None:
        if not self.unit_area_m2 > 0:
            raise ValueError("unit_area_m2 must be > 0")


def inputs(params: Params) -> tuple[tuple[str, ...], tuple[str, ...]]:
    return ("kinematics", "pressure"), ()


@dataclass
class PsecrReadings:
    layout: PsecrLayout
    force_n: np.ndarray                  # (n, units) physical force on each unit (noise adds here)
    true_force_n: np.ndarray             # (n, units) noiseless
    calibration: PsecrCalibration = field(default_factory=PsecrCalibration)
    dead: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))   # (units,)

    def frame(self, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(published force_n, raw, status) of sample ``i``."""
        raw = np.round(self.calibration.invert(np.maximum(self.force_n[i], 0.0)))
        if self.dead.size:
            raw = np.where(self.dead, 0.0, raw)
        force, status = self.calibration.apply(raw)
        if self.dead.size:
            status = np.where(self.dead, status | STATUS_DEAD, status).astype(np.uint8)
        return force, raw, status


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
        products[foot]["psecr"] = PsecrReadings(lay, force.copy(), force,
                                                PsecrCalibration(n_units=lay.n_units,
                                                                 unit_gain=(1.0,) * lay.n_units,
                                                                 unit_offset_raw=(100.0,) * lay.n_units),
                                                np.zeros(lay.n_units, bool))
