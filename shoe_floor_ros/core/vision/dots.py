"""Dots and landmarks: sub-pixel centroids, registration, identification, deformation, stick/slip.

SFI Sec. 2 (Figs. 2(d), 10, 11): 3 mm black dots measure the sole's deformation and slip,
25 black 6 mm landmarks localise them. Per frame:

1. **Blobs**: dark pixels (``dot_threshold``, by default set per frame between the ink and the
   sole grey levels: :func:`auto_dot_threshold`) -> outer contours (``cv2.findContours``) and their
   polygon moments, vectorised over all contours (on sparse ink several times cheaper than
   ``connectedComponentsWithStats``); blobs are kept by area (dot or landmark size from the
   layout and the scale), roundness and aspect, away from the border.
2. **Sub-pixel centroids** (``subpixel``): ``"binary"`` = the blob outline's centroid; ``"weighted"``
   (default) = intensity-weighted centroid in a circular window, weight = local background (window
   border median) - grey level, minus a small floor (numba, :mod:`.vision_numba`; the NumPy
   reference vectorised over all blobs: ``use_numba = False``); ``"moments"`` =
   ``cv2.moments`` of the inverted patch per blob (reference, slower).
3. **Registration**: landmark centres on the floor are matched to the layout's landmarks. With a
   prior pose (last frame) by nearest neighbours; otherwise by pair-distance hypotheses (the
   pattern is not symmetric, so two landmarks and their distance select a few candidate pairs),
   scored by inliers. Correspondences -> ``cv2.estimateAffinePartial2D`` (RANSAC) to reject
   outliers, then a rigid least-squares (Kabsch) fit = the sole pose in the floor frame.
4. **Identification**: layout dots are predicted on the floor by the pose, plus each dot's last
   deformation (so large but slowly growing deformations stay tracked); detections are assigned
   by mutual nearest neighbours (``scipy.spatial.cKDTree``) within a gate of a fraction of the
   dot pitch. Unmatched predicted dots in view are lost.
5. **Deformation** = current - reference, reference = the layout position moved rigidly with the
   sole (rigid motion removed), in the floor frame. **Stick/slip** per dot in contact: its speed
   relative to the floor (same dot, previous frame) above ``slip_speed_threshold_m_s`` = slip.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np
from scipy.spatial import cKDTree

from shoe_floor_ros.core.vision.sole_layout import SoleLayout, transform_points
from shoe_floor_ros.core.vision.vision_numba import (
    blob_keep_nb,
    match_points_nb,
    polygon_stats_nb,
    subsampled_histogram_nb,
    weighted_centroids_nb,
)

SUBPIXEL_METHODS = ("binary", "weighted", "moments")


@dataclass
class DotConfig:
    dot_threshold: int = 0              # grey level below which a pixel is ink; 0 = automatic
    dot_threshold_fraction: float = 0.5   # automatic: ink + this x (sole - ink): half depth
    laser_level: int = 200              # brighter pixels (laser) are ignored by the automatic level
    mask_blur_px: int = 3               # box filter before the ink threshold (0/1 = none)
    subpixel: str = "weighted"          # binary | weighted | moments
    min_area_fraction: float = 0.35     # of the nominal dot area
    max_area_fraction: float = 2.0      # of the nominal landmark area
    landmark_gate_m: float = 4.0e-3     # landmark match distance (tracking and hypotheses)
    pair_tolerance_m: float = 1.5e-3    # pair-distance tolerance for hypotheses
    max_hypothesis_pairs: int = 30      # detected pairs tried in the global search
    min_landmarks: int = 3              # fewer matched landmarks: no pose
    dot_gate_fraction: float = 0.4      # identification gate = this x dot pitch
    slip_speed_threshold_m_s: float = 5.0e-3
    max_frame_gap_s: float = 0.05       # older previous frame: no slip decision
    use_numba: bool = True              # False: the NumPy references of the per-blob/dot loops

    def __post_init__(self) -> None:
        if self.subpixel not in SUBPIXEL_METHODS:
            raise ValueError(f"subpixel must be one of {SUBPIXEL_METHODS}, got {self.subpixel!r}")


@dataclass
class Blobs:
    """Detected dark blobs, distorted image px."""

    centres_px: np.ndarray   # (K, 2)
    area_px: np.ndarray      # (K,)
    is_landmark: np.ndarray  # (K,) bool


def detect_blobs(img: np.ndarray, cfg: DotConfig, dot_radius_px: float, landmark_radius_px: float,
                 roi: tuple[int, int, int, int] | None = None) -> Blobs:
    """Dark blobs of dot or landmark size with sub-pixel centres (see module docstring)."""
    u0, v0 = 0, 0
    full = img
    if roi is not None:
        u0, v0, u1, v1 = roi
        img = img[v0:v1, u0:u1]
    if img.size == 0:
        return Blobs(np.zeros((0, 2)), np.zeros(0), np.zeros(0, bool))
    thr = cfg.dot_threshold if cfg.dot_threshold > 0 else auto_dot_threshold(img, cfg)
    # a small box filter before thresholding keeps sensor noise from breaking the background
    # into thousands of specks (each a contour); centroids are refined on the raw image
    src = cv2.blur(img, (cfg.mask_blur_px,) * 2) if cfg.mask_blur_px > 1 else img
    _, mask = cv2.threshold(src, thr, 255, cv2.THRESH_BINARY_INV)
    # outer contours + their moments: much cheaper than labelling with statistics on sparse ink
    # CCOMP, outer boundaries only: a dot inside a hole of a large dark region (frame border,
    # vignetting) stays a top-level blob, unlike with RETR_EXTERNAL
    contours, hier = cv2.findContours(mask, cv2.RETR_CCOMP, cv2.CHAIN_APPROX_SIMPLE)
    outer = hier[0][:, 3] < 0 if contours else np.zeros(0, bool)
    if not outer.any():
        return Blobs(np.zeros((0, 2)), np.zeros(0), np.zeros(0, bool))
    a_dot = np.pi * max(dot_radius_px - 0.5, 0.5) ** 2
    a_lm = np.pi * max(landmark_radius_px - 0.5, 0.5) ** 2
    area_lo, area_hi = cfg.min_area_fraction * a_dot, cfg.max_area_fraction * a_lm
    hh, ww = img.shape
    if cfg.use_numba:    # every contour's stats and the filter in one pass each
        lens = np.fromiter(map(len, contours), dtype=np.int64, count=len(contours))
        area, cents, ext = polygon_stats_nb(np.concatenate(contours).reshape(-1, 2), lens)
        ok = blob_keep_nb(area, cents, ext, hier[0][:, 3], area_lo, area_hi, ww, hh)
    else:
        area, cents, ext = _polygon_stats([c for c, o in zip(contours, outer) if o])
        r_eq = np.sqrt(np.maximum(area, 0) / np.pi) + 1.5
        with np.errstate(divide="ignore", invalid="ignore"):
            # ~1 for a disc (ellipse in the bounding box), larger for ragged or elongated blobs
            fill = (0.25 * np.pi * ext[:, 0] * ext[:, 1]) / area
            aspect = (np.maximum(ext[:, 0], ext[:, 1])
                      / np.maximum(np.minimum(ext[:, 0], ext[:, 1]), 1e-9))
        ok = ((area >= area_lo) & (area <= area_hi) & (fill < 1.5) & (aspect < 1.6)
              & (cents[:, 0] > r_eq) & (cents[:, 1] > r_eq)
              & (cents[:, 0] < ww - 1 - r_eq) & (cents[:, 1] < hh - 1 - r_eq))
    area, cents = area[ok], cents[ok] + np.array([u0, v0], float)
    is_lm = area > np.pi * (0.5 * (dot_radius_px + landmark_radius_px) - 0.5) ** 2
    if cfg.subpixel != "binary" and len(cents):
        out = cents.copy()
        if cfg.subpixel == "moments":
            fn = _moment_centroids
        else:
            fn = weighted_centroids_nb if cfg.use_numba else _weighted_centroids
        for sel, r in ((~is_lm, dot_radius_px), (is_lm, landmark_radius_px)):
            if sel.any():
                out[sel] = fn(full, cents[sel], r)
        cents = out
    return Blobs(cents, area, is_lm)


def auto_dot_threshold(img: np.ndarray, cfg: DotConfig) -> int:
    """Ink threshold from the grey-level histogram of a 4x subsample (below the laser level):
    ink = 0.5th percentile, sole = 97th percentile, threshold in between (blur and uneven
    lighting shrink the darkest core of a 3 mm dot, so a fixed level loses dots)."""
    hist: np.ndarray
    if cfg.use_numba:    # the same counts as float32, as calcHist gives them
        hist = subsampled_histogram_nb(img, 4).astype(np.float32)[: cfg.laser_level]
    else:
        sub = np.ascontiguousarray(img[::4, ::4])
        hist = cv2.calcHist([sub], [0], None, [256], [0, 256]).ravel()[: cfg.laser_level]
    cum = np.cumsum(hist)
    if cum[-1] <= 0:
        return 1
    ink = int(np.searchsorted(cum, 0.005 * cum[-1]))
    sole = int(np.searchsorted(cum, 0.97 * cum[-1]))
    return int(np.clip(ink + cfg.dot_threshold_fraction * (sole - ink), ink + 5, 250))


def _polygon_stats(contours: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Area, centroid and bounding extent of every contour polygon, vectorised over all of them
    (shoelace sums with ``np.add.reduceat``; the same figures as ``cv2.moments`` of a contour)."""
    lens = np.fromiter((len(c) for c in contours), dtype=np.int64, count=len(contours))
    pts = np.concatenate(contours).reshape(-1, 2).astype(np.float64)
    starts = np.concatenate([[0], np.cumsum(lens)[:-1]])
    nxt = np.arange(len(pts)) + 1
    ends = starts + lens
    nxt[ends - 1] = starts                      # close each polygon
    x0, y0 = pts[:, 0], pts[:, 1]
    x1, y1 = x0[nxt], y0[nxt]
    cross = x0 * y1 - x1 * y0
    a2 = np.add.reduceat(cross, starts)
    cx = np.add.reduceat((x0 + x1) * cross, starts)
    cy = np.add.reduceat((y0 + y1) * cross, starts)
    area = 0.5 * np.abs(a2)
    with np.errstate(divide="ignore", invalid="ignore"):
        cents = np.column_stack([cx / (3 * a2), cy / (3 * a2)])
    ext = np.column_stack([np.maximum.reduceat(x0, starts) - np.minimum.reduceat(x0, starts),
                           np.maximum.reduceat(y0, starts) - np.minimum.reduceat(y0, starts)])
    cents[~np.isfinite(cents)] = -1.0           # degenerate (zero-area) contours: dropped
    return area, cents, ext


