"""Values shared between the core's domains and the processors.

Stamped samples and wrenches, the estimator's force input, the calibrated PSECR frame, the
contact polygon, fields on a grid, and the error a core model raises for input it cannot take.

Stamps are host-clock nanoseconds (docs/topics.md "Clocks"); seconds appear only at the edges
(CSV files, plots, log lines).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum
from typing import Generic, TypeVar

import numpy as np

T = TypeVar("T")


class BadInputError(ValueError):
    """Input a core model cannot take (NaN/Inf inside the contact, a negative scale, ...)."""


@dataclass(frozen=True)
class Stamped(Generic[T]):
    """A value with the header stamp of the sample it belongs to [ns]."""

    stamp_ns: int
    value: T


@dataclass(frozen=True)
class StampedWrench:
    """A wrench sample (``geometry_msgs/WrenchStamped``): force [N], torque [N m], its frame."""

    stamp_ns: int
    fx_n: float
    fy_n: float
    fz_n: float
    tx_nm: float = 0.0
    ty_nm: float = 0.0
    tz_nm: float = 0.0


@dataclass
class ForceInput:
    """Total wrench in the shoe frame (force on the shoe, F_z > 0 in contact) and the split
    into the hindfoot / forefoot normal forces s_H, s_T (SFI Sec. 3.1, Eq. 1)."""

    normal_force_n: float               # total F_z
    moment_x_nm: float
    moment_y_nm: float
    heel_force_n: float                 # hindfoot sensor F_z  -> s_H
    toe_force_n: float                  # forefoot sensor F_z  -> s_T


@dataclass
class CalibratedPsecrFrame:
    """One calibrated PSECR frame: unit forces [N], unit status (``PsecrReadings.STATUS_*``) and
    the unit layout in the shoe frame with each unit's transverse section (SFI Sec. 3.1), as
    carried by ``PsecrReadings``. The raw datagram is ``core.psecr.protocol.PsecrPacket``."""

    force_n: np.ndarray
    status: np.ndarray
    unit_x_m: np.ndarray
    unit_y_m: np.ndarray
    section_index: np.ndarray

    @staticmethod
    def empty() -> CalibratedPsecrFrame:
        z = np.zeros(0)
        return CalibratedPsecrFrame(z, np.zeros(0, np.uint8), z, z, np.zeros(0, int))


class ContourSource(IntEnum):
    """Mirrors ``ContactContour.SOURCE_*``."""

    VISION = 0
    STANCE_MODEL = 1
    NONE = 2


@dataclass
class ContactPolygon:
    """A contact contour in the contact frame B (SFI Sec. 3.1).

    Frame B: origin at the rear tip C1 of the contact patch, x forward through the front tip C2
    (x = l_s), y left. The polygon is closed implicitly (last vertex joins the first), counter-
    clockwise. The pose of B in the shoe frame is carried along so fields can be drawn in the shoe.
    """

    x_m: np.ndarray
    y_m: np.ndarray
    source: ContourSource = ContourSource.NONE
    origin_in_shoe_x_m: float = 0.0
    origin_in_shoe_y_m: float = 0.0
    heading_in_shoe_rad: float = 0.0

    @property
    def valid(self) -> bool:
        return (len(self.x_m) >= 3 and bool(np.all(np.isfinite(self.x_m)))
                and bool(np.all(np.isfinite(self.y_m))) and self.area_m2 > 0.0)

    @property
    def area_m2(self) -> float:
        """Shoelace area (positive for counter-clockwise)."""
        if len(self.x_m) < 3:
            return 0.0
        x, y = self.x_m, self.y_m
        return float(0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))

    @property
    def length_m(self) -> float:
        """l_s: extent along x (C1 at x = min, C2 at x = max)."""
        return float(np.ptp(self.x_m)) if len(self.x_m) else 0.0

    @staticmethod
    def empty() -> ContactPolygon:
        return ContactPolygon(np.zeros(0), np.zeros(0), ContourSource.NONE)


@dataclass(frozen=True)
class GridSpec:
    """A regular 2-D grid over the contact patch (``shoe_floor_msgs/GridSpec``).

    Cell (ix, iy) has its centre at (origin_x_m + (ix + 0.5) c, origin_y_m + (iy + 0.5) c);
    arrays are indexed ``[iy, ix]`` and sent row-major.
    """

    origin_x_m: float
    origin_y_m: float
    cell_size_m: float
    nx: int
    ny: int

    def __post_init__(self) -> None:
        if not (self.cell_size_m > 0 and math.isfinite(self.cell_size_m)):
            raise ValueError(f"cell_size_m must be > 0, got {self.cell_size_m}")
        if self.nx < 0 or self.ny < 0:
            raise ValueError(f"grid size must be >= 0, got {self.nx} x {self.ny}")

    @property
    def cell_area_m2(self) -> float:
        return self.cell_size_m * self.cell_size_m

    @property
    def shape(self) -> tuple[int, int]:
        return (self.ny, self.nx)

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Cell-centre coordinates ``(x_m, y_m)``, each of shape ``(ny, nx)``."""
        xs = self.origin_x_m + (np.arange(self.nx) + 0.5) * self.cell_size_m
        ys = self.origin_y_m + (np.arange(self.ny) + 0.5) * self.cell_size_m
        return np.meshgrid(xs, ys)

    @staticmethod
    def covering(x_min_m: float, x_max_m: float, y_min_m: float, y_max_m: float,
                 cell_size_m: float) -> GridSpec:
        """Smallest grid of ``cell_size_m`` cells, anchored at (x_min, y_min), covering the box."""
        nx = max(1, math.ceil((x_max_m - x_min_m) / cell_size_m - 1e-9))
        ny = max(1, math.ceil((y_max_m - y_min_m) / cell_size_m - 1e-9))
        return GridSpec(float(x_min_m), float(y_min_m), float(cell_size_m), nx, ny)


@dataclass
class GridField:
    """Values on a grid with a mask of the cells inside the contact patch."""

    grid: GridSpec
    values: np.ndarray        # (ny, nx), float64
    mask: np.ndarray          # (ny, nx), bool: cell inside the contact

    def __post_init__(self) -> None:
        if self.values.shape != self.grid.shape or self.mask.shape != self.grid.shape:
            raise ValueError(f"field shape {self.values.shape} / mask {self.mask.shape} "
                             f"!= grid {self.grid.shape}")
