"""numba loops of the vision pipeline against their NumPy references: weighted centroids and the
even-odd point-in-polygon test, and the whole pipeline with ``use_numba`` on and off."""

from __future__ import annotations

import numpy as np

from shoe_floor_ros.core.vision.dots import DotConfig, _weighted_centroids, detect_blobs
from shoe_floor_ros.core.vision.pipeline import VisionConfig, VisionPipeline
from shoe_floor_ros.core.vision.render import walking_sequence
from shoe_floor_ros.core.vision.sole_layout import points_in_polygon
from shoe_floor_ros.core.vision.vision_numba import points_in_polygon_nb, weighted_centroids_nb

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
    # at the image border (edge-clamped patches) and in a flat patch (no weight: the pixel grid)
    img = np.full((64, 64), 180, np.uint8)
    img[0:4, 0:4] = 20
    c = np.array([[1.0, 1.0], [62.4, 62.6], [30.0, 30.0]])
    assert np.allclose(weighted_centroids_nb(img, c, 5.0), _weighted_centroids(img, c, 5.0),
                       rtol=0, atol=CENTROID_ATOL_PX)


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