def _patches(img: np.ndarray, centres: np.ndarray, half: int) -> tuple[np.ndarray, np.ndarray,
                                                                       np.ndarray]:
    """(K, P, P) float patches around rounded centres (edge-clamped) and their u, v grids."""
    h, w = img.shape
    off = np.arange(-half, half + 1)
    cu = np.round(centres[:, 0]).astype(np.int64)
    cv = np.round(centres[:, 1]).astype(np.int64)
    uu = np.clip(cu[:, None] + off[None, :], 0, w - 1)
    vv = np.clip(cv[:, None] + off[None, :], 0, h - 1)
    flat = (vv * w)[:, :, None] + uu[:, None, :]
    p = np.take(img.reshape(-1), flat).astype(np.float32)
    return p, uu.astype(np.float32), vv.astype(np.float32)


def _weighted_centroids(img: np.ndarray, centres: np.ndarray, radius_px: float) -> np.ndarray:
    half = int(np.ceil(radius_px + 3))
    p, uu, vv = _patches(img, centres, half)
    border = np.concatenate([p[:, 0, :], p[:, -1, :], p[:, 1:-1, 0], p[:, 1:-1, -1]], axis=1)
    bg = np.median(border, axis=1)
    depth = np.maximum(bg - p.min(axis=(1, 2)), 1.0)
    wgt = np.clip(bg[:, None, None] - p - 0.1 * depth[:, None, None], 0.0, None)
    # circular window around the rough centre keeps neighbours and corners out
    du = uu[:, None, :] - centres[:, 0, None, None]
    dv = vv[:, :, None] - centres[:, 1, None, None]
    wgt *= (du * du + dv * dv) <= (radius_px + 2.0) ** 2
    s = wgt.sum(axis=(1, 2))
    has = s > 0
    s = np.where(has, s, 1.0)
    cu = (wgt * uu[:, None, :]).sum(axis=(1, 2)) / s
    cv = (wgt * vv[:, :, None]).sum(axis=(1, 2)) / s
    # nothing darker than the floor: the rough centre, not (0, 0)
    return np.where(has[:, None], np.column_stack([cu, cv]), centres)


