"""Contact frame B and the contour branches (SFI Sec. 3.1, Fig. 3).

B has its origin at the rear tip C1 of the contact patch C, x forward (through the front tip C2 at
x = l_s) and y to the left. The contour is split into the left branch y+(x) (C1 C+ C2) and the
right branch y-(x) (C1 C- C2). For a polygon that is not x-monotone, y+(x) / y-(x) are the
outermost crossings of the section line, so the section C_x spans the whole patch width at x.

A :class:`~shoe_floor_ros.core.contour.ContactPolygon` is already expressed in B; this module
measures where its rear tip really is (``x_rear_m``, 0 for a well-formed contour) so the log-normal
argument x - x_rear is never shifted by a contour that does not start exactly at 0, and maps
shoe-frame points (PSECR units, COP) into B with the polygon's planar pose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from shoe_floor_ros.core.interfaces import ContactPolygon


@dataclass(frozen=True)
class ContactFrame:
    x_m: np.ndarray            # polygon vertices in B
    y_m: np.ndarray
    x_rear_m: float            # x of C1 (min x)
    length_m: float            # l_s
    rear_tip_y_m: float        # y of C1 (middle of the rear-most vertices)
    front_tip_y_m: float
    origin_in_shoe_x_m: float = 0.0
    origin_in_shoe_y_m: float = 0.0
    heading_in_shoe_rad: float = 0.0

    @staticmethod
    def from_polygon(polygon: ContactPolygon) -> ContactFrame:
        """Frame of a valid polygon (raises ValueError for < 3 finite vertices or zero area)."""
        if not polygon.valid:
            raise ValueError("contact polygon is not valid (need >= 3 finite vertices, area > 0)")
        x = np.asarray(polygon.x_m, float)
        y = np.asarray(polygon.y_m, float)
        x0, x1 = float(x.min()), float(x.max())
        tol = 1e-9 * max(1.0, x1 - x0)
        return ContactFrame(x, y, x0, x1 - x0, float(np.mean(y[x <= x0 + tol])),
                            float(np.mean(y[x >= x1 - tol])), polygon.origin_in_shoe_x_m,
                            polygon.origin_in_shoe_y_m, polygon.heading_in_shoe_rad)

    def branches(self, x_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(y-(x), y+(x)) at each x [m]; both 0 and width 0 outside [x_rear, x_rear + l_s]."""
        xq = np.asarray(x_m, float)
        flat = xq.reshape(-1, 1)
        xa, ya = self.x_m[None, :], self.y_m[None, :]
        xb = np.concatenate([self.x_m[1:], self.x_m[:1]])[None, :]
        yb = np.concatenate([self.y_m[1:], self.y_m[:1]])[None, :]
        lo, hi = np.minimum(xa, xb), np.maximum(xa, xb)
        hit = (flat >= lo) & (flat <= hi)
        dx = xb - xa
        t = np.where(np.abs(dx) > 0, (flat - xa) / np.where(np.abs(dx) > 0, dx, 1.0), 0.0)
        yc = ya + np.clip(t, 0.0, 1.0) * (yb - ya)
        vertical = np.abs(dx) == 0
        # a vertical edge crossed at its x contributes both of its ends
        y_hi = np.where(vertical, np.maximum(ya, yb), yc)
        y_lo = np.where(vertical, np.minimum(ya, yb), yc)
        any_hit = hit.any(axis=1)
        y_plus = np.where(any_hit, np.max(np.where(hit, y_hi, -np.inf), axis=1), 0.0)
        y_minus = np.where(any_hit, np.min(np.where(hit, y_lo, np.inf), axis=1), 0.0)
        return y_minus.reshape(xq.shape), y_plus.reshape(xq.shape)

    def lateral_u(self, x_m: np.ndarray, y_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """u = -1 + 2 (y - y-)/(y+ - y-) (Eq. 2) and the width y+ - y- at each point."""
        y_minus, y_plus = self.branches(x_m)
        width = y_plus - y_minus
        safe = np.where(width > 0, width, 1.0)
        u = np.where(width > 0, -1.0 + 2.0 * (np.asarray(y_m, float) - y_minus) / safe, 0.0)
        return u, width

    def shoe_to_contact(self, x_shoe_m: npt.ArrayLike, y_shoe_m: npt.ArrayLike
                        ) -> tuple[np.ndarray, np.ndarray]:
        """Map shoe-frame points into B (inverse of B's planar pose in the shoe frame)."""
        c, s = math.cos(self.heading_in_shoe_rad), math.sin(self.heading_in_shoe_rad)
        dx = np.asarray(x_shoe_m, float) - self.origin_in_shoe_x_m
        dy = np.asarray(y_shoe_m, float) - self.origin_in_shoe_y_m
        return c * dx + s * dy, -s * dx + c * dy

    def contact_to_shoe(self, x_m: npt.ArrayLike, y_m: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        c, s = math.cos(self.heading_in_shoe_rad), math.sin(self.heading_in_shoe_rad)
        x, y = np.asarray(x_m, float), np.asarray(y_m, float)
        return self.origin_in_shoe_x_m + c * x - s * y, self.origin_in_shoe_y_m + s * x + c * y
