"""Laser contour detection -> closed contact contour (SFI Sec. 2, Figs. 2 and 6).

Six line lasers just above the floor draw a bright closed line on the sole where it meets the
floor; its centre line is the contact contour. Steps: threshold the bright laser pixels (full
resolution), reduce the mask by ``downsample`` (a pixel is set when any of its block is: thin lines
survive), close small gaps, ``cv2.findContours`` with the two-level hierarchy. A closed ring has
an outer boundary and a hole; the centre line is the hole's boundary pushed outward by half the
ring width (measured from the two boundaries' areas and perimeters). When no ring is closed (a
partial occlusion cuts the line) the convex hull of the laser pixels closes it (``closed=False``).
Frames with too many bright pixels (white frame, flooded/saturated) or a too small ring are
rejected with a reason. Polygons are in distorted image pixels; :class:`CameraModel` maps them to
the floor and :mod:`.pipeline` into the contact frame B.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np


@dataclass
class ContourConfig:
    laser_threshold: int = 200          # grey level above which a pixel is laser light
    downsample: int = 2                 # 1, 2 or 4: contour search resolution divisor
    close_kernel_px: int = 3            # closing kernel (reduced image px), 0 = none
    min_area_px: float = 1500.0         # smaller rings (full-res px^2) are no contact
    max_laser_fraction: float = 0.15    # more laser pixels than this: rejected frame
    approx_epsilon_px: float = 0.5      # polygon simplification (reduced image px)
    hull_fallback: bool = True          # close a broken ring by the convex hull

    def __post_init__(self) -> None:
        if self.downsample not in (1, 2, 4):
            raise ValueError(f"downsample must be 1, 2 or 4, got {self.downsample}")
        if not 0 < self.laser_threshold < 255:
            raise ValueError(f"laser_threshold must be in (0, 255), got {self.laser_threshold}")


@dataclass
class ContourResult:
    valid: bool
    polygon_px: np.ndarray      # (M, 2) contact contour, full-res distorted px, CCW in the image
    closed: bool                # True: a closed laser ring; False: closed by the convex hull
    reason: str                 # "ok" or why it is not valid
    laser_fraction: float

    @staticmethod
    def invalid(reason: str, laser_fraction: float = 0.0) -> ContourResult:
        return ContourResult(False, np.zeros((0, 2)), False, reason, laser_fraction)


def _offset_polygon(poly: np.ndarray, dist: float) -> np.ndarray:
    """Move each vertex of a closed polygon by ``dist`` along its outward vertex normal."""
    nxt = np.roll(poly, -1, axis=0)
    area2 = np.dot(poly[:, 0], nxt[:, 1]) - np.dot(poly[:, 1], nxt[:, 0])
    sign = 1.0 if area2 > 0 else -1.0     # orientation decides which normal points out
    e = nxt - poly                        # edge i -> i+1; the edge into vertex i is e[i-1]
    n = np.empty_like(e)
    n[:, 0] = e[:, 1] * sign
    n[:, 1] = -e[:, 0] * sign
    n /= np.maximum(np.hypot(n[:, 0], n[:, 1]), 1e-12)[:, None]
    nv = n + np.roll(n, 1, axis=0)        # unit normals of the edges out of and into each vertex
    nv /= np.maximum(np.hypot(nv[:, 0], nv[:, 1]), 1e-12)[:, None]
    out: np.ndarray = poly + dist * nv
    return out


def _ring_centre_line(mask: np.ndarray, min_area: float, eps: float
                      ) -> tuple[np.ndarray | None, Sequence[np.ndarray]]:
    """Centre line of the largest closed laser ring in ``mask`` (or None) and all contours."""
    contours, hier = cv2.findContours(mask, cv2.RETR_CCOMP, cv2.CHAIN_APPROX_NONE)
    if not contours:
        return None, ()
    hier = hier[0]
    best, best_area = -1, 0.0
    for i, c in enumerate(contours):
        if hier[i][3] >= 0:  # a hole
            a = cv2.contourArea(c)
            if a > best_area:
                best, best_area = i, a
    if best < 0 or best_area < min_area:
        return None, contours
    inner = contours[best]
    outer = contours[hier[best][3]]
    a_out = cv2.contourArea(outer)
    p_in, p_out = cv2.arcLength(inner, True), cv2.arcLength(outer, True)
    half = (a_out - best_area) / max(p_in + p_out, 1e-9)
    poly = cv2.approxPolyDP(inner, eps, True).reshape(-1, 2).astype(float)
    if len(poly) < 3:
        return None, contours
    return _offset_polygon(poly, half), contours


def detect_contour(img: np.ndarray, cfg: ContourConfig,
                   roi: tuple[int, int, int, int] | None = None) -> ContourResult:
    """Contact contour of one mono8 frame. ``roi`` = (u0, v0, u1, v1) limits the search."""
    u0, v0 = 0, 0
    if roi is not None:
        u0, v0, u1, v1 = roi
        img = img[v0:v1, u0:u1]
    if img.size == 0:
        return ContourResult.invalid("empty region")
    _, mask = cv2.threshold(img, cfg.laser_threshold, 255, cv2.THRESH_BINARY)
    n_on = cv2.countNonZero(mask)
    frac = n_on / float(mask.size)
    if frac > cfg.max_laser_fraction:
        return ContourResult.invalid(f"too many bright pixels ({frac:.1%}): white or flooded frame",
                                     frac)
    if n_on == 0:
        return ContourResult.invalid("no laser line (no contact)", frac)
    ds = cfg.downsample
    if ds > 1:
        h, w = mask.shape
        small = cv2.resize(mask[: h - h % ds, : w - w % ds], (w // ds, h // ds),
                           interpolation=cv2.INTER_AREA)
        mask = cv2.threshold(small, 0, 255, cv2.THRESH_BINARY)[1]
    if cfg.close_kernel_px > 1:
        k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (cfg.close_kernel_px,) * 2)
        mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, k)
    min_area = cfg.min_area_px / (ds * ds)
    poly, contours = _ring_centre_line(mask, min_area, cfg.approx_epsilon_px)
    closed = poly is not None
    if not closed:
        if not cfg.hull_fallback:
            return ContourResult.invalid("laser ring not closed", frac)
        big = [c for c in contours if cv2.arcLength(c, False) * ds >= 20.0]
        if not big:
            return ContourResult.invalid("no laser line (no contact)", frac)
        hull = cv2.convexHull(np.vstack(big))
        if cv2.contourArea(hull) < min_area:
            return ContourResult.invalid("laser line too short for a contact contour", frac)
        # bridge the gaps with the hull's chords; concave stretches of the line keep their shape
        cv2.polylines(mask, [hull], True, 255, 2)
        poly, _ = _ring_centre_line(mask, min_area, cfg.approx_epsilon_px)
        if poly is None:
            return ContourResult.invalid("laser ring not closed", frac)
    # reduced-pixel centres -> full-resolution pixel coordinates
    poly = np.asarray(poly) * ds + 0.5 * (ds - 1) + np.array([u0, v0], float)
    if len(poly) < 3 or not np.all(np.isfinite(poly)):
        return ContourResult.invalid("degenerate laser ring", frac)
    a2 = np.dot(poly[:, 0], np.roll(poly[:, 1], -1)) - np.dot(poly[:, 1], np.roll(poly[:, 0], -1))
    if a2 < 0:
        poly = poly[::-1].copy()
    return ContourResult(True, poly, bool(closed), "ok" if closed else "closed by convex hull", frac)


def polygon_iou(a: np.ndarray, b: np.ndarray, supersample: int = 4) -> float:
    """Intersection over union of two pixel polygons, rasterised at 1/``supersample`` px."""
    a = np.asarray(a, float).reshape(-1, 2)
    b = np.asarray(b, float).reshape(-1, 2)
    if len(a) < 3 or len(b) < 3:
        return 1.0 if len(a) < 3 and len(b) < 3 else 0.0
    lo = np.floor(np.minimum(a.min(0), b.min(0))) - 2
    hi = np.ceil(np.maximum(a.max(0), b.max(0))) + 2
    size = ((hi - lo) * supersample).astype(int) + 1
    ma = np.zeros((size[1], size[0]), np.uint8)
    mb = np.zeros_like(ma)
    cv2.fillPoly(ma, [np.round((a - lo) * supersample).astype(np.int32)], 1)
    cv2.fillPoly(mb, [np.round((b - lo) * supersample).astype(np.int32)], 1)
    inter = np.count_nonzero(ma & mb)
    union = np.count_nonzero(ma | mb)
    return inter / union if union else 0.0