def _moment_centroids(img: np.ndarray, centres: np.ndarray, radius_px: float) -> np.ndarray:
    half = int(np.ceil(radius_px + 3))
    out = centres.copy()
    h, w = img.shape
    for i, (u, v) in enumerate(centres):
        iu, iv = round(u), round(v)
        if iu - half < 0 or iv - half < 0 or iu + half >= w or iv + half >= h:
            continue
        patch = img[iv - half:iv + half + 1, iu - half:iu + half + 1]
        # saturating: background -> 0
        inv = cv2.subtract(np.full_like(patch, int(np.median(patch[0]))), patch)
        m = cv2.moments(inv)
        if m["m00"] > 0:
            out[i] = (iu - half + m["m10"] / m["m00"], iv - half + m["m01"] / m["m00"])
    return out


# ----------------------------------------------------------------------------- registration
Pose = tuple[float, float, float]


def rigid_fit(src: np.ndarray, dst: np.ndarray) -> Pose:
    """Least-squares rigid 2-D transform (Kabsch) with dst ~ R src + t, as (tx, ty, theta)."""
    ms, md = src.mean(0), dst.mean(0)
    a, b = src - ms, dst - md
    sxx = float(np.sum(a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1]))
    sxy = float(np.sum(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]))
    th = float(np.arctan2(sxy, sxx))
    c, s = np.cos(th), np.sin(th)
    t = md - np.array([c * ms[0] - s * ms[1], s * ms[0] + c * ms[1]])
    return (float(t[0]), float(t[1]), th)


