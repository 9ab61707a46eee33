"""numba twins of the per-blob and per-dot loops of the vision pipeline (SFI Sec. 2).

:func:`weighted_centroids_nb` is :func:`.dots._weighted_centroids` (intensity-weighted centroid in
a circular window around each rough centre, weight = window-border median - grey level - 0.1 x the
blob's depth, edge-clamped patches) one blob at a time in float64 instead of (K, P, P) float32
arrays; :func:`points_in_polygon_nb` is :func:`.sole_layout.points_in_polygon` (even-odd rule)
one point at a time; :func:`polygon_stats_nb` is :func:`.dots._polygon_stats` (shoelace area,
centroid and bounding extent of every blob contour) and :func:`subsampled_histogram_nb` the
grey-level histogram of :func:`.dots.auto_dot_threshold` (``cv2.calcHist`` of a strided copy) in
one pass without the copy. The NumPy / OpenCV functions stay the reference;
``test/test_vision_numba.py`` checks agreement. All are compiled ``nogil`` so a threaded
pipeline can run them beside other stages.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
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


@njit(cache=True, nogil=True)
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
        # the border's grey levels (uint8): counted over their range only
        b_lo, b_hi = 255, 0
        for i in range(n):
            for g in (img[vv[0], uu[i]], img[vv[n - 1], uu[i]]):
                b_lo, b_hi = min(b_lo, g), max(b_hi, g)
        for j in range(1, n - 1):
            for g in (img[vv[j], uu[0]], img[vv[j], uu[n - 1]]):
                b_lo, b_hi = min(b_lo, g), max(b_hi, g)
        hist[b_lo:b_hi + 1] = 0
        for i in range(n):
            hist[img[vv[0], uu[i]]] += 1
            hist[img[vv[n - 1], uu[i]]] += 1
        for j in range(1, n - 1):
            hist[img[vv[j], uu[0]]] += 1
            hist[img[vv[j], uu[n - 1]]] += 1
        bg = b_lo + _median_of_counts(hist[b_lo:b_hi + 1], nb)
        # darkest pixel: the clamped patch repeats edge pixels, so its minimum is the in-image
        # rectangle's (contiguous rows)
        lo = 255
        for v in range(vv[0], vv[n - 1] + 1):
            row = img[v, uu[0]:uu[n - 1] + 1]
            for i in range(row.size):
                lo = min(lo, row[i])
        floor = 0.1 * max(bg - lo, 1.0)
        # only pixels darker than bg - floor get weight (a margin keeps the rounding of the
        # level from skipping one that the exact test below would keep)
        level = bg - floor + 1e-6
        s = su = sv = 0.0
        for j in range(n):
            dv = vv[j] - centres[k, 1]
            rem = r2 - dv * dv
            if rem < 0.0:                       # the whole row is outside the circle
                continue
            row = img[vv[j]]
            for i in range(n):
                g = row[uu[i]]
                if g > level:
                    continue
                du = uu[i] - centres[k, 0]
                if du * du + dv * dv > r2:
                    continue
                wgt = bg - g - floor
                if wgt <= 0.0:
                    continue
                s += wgt
                su += wgt * uu[i]
                sv += wgt * vv[j]
        if s <= 0.0:                            # nothing darker than the floor: keep the
            out[k, 0] = centres[k, 0]           # rough centre, not (0, 0)
            out[k, 1] = centres[k, 1]
            continue
        out[k, 0] = su / s
        out[k, 1] = sv / s
    return out


@njit(cache=True, nogil=True)
def polygon_stats_nb(pts: np.ndarray, lens: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                                    np.ndarray]:
    """Area (K,), centroid (K, 2) and bounding extent (K, 2) of K closed polygons whose integer
    vertices are ``pts`` (sum(lens), 2), ``lens[k]`` consecutive rows each (shoelace sums; a
    zero-area polygon gets the centroid (-1, -1))."""
    k_n = lens.shape[0]
    area = np.empty(k_n)
    cents = np.empty((k_n, 2))
    ext = np.empty((k_n, 2))
    p = 0
    for k in range(k_n):
        m = lens[k]
        a2 = cx = cy = 0.0
        xmin = xmax = float(pts[p, 0])
        ymin = ymax = float(pts[p, 1])
        for q in range(m):
            r = p + q + 1 if q + 1 < m else p
            x0, y0 = float(pts[p + q, 0]), float(pts[p + q, 1])
            x1, y1 = float(pts[r, 0]), float(pts[r, 1])
            cross = x0 * y1 - x1 * y0
            a2 += cross
            cx += (x0 + x1) * cross
            cy += (y0 + y1) * cross
            xmin, xmax = min(xmin, x0), max(xmax, x0)
            ymin, ymax = min(ymin, y0), max(ymax, y0)
        area[k] = 0.5 * abs(a2)
        if a2 != 0.0:
            cents[k, 0] = cx / (3 * a2)
            cents[k, 1] = cy / (3 * a2)
        else:
            cents[k, 0] = cents[k, 1] = -1.0
        ext[k, 0] = xmax - xmin
        ext[k, 1] = ymax - ymin
        p += m
    return area, cents, ext


@njit(cache=True, nogil=True)
def subsampled_histogram_nb(img: np.ndarray, step: int) -> np.ndarray:
    """(256,) counts of the grey levels of ``img[::step, ::step]`` (uint8, any strides)."""
    part = np.zeros((4, 256), np.int64)     # 4 interleaved counts: runs of one grey level
    h, w = img.shape                         # do not wait on the same counter
    for v in range(0, h, step):
        row = img[v]
        for u in range(0, w, step):
            part[u & 3, row[u]] += 1
    hist: np.ndarray = part[0] + part[1] + part[2] + part[3]
    return hist


@njit(cache=True, nogil=True)
def points_in_polygon_nb(pts: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Even-odd point-in-polygon test of points (N, 2) against a closed polygon (M, 2)."""
    n_pts = pts.shape[0]
    m = poly.shape[0]
    inside = np.zeros(n_pts, np.bool_)
    if m < 3:
        return inside
    x_lo, x_hi = poly[:, 0].min(), poly[:, 0].max()
    y_lo, y_hi = poly[:, 1].min(), poly[:, 1].max()
    for p in range(n_pts):
        x, y = pts[p, 0], pts[p, 1]
        if not (x_lo <= x <= x_hi and y_lo <= y <= y_hi):   # outside the bounding box: out
            continue
        c = False
        for i in range(m):
            j = i + 1 if i + 1 < m else 0
            x0, y0, x1, y1 = poly[i, 0], poly[i, 1], poly[j, 0], poly[j, 1]
            if (y0 > y) != (y1 > y):
                if x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
                    c = not c
        inside[p] = c
    return inside


