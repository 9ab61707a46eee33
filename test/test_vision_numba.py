"""numba loops of the vision pipeline against their NumPy / OpenCV references: weighted centroids,
the even-odd point-in-polygon test, the blob contours' polygon stats, the ink threshold's
histogram, the nearest-neighbour matching of landmarks and dots, and the whole pipeline with
``use_numba`` on and off; the kernels are compiled ``nogil`` and cached."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
from scipy.spatial import cKDTree

from shoe_floor_ros.core.vision import vision_numba
from shoe_floor_ros.core.vision.camera_model import CameraModel
from shoe_floor_ros.core.vision.dots import (
    DotConfig,
    _match,
    _polygon_stats,
    _weighted_centroids,
    auto_dot_threshold,
    detect_blobs,
    identify_dots,
)
from shoe_floor_ros.core.vision.pipeline import VisionConfig, VisionPipeline
from shoe_floor_ros.core.vision.render import walking_sequence
from shoe_floor_ros.core.vision.sole_layout import points_in_polygon
from shoe_floor_ros.core.vision.vision_numba import (
    blob_keep_nb,
    match_points_nb,
    points_in_polygon_nb,
    polygon_stats_nb,
    subsampled_histogram_nb,
    weighted_centroids_nb,
)

KERNELS = ("weighted_centroids_nb", "points_in_polygon_nb", "polygon_stats_nb",
           "subsampled_histogram_nb", "match_points_nb", "project_floor_points_nb", "blob_keep_nb")

# the reference sums (K, P, P) float32 arrays: rounding of ~1e-4 px at ~500 px coordinates
CENTROID_ATOL_PX = 1e-3


def test_weighted_centroids_match_the_reference() -> None:
    pipe = VisionPipeline()
    frames = walking_sequence(4, seed=3) + walking_sequence(2, seed=7, noise_std=8.0,
                                                              blur_sigma_px=1.5)
    binary = DotConfig(subpixel="binary")
    n = 0
    for img, _ in frames:
        b = detect_blobs(img, binary, pipe.dot_radius_px, pipe.landmark_radius_px)
        for sel, r in ((~b.is_landmark, pipe.dot_radius_px), (b.is_landmark, pipe.landmark_radius_px)):
            c = b.centres_px[sel]
            assert np.allclose(weighted_centroids_nb(img, c, r), _weighted_centroids(img, c, r),
                               rtol=0, atol=CENTROID_ATOL_PX)
            n += len(c)
    assert n > 500
    # at the image border (edge-clamped patches) and in flat patches (no weight: the rough
    # centre is kept, not (0, 0))
    img = np.full((64, 64), 180, np.uint8)
    img[0:4, 0:4] = 20
    c = np.array([[1.0, 1.0], [62.4, 62.6], [30.0, 30.0]])
    got = weighted_centroids_nb(img, c, 5.0)
    assert np.allclose(got, _weighted_centroids(img, c, 5.0), rtol=0, atol=CENTROID_ATOL_PX)
    assert np.array_equal(got[1:], c[1:]), got


def test_points_in_polygon_matches_the_reference() -> None:
    rng = np.random.default_rng(11)
    for m in (3, 4, 17, 200):
        ang = np.sort(rng.uniform(0, 2 * np.pi, m))
        rad = rng.uniform(0.5, 1.0, m)
        poly = np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])
        pts = rng.uniform(-1.1, 1.1, (500, 2))
        pts[:m] = poly                                   # on the vertices
        pts[m: m + 5, 1] = poly[0, 1]                    # on a vertex's horizontal line
        assert np.array_equal(points_in_polygon_nb(pts, poly), points_in_polygon(pts, poly))
    sq = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    assert list(points_in_polygon_nb(np.array([[0.5, 0.5], [1.5, 0.5]]), sq)) == [True, False]
    assert not points_in_polygon_nb(np.zeros((1, 2)), sq[:2]).any()


def test_pipeline_with_and_without_numba_loops_agree() -> None:
    frames = walking_sequence(10, seed=5)
    fast = VisionPipeline(config=VisionConfig())
    ref = VisionPipeline(config=VisionConfig(dots=DotConfig(use_numba=False)))
    valid = dots = 0
    for k, (img, _) in enumerate(frames):
        a, b = fast.process(img, k * 8_928_571), ref.process(img, k * 8_928_571)
        assert (a.valid, a.reason, a.landmarks_found, a.n_blobs) == (b.valid, b.reason,
                                                                   b.landmarks_found, b.n_blobs)
        assert np.array_equal(a.dot_ids, b.dot_ids) and np.array_equal(a.state, b.state)
        assert np.allclose(a.dot_px, b.dot_px, rtol=0, atol=CENTROID_ATOL_PX)
        assert np.allclose(a.contour_px, b.contour_px, rtol=0, atol=1e-3)
        assert a.slip_area_fraction == b.slip_area_fraction
        valid += int(a.valid)
        dots += len(a.dot_ids)
    assert sum(fast.step_s.values()) > 0 and set(fast.step_s) >= {"contour", "blobs", "dots"}
    assert valid >= len(frames) // 2 and dots > 0      # the comparison saw real dots


def _ink_contours(img: np.ndarray) -> tuple:
    thr = auto_dot_threshold(img, DotConfig())
    mask = cv2.threshold(cv2.blur(img, (3, 3)), thr, 255, cv2.THRESH_BINARY_INV)[1]
    return cv2.findContours(mask, cv2.RETR_CCOMP, cv2.CHAIN_APPROX_SIMPLE)[0]


def test_polygon_stats_match_the_reference() -> None:
    n = 0
    for img, _ in walking_sequence(3, seed=4) + walking_sequence(1, seed=8, noise_std=8.0):
        contours = _ink_contours(img)
        lens = np.array([len(c) for c in contours], np.int64)
        got = polygon_stats_nb(np.concatenate(contours).reshape(-1, 2), lens)
        for a, b in zip(got, _polygon_stats(contours)):
            assert np.array_equal(a, b)       # integer vertices: the sums are exact either way
        n += len(contours)
    assert n > 500
    # a zero-area contour (a single pixel, a line) gets the centroid (-1, -1) as in the reference
    flat = [np.array([[[3, 4]]], np.int32), np.array([[[1, 1]], [[5, 1]]], np.int32)]
    area, cents, _ = polygon_stats_nb(np.concatenate(flat).reshape(-1, 2), np.array([1, 2]))
    assert list(area) == [0.0, 0.0] and (cents == -1.0).all()
    assert all(np.array_equal(a, b) for a, b in zip((area, cents), _polygon_stats(flat)[:2]))


def test_subsampled_histogram_and_threshold_match_the_reference() -> None:
    img, _ = walking_sequence(1, seed=2, noise_std=5.0)[0]
    for roi in (img, img[37:901, 5:777], img[::2, 3:]):     # contiguous, cropped, strided views
        sub = np.ascontiguousarray(roi[::4, ::4])
        ref = cv2.calcHist([sub], [0], None, [256], [0, 256]).ravel()
        assert np.array_equal(subsampled_histogram_nb(roi, 4), ref.astype(np.int64))
        assert (auto_dot_threshold(roi, DotConfig()) ==
                auto_dot_threshold(roi, DotConfig(use_numba=False)))
    assert subsampled_histogram_nb(img, 4).sum() == 256 * 256


def test_point_matching_matches_the_k_d_tree_reference() -> None:
    rng = np.random.default_rng(21)
    pairs = 0
    for _ in range(40):
        n, m = int(rng.integers(0, 60)), int(rng.integers(0, 60))
        pred = rng.uniform(0, 0.05, (n, 2))
        det = np.vstack([pred[: m // 2] + rng.normal(0, 1e-3, (min(m // 2, n), 2)),
                         rng.uniform(0, 0.05, (m - min(m // 2, n), 2))])
        gate = 3e-3
        li, di = match_points_nb(pred, det, gate, False)
        if len(det):
            rli, rdi = _match(pred, cKDTree(det), gate)
            assert np.array_equal(li, rli) and np.array_equal(di, rdi)
        li, di = match_points_nb(pred, det, gate, True)
        rli, rdi = identify_dots(det, pred, gate, use_numba=False)
        order = np.argsort(rdi)
        assert np.array_equal(li, rli[order]) and np.array_equal(di, rdi[order])
        pairs += len(li)
    assert pairs > 200
    # a detection two predictions want: the closer one gets it, mutual or not
    pred = np.array([[0.0, 0.0], [2e-3, 0.0]])
    det = np.array([[1.5e-3, 0.0]])
    for mutual in (False, True):
        assert [a.tolist() for a in match_points_nb(pred, det, 3e-3, mutual)] == [[1], [0]]
    # exact ties (2- and 4-way: detections at the midpoints and centres of a lattice of
    # predictions, binary-exact coordinates): the lower index, in both implementations
    step = 2.0 ** -10                                   # ~1 mm
    g = np.arange(6) * step
    pred = np.array([[x, y] for y in g for x in g])
    mid = np.concatenate([g[:-1] + step / 2, g])
    # edge midpoints (2 predictions equidistant) and cell centres (4), no lattice point: every
    # prediction sees 4 equidistant midpoints, every detection 2 or 4 equidistant predictions
    on = set(g.tolist())
    det = rng.permutation(np.array([[x, y] for y in mid for x in mid
                                    if not (x in on and y in on)]))
    for mutual in (False, True):
        li, di = match_points_nb(pred, det, 1.5 * step, mutual)
        rli, rdi = (identify_dots(det, pred, 1.5 * step, use_numba=False) if mutual
                    else _match(pred, cKDTree(det), 1.5 * step))
        order = np.argsort(rdi)
        assert np.array_equal(li, rli[order]) and np.array_equal(di, rdi[order]), mutual
    one = np.array([[0.0, 0.0]])
    two = np.array([[step, 0.0], [-step, 0.0]])         # index 1 comes first in x
    assert [a.tolist() for a in match_points_nb(one, two, 3 * step, False)] == [[0], [0]]
    assert [a.tolist() for a in _match(one, cKDTree(two), 3 * step)] == [[0], [0]]
    assert [a.tolist() for a in match_points_nb(two, one, 3 * step, True)] == [[0], [0]]
    assert [a.tolist() for a in identify_dots(one, two, 3 * step)] == [[0], [0]]
    # not mutual: prediction 0 takes detection 0, whose nearest prediction is 1 (matched to 1)
    pred = np.array([[0.0, 0.0], [2.0e-3, 0.0]])
    det = np.array([[1.2e-3, 0.0], [2.1e-3, 0.0]])
    assert [a.tolist() for a in match_points_nb(pred, det, 3e-3, False)] == [[0, 1], [0, 1]]
    assert [a.tolist() for a in match_points_nb(pred, det, 3e-3, True)] == [[1], [1]]


def test_kernels_are_nogil_and_cached(tmp_path: Path) -> None:
    """``nogil`` lets a threaded pipeline run them beside other stages; ``cache``: a second
    process loads every kernel from the cache instead of compiling it."""
    for name in KERNELS:
        kernel = getattr(vision_numba, name)
        assert kernel.targetoptions.get("nogil") is True, name
    code = ("import json; import numpy as np\n"
            "from shoe_floor_ros.core.vision import vision_numba as V\n"
            "from shoe_floor_ros.core.vision.pipeline import VisionPipeline\n"
            "from shoe_floor_ros.core.vision.render import walking_sequence\n"
            "p = VisionPipeline()\n"
            "for k, (img, _) in enumerate(walking_sequence(2, seed=1)): p.process(img, k * 8928571)\n"
            f"names = {KERNELS!r}\n"
            "print(json.dumps({n: [sum(getattr(V, n).stats.cache_hits.values()),"
            " sum(getattr(V, n).stats.cache_misses.values())] for n in names}))\n")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))

    def run() -> dict[str, list[int]]:
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                             timeout=300, check=True).stdout
        stats: dict[str, list[int]] = json.loads(out.strip().splitlines()[-1])
        return stats

    run()                                          # compiles into the empty cache directory
    second = run()
    assert all(hits > 0 and misses == 0 for hits, misses in second.values()), second


def test_projection_is_opencvs_to_the_bit() -> None:
    rng = np.random.default_rng(5)
    for dist in ((0.0025, 0.0, 0.0, 0.0, 0.0), (0.01, -0.003, 0.001, -0.0005, 0.0002),
                 (0.0, 0.0, 0.0, 0.0), (0.01, 0.002, 0.001, 0.001, 3e-4, 1e-3, 5e-4, 1e-4)):
        cam = CameraModel(distortion=dist, cx_px=500.25, fy_px=2010.0)
        xy = rng.uniform(-0.2, 0.2, (5000, 2))
        assert np.array_equal(cam.floor_to_px(xy), cam.floor_to_px(xy, use_opencv=True)), dist
    assert cam.floor_to_px(np.zeros((0, 2))).shape == (0, 2)


def test_blob_filter_matches_the_reference() -> None:
    """The numba filter keeps exactly the blobs the NumPy expressions keep (whole frames, and
    regions cut at the border where blobs are dropped)."""
    pipe = VisionPipeline()
    ref = DotConfig(use_numba=False)
    kept = 0
    for img, _ in walking_sequence(3, seed=9) + walking_sequence(1, seed=10, noise_std=8.0):
        for roi in (None, (300, 200, 700, 800)):
            a = detect_blobs(img, DotConfig(), pipe.dot_radius_px, pipe.landmark_radius_px, roi)
            b = detect_blobs(img, ref, pipe.dot_radius_px, pipe.landmark_radius_px, roi)
            assert np.array_equal(a.area_px, b.area_px)
            assert np.array_equal(a.is_landmark, b.is_landmark)
            kept += len(a.area_px)
    assert kept > 500
    # hole, too small, too large, zero area, elongated, at the border, a good one
    area = np.array([80.0, 5.0, 1e4, 0.0, 80.0, 80.0, 80.0])
    cents = np.array([[50.0, 50], [50, 50], [50, 50], [50, 50], [50, 50], [2, 50], [50, 50]])
    ext = np.array([[10.0, 10], [2, 2], [100, 100], [0, 0], [30, 3], [10, 10], [10, 10]])
    parent = np.array([3, -1, -1, -1, -1, -1, -1], np.int32)
    keep = blob_keep_nb(area, cents, ext, parent, 20.0, 500.0, 100, 100)
    assert keep.tolist() == [False, False, False, False, False, False, True]

