"""numba twins of the per-blob and per-dot loops of the vision pipeline (SFI Sec. 2).

:func:`weighted_centroids_nb` is :func:`.dots._weighted_centroids` (intensity-weighted centroid in
a circular window around each rough centre, weight = window-border median - grey level - 0.1 x the
blob's depth, edge-clamped patches) one blob at a time in float64 instead of (K, P, P) float32
arrays; :func:`points_in_polygon_nb` is :func:`.sole_layout.points_in_polygon` (even-odd rule)
one point at a time. The NumPy functions stay the reference; ``test/test_vision_numba.py``
checks agreement.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def _median_of_counts(hist: np.ndarray, total: int) -> float:
    """Median (mean of the two middle values for an even count) of values given by counts."""
    lo_rank = (total - 1) // 2
    hi_rank = total // 2
    seen = 0
    lo = -1
    for v in range(hist.size):
        seen += hist[v]
        if lo < 0 and seen > lo_rank:
            lo = v
        if seen > hi_rank:
            return 0.5 * (lo + v)
    return float(lo)


@njit(cache=True)
def weighted_centroids_nb(img: np.ndarray, centres: np.ndarray, radius_px: float) -> np.ndarray:
    """(K, 2) sub-pixel centres of the dark blobs at ``centres`` (K, 2) in the uint8 ``img``."""
    h, w = img.shape
    half = math.ceil(radius_px + 3)
    n = 2 * half + 1
    r2 = (radius_px + 2.0) ** 2
    out = np.empty((centres.shape[0], 2))
    uu = np.empty(n, np.int64)
    vv = np.empty(n, np.int64)
    nb = 4 * (n - 1)
    hist = np.empty(256, np.int64)
    for k in range(centres.shape[0]):
        cu = int(np.round(centres[k, 0]))
        cv = int(np.round(centres[k, 1]))
        for i in range(n):
            uu[i] = min(max(cu - half + i, 0), w - 1)
            vv[i] = min(max(cv - half + i, 0), h - 1)
        hist[:] = 0                             # the border's grey levels (uint8)
        for i in range(n):
            hist[img[vv[0], uu[i]]] += 1
            hist[img[vv[n - 1], uu[i]]] += 1
        for j in range(1, n - 1):
            hist[img[vv[j], uu[0]]] += 1
            hist[img[vv[j], uu[n - 1]]] += 1
        bg = _median_of_counts(hist, nb)
        lo = 255.0
        for j in range(n):
            for i in range(n):
                lo = min(lo, float(img[vv[j], uu[i]]))
        floor = 0.1 * max(bg - lo, 1.0)
        s = su = sv = 0.0
        for j in range(n):
            dv = vv[j] - centres[k, 1]
            for i in range(n):
                du = uu[i] - centres[k, 0]
                if du * du + dv * dv > r2:
                    continue
                wgt = bg - img[vv[j], uu[i]] - floor
                if wgt <= 0.0:
                    continue
                s += wgt
                su += wgt * uu[i]
                sv += wgt * vv[j]
        if s <= 0.0:
            s = 1.0
        out[k, 0] = su / s
        out[k, 1] = sv / s
    return out


@njit(cache=True)
def points_in_polygon_nb(pts: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Even-odd point-in-polygon test of points (N, 2) against a closed polygon (M, 2)."""
    n_pts = pts.shape[0]
    m = poly.shape[0]
    inside = np.zeros(n_pts, np.bool_)
    if m < 3:
        return inside
    for p in range(n_pts):
        x, y = pts[p, 0], pts[p, 1]
        c = False
        for i in range(m):
            j = i + 1 if i + 1 < m else 0
            x0, y0, x1, y1 = poly[i, 0], poly[i, 1], poly[j, 0], poly[j, 1]
            if (y0 > y) != (y1 > y):
                if x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
                    c = not c
        inside[p] = c
    return inside
