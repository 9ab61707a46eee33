"""numba twins of the contact-frame geometry (SFI Sec. 3.1, Fig. 3) used per frame.

Same algorithms as :class:`~shoe_floor_ros.core.pressure.contact_frame.ContactFrame` (the NumPy
reference) and :attr:`ContactPolygon.valid`, one point at a time: the contour branches y-(x),
y+(x) as the outermost crossings of the section line, the shoe-frame -> B map, and the polygon
check (finite vertices, >= 3 of them, shoelace area > 0) with its bounding box.
"""

from __future__ import annotations

import numpy as np
from numba import njit

POLYGON_OK = 0
POLYGON_NON_FINITE = 1
POLYGON_DEGENERATE = 2      # fewer than 3 vertices or zero area


@njit(cache=True, nogil=True)
def polygon_check_nb(x: np.ndarray, y: np.ndarray) -> tuple[int, float, float, float, float]:
    """(status, x_min, x_max, y_min, y_max) of a polygon; status one of ``POLYGON_*``."""
    n = x.size
    if y.size != n:
        return POLYGON_DEGENERATE, 0.0, 0.0, 0.0, 0.0
    for i in range(n):
        if not (np.isfinite(x[i]) and np.isfinite(y[i])):
            return POLYGON_NON_FINITE, 0.0, 0.0, 0.0, 0.0
    if n < 3:
        return POLYGON_DEGENERATE, 0.0, 0.0, 0.0, 0.0
    a = 0.0
    b = 0.0
    x0 = x1 = x[0]
    y0 = y1 = y[0]
    for i in range(n):
        j = i + 1 if i + 1 < n else 0
        a += x[i] * y[j]
        b += y[i] * x[j]
        x0 = min(x0, x[i])
        x1 = max(x1, x[i])
        y0 = min(y0, y[i])
        y1 = max(y1, y[i])
    if not 0.5 * abs(a - b) > 0.0:
        return POLYGON_DEGENERATE, 0.0, 0.0, 0.0, 0.0
    return POLYGON_OK, x0, x1, y0, y1


@njit(cache=True, nogil=True)
def branches_at_nb(px: np.ndarray, py: np.ndarray, x: float) -> tuple[float, float]:
    """(y-(x), y+(x)) of the closed polygon (px, py) at one x; (0, 0) where no edge is crossed.

    A vertical edge crossed at its x contributes both of its ends (as ``ContactFrame.branches``).
    """
    n = px.size
    y_plus = -np.inf
    y_minus = np.inf
    hit = False
    for i in range(n):
        j = i + 1 if i + 1 < n else 0
        xa, ya, xb, yb = px[i], py[i], px[j], py[j]
        if not (x >= min(xa, xb) and x <= max(xa, xb)):
            continue
        hit = True
        dx = xb - xa
        if abs(dx) > 0:
            t = min(max((x - xa) / dx, 0.0), 1.0)
            y_hi = y_lo = ya + t * (yb - ya)
        else:
            y_hi, y_lo = max(ya, yb), min(ya, yb)
        y_plus = max(y_plus, y_hi)
        y_minus = min(y_minus, y_lo)
    if not hit:
        return 0.0, 0.0
    return y_minus, y_plus


@njit(cache=True, nogil=True)
def shoe_to_contact_nb(x: float, y: float, ox: float, oy: float, c: float,
                       s: float) -> tuple[float, float]:
    """One shoe-frame point into B (B at (ox, oy) with heading cos ``c``, sin ``s``)."""
    dx = x - ox
    dy = y - oy
    return c * dx + s * dy, -s * dx + c * dy