@njit(cache=True, nogil=True)
def match_points_nb(pred: np.ndarray, det: np.ndarray, gate: float, mutual: bool
                    ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`.dots._match` (and, ``mutual``, :func:`.dots.identify_dots`) without k-d trees:
    each prediction (N, 2) takes its nearest detection (M, 2) closer than ``gate``, each detection
    keeps its closest prediction; ``mutual``: and only if no other prediction is closer to it.
    Exact ties (the same squared distance) go to the lower index at every step.
    Candidates come from a window of detections and predictions sorted by x. Returns (prediction
    index, detection index), ordered by detection index."""
    n, m = pred.shape[0], det.shape[0]
    best_d2 = np.full(m, np.inf)
    best_i = np.full(m, -1, np.int64)
    if n == 0 or m == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    g2 = gate * gate
    order = np.argsort(det[:, 0])
    xs = det[order, 0]
    for i in range(n):
        px, py = pred[i, 0], pred[i, 1]
        q = np.searchsorted(xs, px - gate * 1.000001)
        jb = -1
        db = g2
        while q < m and xs[q] <= px + gate * 1.000001:
            j = order[q]
            dx, dy = det[j, 0] - px, det[j, 1] - py
            d2 = dx * dx + dy * dy
            if d2 < db or (d2 == db and jb >= 0 and j < jb):    # exact ties: lower index
                db, jb = d2, j
            q += 1
        if jb >= 0 and db < best_d2[jb]:
            best_d2[jb] = db
            best_i[jb] = i
    if mutual:
        porder = np.argsort(pred[:, 0])
        pxs = pred[porder, 0]
        for j in range(m):
            if best_i[j] < 0:
                continue
            r = math.sqrt(best_d2[j]) * 1.000001
            x, y = det[j, 0], det[j, 1]
            q = np.searchsorted(pxs, x - r)
            while q < n and pxs[q] <= x + r:
                i = porder[q]
                dx, dy = pred[i, 0] - x, pred[i, 1] - y
                d2 = dx * dx + dy * dy
                # its nearest prediction (exact ties: the lower index) must be its match
                if i != best_i[j] and (d2 < best_d2[j] or (d2 == best_d2[j] and i < best_i[j])):
                    best_i[j] = -1
                    break
                q += 1
    k = 0
    for j in range(m):
        if best_i[j] >= 0:
            k += 1
    li = np.empty(k, np.int64)
    di = np.empty(k, np.int64)
    k = 0
    for j in range(m):
        if best_i[j] >= 0:
            li[k] = best_i[j]
            di[k] = j
            k += 1
    return li, di


@njit(cache=True, nogil=True)
def project_floor_points_nb(xy: np.ndarray, floor_distance: float, fx: float, fy: float,
                            cx: float, cy: float, k: np.ndarray) -> np.ndarray:
    """``cv2.projectPoints`` of floor points (N, 2) [m] at depth ``floor_distance`` with zero
    rotation and translation: OpenCV's distortion (``k`` = 14 coefficients, zero-padded; no
    tilt) in its order of operations, so the pixels are the same to the bit
    (``test/test_vision_numba.py``)."""
    out = np.empty((xy.shape[0], 2))
    for p in range(xy.shape[0]):
        x = xy[p, 0] / floor_distance
        y = xy[p, 1] / floor_distance
        r2 = x * x + y * y
        r4 = r2 * r2
        r6 = r4 * r2
        a1 = 2 * x * y
        a2 = r2 + 2 * x * x
        a3 = r2 + 2 * y * y
        cdist = 1 + k[0] * r2 + k[1] * r4 + k[4] * r6
        icdist2 = 1.0 / (1 + k[5] * r2 + k[6] * r4 + k[7] * r6)
        xd = x * cdist * icdist2 + k[2] * a1 + k[3] * a2 + k[8] * r2 + k[9] * r4
        yd = y * cdist * icdist2 + k[2] * a3 + k[3] * a1 + k[10] * r2 + k[11] * r4
        out[p, 0] = xd * fx + cx
        out[p, 1] = yd * fy + cy
    return out


@njit(cache=True, nogil=True)
def blob_keep_nb(area: np.ndarray, cents: np.ndarray, ext: np.ndarray, parent: np.ndarray,
                 area_lo: float, area_hi: float, width: int, height: int) -> np.ndarray:
    """The blob filter of :func:`.dots.detect_blobs` (its NumPy expressions, per contour): an
    outer contour (``parent < 0``) of dot-to-landmark area, disc-like fill and aspect, its
    equivalent disc inside the ``width`` x ``height`` image."""
    keep = np.zeros(area.shape[0], np.bool_)
    for k in range(area.shape[0]):
        a = area[k]
        if parent[k] >= 0 or not (a >= area_lo and a <= area_hi) or a <= 0.0:
            continue
        fill = (0.25 * np.pi * ext[k, 0] * ext[k, 1]) / a
        aspect = max(ext[k, 0], ext[k, 1]) / max(min(ext[k, 0], ext[k, 1]), 1e-9)
        r_eq = np.sqrt(max(a, 0.0) / np.pi) + 1.5
        u, v = cents[k, 0], cents[k, 1]
        keep[k] = (fill < 1.5 and aspect < 1.6 and u > r_eq and v > r_eq
                   and u < width - 1 - r_eq and v < height - 1 - r_eq)
    return keep
