"""Contact contour polygons in the contact frame B (SFI Sec. 3.1).

Frame B: origin at the rear tip C1 of the contact patch, x forward through the front tip C2
(x = l_s), y left. The polygon is closed implicitly (last vertex joins the first), counter-
clockwise. The pose of B in the shoe frame is carried along so fields can be drawn in the shoe.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np


class ContourSource(IntEnum):
    """Mirrors ``ContactContour.SOURCE_*``."""

    VISION = 0
    STANCE_MODEL = 1
    NONE = 2


@dataclass
class ContactPolygon:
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
