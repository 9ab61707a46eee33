"""Regular 2-D grids for fields over the contact patch (pressure, friction, deformation).

Matches ``shoe_floor_msgs/GridSpec``: cell (ix, iy) has its centre at
(origin_x_m + (ix + 0.5) c, origin_y_m + (iy + 0.5) c); arrays are indexed ``[iy, ix]`` and sent
row-major.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class GridSpec:
    origin_x_m: float
    origin_y_m: float
    cell_size_m: float
    nx: int
    ny: int

    def __post_init__(self) -> None:
        if not (self.cell_size_m > 0 and np.isfinite(self.cell_size_m)):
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
        nx = max(1, int(np.ceil((x_max_m - x_min_m) / cell_size_m - 1e-9)))
        ny = max(1, int(np.ceil((y_max_m - y_min_m) / cell_size_m - 1e-9)))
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