@dataclass
class Registration:
    pose: Pose | None
    layout_index: np.ndarray    # (L,) matched layout landmark index
    detected_index: np.ndarray  # (L,) matched detection index
    rms_m: float

    @property
    def n_matched(self) -> int:
        return len(self.layout_index)


#: equidistant points :func:`_nearest` resolves exactly (a lattice's 4; more at one distance,
#: e.g. duplicated detections, can pick another index than the numba kernel's lowest)
TIE_CANDIDATES = 4


def _sq_dist(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Squared distances of paired rows, in :func:`.vision_numba.match_points_nb`'s arithmetic
    (dx * dx + dy * dy), so its comparisons and ties are the same."""
    d: np.ndarray = b - a
    out: np.ndarray = d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]
    return out


def _nearest(tree: cKDTree, pts: np.ndarray, upper: float = np.inf
             ) -> tuple[np.ndarray, np.ndarray]:
    """Nearest tree point of each of ``pts`` closer than ``upper``: (squared distance, index;
    inf and ``tree.n`` where none). Exact ties (the same squared distance) go to the lower index,
    as in :func:`.vision_numba.match_points_nb`."""
    if tree.n == 0:
        return np.full(len(pts), np.inf), np.zeros(len(pts), int)
    k = min(TIE_CANDIDATES, tree.n)
    d, j = tree.query(pts, k=k, distance_upper_bound=upper)
    d, j = d.reshape(len(pts), k), j.reshape(len(pts), k)
    found = j < tree.n
    data = np.vstack([tree.data, np.zeros((1, 2))])     # row tree.n: no neighbour
    e = np.where(found, _sq_dist(pts[:, None, :], data[j]), np.inf)
    best = e.min(axis=1)
    j_best = np.where(found & (e == best[:, None]), j, tree.n).min(axis=1)
    return best, j_best


def _match(pred: np.ndarray, tree: cKDTree, gate: float) -> tuple[np.ndarray, np.ndarray]:
    """Mutual nearest neighbours between predicted points and a tree of detections (exact ties:
    the lower index, as :func:`.vision_numba.match_points_nb`)."""
    e, j = _nearest(tree, pred, gate)
    ok = np.isfinite(e)
    i = np.flatnonzero(ok)
    j = j[ok]
    if len(i) == 0:
        return i, j
    # unique detections: keep the closest prediction for each detection (ties: the lower one)
    order = np.argsort(e[ok], kind="stable")
    _, first = np.unique(j[order], return_index=True)
    keep = order[first]
    return i[keep], j[keep]


def _refine(layout_lm: np.ndarray, det: np.ndarray, li: np.ndarray, di: np.ndarray,
            cfg: DotConfig) -> Registration:
    if len(li) < cfg.min_landmarks:
        return Registration(None, li, di, float("inf"))
    src, dst = layout_lm[li], det[di]
    pose = rigid_fit(src, dst)
    res = np.hypot(*(transform_points(src, pose) - dst).T)
    if np.max(res) < 0.5 * cfg.landmark_gate_m:   # consistent already: no outlier search needed
        return Registration(pose, li, di, float(np.sqrt(np.mean(res * res))))
    if len(li) >= 3:
        m, inl = cv2.estimateAffinePartial2D(src.reshape(-1, 1, 2), dst.reshape(-1, 1, 2),
                                             method=cv2.RANSAC,
                                             ransacReprojThreshold=cfg.landmark_gate_m / 2)
        if m is not None and inl is not None:
            keep = inl.ravel().astype(bool)
            if keep.sum() >= cfg.min_landmarks:
                li, di, src, dst = li[keep], di[keep], src[keep], dst[keep]
    pose = rigid_fit(src, dst)
    res = transform_points(src, pose) - dst
    rms = float(np.sqrt(np.mean(np.sum(res * res, axis=1))))
    return Registration(pose, li, di, rms)


class _Matcher:
    """:func:`_match` against fixed detections: the numba window search (``use_numba``) or a
    k-d tree (the NumPy reference, built on first use)."""

    def __init__(self, det: np.ndarray, use_numba: bool) -> None:
        self.det, self.use_numba = det, use_numba
        self._tree: cKDTree | None = None

    @property
    def tree(self) -> cKDTree:
        if self._tree is None:
            self._tree = cKDTree(self.det)
        return self._tree

    def __call__(self, pred: np.ndarray, gate: float) -> tuple[np.ndarray, np.ndarray]:
        if self.use_numba:
            li, di = match_points_nb(np.ascontiguousarray(pred, np.float64), self.det, gate, False)
            return li, di
        return _match(pred, self.tree, gate)


def register_landmarks(det_m: np.ndarray, layout: SoleLayout, cfg: DotConfig,
                       prior: Pose | None = None) -> Registration:
    """Sole pose from detected landmark centres on the floor [m] (see module docstring)."""
    lm = layout.landmarks_m
    empty = Registration(None, np.zeros(0, int), np.zeros(0, int), float("inf"))
    if len(det_m) < cfg.min_landmarks:
        return empty
    det_m = np.ascontiguousarray(det_m, np.float64)
    match = _Matcher(det_m, cfg.use_numba)
    if prior is not None:
        li, di = match(transform_points(lm, prior), cfg.landmark_gate_m)
        if len(li) >= max(cfg.min_landmarks, int(0.6 * len(det_m))):
            reg = _refine(lm, det_m, li, di, cfg)
            if reg.pose is not None:
                return _rematch(lm, det_m, match, reg, cfg)
    # global search over pair-distance hypotheses
    dl = np.hypot(lm[:, None, 0] - lm[None, :, 0], lm[:, None, 1] - lm[None, :, 1])
    iu = np.triu_indices(len(lm), 1)
    pair_d = dl[iu]
    k = len(det_m)
    dd = np.hypot(det_m[:, None, 0] - det_m[None, :, 0], det_m[:, None, 1] - det_m[None, :, 1])
    a_idx, b_idx = np.triu_indices(k, 1)
    # prefer well separated pairs (better conditioned), deterministic order
    order = np.argsort(-dd[a_idx, b_idx])
    step = max(1, len(order) // cfg.max_hypothesis_pairs)
    best: tuple[int, np.ndarray, np.ndarray] = (0, np.zeros(0, int), np.zeros(0, int))
    target = max(cfg.min_landmarks, int(0.8 * k))
    for t in order[::step][: cfg.max_hypothesis_pairs]:
        a, b = a_idx[t], b_idx[t]
        cand = np.flatnonzero(np.abs(pair_d - dd[a, b]) < cfg.pair_tolerance_m)
        for c in cand:
            i, j = iu[0][c], iu[1][c]
            for p, q in ((i, j), (j, i)):
                pose = rigid_fit(lm[[p, q]], det_m[[a, b]])
                li, di = match(transform_points(lm, pose), cfg.landmark_gate_m)
                if len(li) > best[0]:
                    best = (len(li), li, di)
        if best[0] >= target:
            break
    reg = _refine(lm, det_m, best[1], best[2], cfg)
    return _rematch(lm, det_m, match, reg, cfg) if reg.pose is not None else reg


def _rematch(lm: np.ndarray, det_m: np.ndarray, match: _Matcher, reg: Registration,
             cfg: DotConfig) -> Registration:
    """Match every landmark again with the refined pose (a large motion since the prior frame
    leaves the far landmarks outside the gate at first) and refit if more are matched."""
    assert reg.pose is not None
    li, di = match(transform_points(lm, reg.pose), cfg.landmark_gate_m / 2)
    if len(li) > reg.n_matched:
        again = _refine(lm, det_m, li, di, cfg)
        if again.pose is not None:
            return again
    return reg


def identify_dots(det_m: np.ndarray, pred_m: np.ndarray, gate_m: float, use_numba: bool = False
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Assign detections to predicted layout dots (mutual nearest neighbours within the gate;
    ``use_numba``: :func:`.vision_numba.match_points_nb`, else k-d trees).

    Returns (layout dot index, detection index) arrays of equal length.
    """
    if len(det_m) == 0 or len(pred_m) == 0:
        return np.zeros(0, int), np.zeros(0, int)
    if use_numba:
        li, di = match_points_nb(np.ascontiguousarray(pred_m, np.float64),
                                 np.ascontiguousarray(det_m, np.float64), gate_m, True)
        return li, di
    li, di = _match(pred_m, cKDTree(det_m), gate_m)
    if len(li) == 0:
        return li, di
    # mutual: the detection's nearest prediction must be that dot
    _, back = _nearest(cKDTree(pred_m), det_m[di])
    mutual = back == li
    return li[mutual], di[mutual]
