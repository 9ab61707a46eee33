"""Vision hard cases, each a named test, on real rendered images."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from shoe_floor_ros.core.vision.contour import polygon_iou
from shoe_floor_ros.core.vision.pipeline import (
    DOT_LOST,
    DOT_OUTSIDE,
    FrameResult,
    VisionPipeline,
)
from shoe_floor_ros.core.vision.render import RenderOptions, contact_patch, render_frame
from shoe_floor_ros.core.vision.sole_layout import make_sole_layout

LAY = make_sole_layout()
POSE = (-0.12, -0.01, 0.05)
DT_NS = 8_928_571
OPTS = RenderOptions(noise_std=2.5, blur_sigma_px=0.7, lighting_amplitude=0.1, seed=11)
FULL = contact_patch(LAY, 0.0, 0.27)


def finite(res: FrameResult) -> None:
    for a in (res.ref_m, res.cur_m, res.disp_m, res.contour.x_m, res.contour.y_m):
        assert np.all(np.isfinite(a))
    assert np.isfinite(res.slip_area_fraction) and 0.0 <= res.slip_area_fraction <= 1.0
    for v in (res.contour.origin_in_shoe_x_m, res.contour.origin_in_shoe_y_m,
              res.contour.heading_in_shoe_rad, res.contour.area_m2):
        assert np.isfinite(v)


def frac_identified(res: FrameResult, truth) -> float:
    found = res.state != DOT_LOST
    ids = res.dot_ids[found]
    err = np.hypot(*(res.dot_px[found] - truth.dot_px[ids]).T)
    good = np.count_nonzero(truth.dot_visible[ids] & (err < 1.0))
    return good / max(int(truth.dot_visible.sum()), 1)


def test_no_contact_sole_in_view() -> None:
    img, truth = render_frame(POSE, None, options=OPTS)
    res = VisionPipeline().process(img, 1)
    finite(res)
    assert not res.contour.valid and "no laser" in res.reason
    assert res.pose is not None and np.all(res.state[res.state != DOT_LOST] == DOT_OUTSIDE)
    assert res.slip_area_fraction == 0.0
    assert frac_identified(res, truth) >= 0.99


def test_empty_frame_nothing_in_view() -> None:
    img, _ = render_frame(POSE, None, options=RenderOptions(draw_sole=False, noise_std=2.5,
                                                            dot_level=70.0, seed=1))
    img[:] = np.random.default_rng(0).normal(70, 5, img.shape).clip(0, 255).astype(np.uint8)
    res = VisionPipeline().process(img, 1)
    finite(res)
    assert not res.valid and res.pose is None and len(res.dot_ids) == 0


def test_partial_occlusion() -> None:
    occ = (300.0, 380.0, 430.0, 700.0)
    img, truth = render_frame(POSE, FULL, options=RenderOptions(**{**OPTS.__dict__,
                                                                    "occlusion_px": occ}))
    res = VisionPipeline().process(img, 1)
    finite(res)
    assert res.contour.valid and not res.contour_closed
    assert polygon_iou(res.contour_px, truth.contour_px) >= 0.85
    assert frac_identified(res, truth) >= 0.99
    # dots behind the occluder are reported lost, not invented
    hidden = ~truth.dot_visible
    lost_ids = set(res.dot_ids[res.state == DOT_LOST].tolist())
    assert hidden.sum() > 5 and len(lost_ids) >= 0.8 * hidden.sum()


def test_saturated_laser_line() -> None:
    img, truth = render_frame(POSE, FULL, options=RenderOptions(**{**OPTS.__dict__,
                                                                    "saturate_laser": True}))
    assert np.count_nonzero(img == 255) > 2000
    res = VisionPipeline().process(img, 1)
    finite(res)
    assert res.contour.valid
    assert polygon_iou(res.contour_px, truth.contour_px) >= 0.95
    assert frac_identified(res, truth) >= 0.99


def test_dots_leaving_the_contour() -> None:
    """Toe-off: the contact shrinks towards the toe; dots behind it turn OUTSIDE, tracked."""
    pipe = VisionPipeline()
    agree = []
    for i, x0 in enumerate(np.linspace(0.0, 0.16, 6)):
        img, truth = render_frame(POSE, contact_patch(LAY, x0, 0.27),
                                  options=RenderOptions(**{**OPTS.__dict__, "seed": i}))
        res = pipe.process(img, i * DT_NS)
        finite(res)
        found = res.state != DOT_LOST
        ids = res.dot_ids[found]
        vis = truth.dot_visible[ids]
        agree.append(np.mean((res.state[found] == DOT_OUTSIDE)[vis]
                             == ~truth.dot_in_contact[ids][vis]))
        assert frac_identified(res, truth) >= 0.99
    assert min(agree) >= 0.97
    assert np.count_nonzero(res.state == DOT_OUTSIDE) > 60


def test_lost_landmark() -> None:
    hide = (0, 3, 7, 12, 20)
    img, truth = render_frame(POSE, FULL, options=RenderOptions(**{**OPTS.__dict__,
                                                                    "hidden_landmarks": hide}))
    res = VisionPipeline().process(img, 1)
    finite(res)
    assert res.landmarks_found == 20
    assert np.allclose(res.pose[:2], POSE[:2], atol=0.2e-3)
    assert frac_identified(res, truth) >= 0.99


def test_too_few_landmarks_keeps_contour() -> None:
    hide = tuple(range(23))
    img, _ = render_frame(POSE, FULL, options=RenderOptions(**{**OPTS.__dict__,
                                                                "hidden_landmarks": hide}))
    res = VisionPipeline().process(img, 1)
    finite(res)
    assert res.pose is None and len(res.dot_ids) == 0
    assert res.contour.valid and res.valid  # the contour alone is still measured


def test_very_large_deformation_tracked() -> None:
    """5 mm (0.6 dot pitch) of shear, grown over 12 frames: tracking keeps every identity."""
    pipe = VisionPipeline()
    direction = np.array([0.8, 0.6])
    w = np.clip(1 - LAY.dots_m[:, 0] / 0.27, 0, 1)[:, None]
    for i, amp in enumerate(np.linspace(0, 5e-3, 12)):
        disp = amp * w * direction
        img, truth = render_frame(POSE, FULL, disp, options=RenderOptions(**{**OPTS.__dict__,
                                                                                "seed": i}))
        res = pipe.process(img, i * DT_NS)
        finite(res)
    assert frac_identified(res, truth) >= 0.99
    found = res.state != DOT_LOST
    big = np.hypot(*res.disp_m[found].T) > 3e-3
    assert big.sum() > 30


def test_very_large_deformation_sudden_never_misidentifies() -> None:
    """The same 5 mm without history: dots may be lost but never given a wrong identity."""
    w = np.clip(1 - LAY.dots_m[:, 0] / 0.27, 0, 1)[:, None]
    img, truth = render_frame(POSE, FULL, 5e-3 * w * np.array([0.8, 0.6]), options=OPTS)
    res = VisionPipeline().process(img, 1)
    finite(res)
    found = res.state != DOT_LOST
    err = np.hypot(*(res.dot_px[found] - truth.dot_px[res.dot_ids[found]]).T)
    assert np.mean(err < 1.0) >= 0.99


@pytest.mark.parametrize("level", [0, 255], ids=["black_frame", "white_frame"])
def test_black_or_white_frame(level: int) -> None:
    pipe = VisionPipeline()
    img, truth = render_frame(POSE, FULL, options=OPTS)
    assert pipe.process(img, 0).valid
    res = pipe.process(np.full((1024, 1024), level, np.uint8), DT_NS)
    finite(res)
    assert not res.valid and "blank" in res.reason and len(res.dot_ids) == 0
    # the next good frame is measured again
    res = pipe.process(img, 2 * DT_NS)
    assert res.valid and frac_identified(res, truth) >= 0.99


def test_flooded_frame_rejected() -> None:
    img, _ = render_frame(POSE, FULL, options=OPTS)
    img[:400] = 255
    res = VisionPipeline().process(img, 1)
    finite(res)
    assert not res.contour.valid and "bright" in res.reason


@pytest.mark.parametrize("bad", [np.zeros((1024, 1024), np.uint16), np.zeros((512, 512), np.uint8),
                                 np.zeros((1024, 1024, 3), np.uint8)],
                         ids=["uint16", "wrong_size", "colour"])
def test_malformed_image_raises_clear_error(bad: np.ndarray) -> None:
    with pytest.raises(ValueError, match="image"):
        VisionPipeline().process(bad, 1)


def test_explicit_frame_decimation_is_counted_not_missed() -> None:
    """frame_decimation = 2: every other frame processed, the skipped ones reported as
    decimated, not as missing; a frame that never arrived is still counted missing."""
    from shoe_floor_ros.core.interfaces import Stamped
    from shoe_floor_ros.core.vision.pipeline import ContourExtractorConfig
    from shoe_floor_ros.processors.vision import RAW, VisionProcessor

    proc = VisionProcessor(ContourExtractorConfig(frame_decimation=2), "left", live=False)
    img = np.zeros((proc.pipe.camera.height_px, proc.pipe.camera.width_px), np.uint8)
    stamps = [k * DT_NS for k in range(8) if k != 5]         # frame 5 never arrives
    outs = [proc.step(RAW, Stamped(s, img), None) for s in stamps]
    assert [bool(o) for o in outs] == [True, False, True, False, True, False, True]
    h = proc.health().values
    assert (h["frames"], h["decimated_frames"], h["missing_frames_by_stamp"]) == (4, 3, 1)
    with pytest.raises(ValueError, match="frame_decimation"):
        VisionProcessor(ContourExtractorConfig(frame_decimation=0), "left", live=False)


def test_live_extractor_skips_stale_frames_and_counts_them() -> None:
    """Live, a frame that waited in the subscription queue longer than max_frame_lag_s (take
    time - DDS receive time, whatever clock its stamp is on: a replayed bag's old stamps do
    not count) is skipped and counted (stale_frames_skipped), not decoded: a busy extractor
    catches up to the newest frames; 0, or offline, processes every frame. A real node's
    message path, called directly."""
    import time

    import rclpy

    from shoe_floor_ros.core.vision.pipeline import ContourExtractorConfig
    from shoe_floor_ros.msgconv.vision import image_to_cdr
    from shoe_floor_ros.nodes.contour_extractor import ContourExtractor
    from shoe_floor_ros.processors.vision import RAW, VisionProcessor

    assert VisionProcessor(ContourExtractorConfig(), "left").max_queue_wait_s == {RAW: 0.05}
    assert VisionProcessor(ContourExtractorConfig(max_frame_lag_s=0.0), "left").max_queue_wait_s == {}
    assert VisionProcessor(ContourExtractorConfig(), "left", live=False).max_queue_wait_s == {}
    rclpy.init(args=[])
    try:
        node = ContourExtractor()
        try:
            cam = node.proc.pipe.camera
            old_stamp = 1_000_000_000          # a replayed bag's stamp, years before now
            period_ns = round(1e9 / node.proc.cfg.frame_rate_hz)
            img = np.zeros((cam.height_px, cam.width_px), np.uint8)
            now = time.time_ns()
            # consecutive frames: the skipped ones arrived, so they are not "missing by stamp";
            # a receive time of 0 (a transport that does not set it) is never judged stale
            for k, waited_s in enumerate((0.0, 0.2, 0.06, 0.001, 0.0, None)):
                stamp = old_stamp + k * period_ns
                rx = 0 if waited_s is None else now - int(waited_s * 1e9)
                node._on_message(RAW, image_to_cdr(img, stamp),
                                 {"source_timestamp": stamp, "received_timestamp": rx})
            h = node.proc.health().values
            assert (h["stale_frames_skipped"], h["frames"]) == (2, 4), h
            assert h["missing_frames_by_stamp"] == 0, h
        finally:
            node.destroy_node()
    finally:
        rclpy.try_shutdown()
    with pytest.raises(ValueError, match="max_frame_lag_s"):
        VisionProcessor(ContourExtractorConfig(max_frame_lag_s=-1.0), "left", live=False)
    # live, the image queue is the configured short one (a recorder's stays the image class's)
    assert VisionProcessor(ContourExtractorConfig(), "left").queue_depth == {RAW: 5}
    for bad in (0, True):
        with pytest.raises(ValueError, match="image_queue_depth"):
            VisionProcessor(ContourExtractorConfig(image_queue_depth=bad), "left")


def test_opencv_threads_is_applied_and_checked() -> None:
    from shoe_floor_ros.core.vision.pipeline import ContourExtractorConfig
    from shoe_floor_ros.processors.vision import VisionProcessor

    before = cv2.getNumThreads()
    try:
        cv2.setNumThreads(2)
        VisionProcessor(ContourExtractorConfig(opencv_threads=0), "left", live=False)
        assert cv2.getNumThreads() == 2                 # 0: left as it was
        VisionProcessor(ContourExtractorConfig(), "left", live=False)
        assert cv2.getNumThreads() == 1                 # the default: single-threaded OpenCV
        with pytest.raises(ValueError, match="opencv_threads"):
            VisionProcessor(ContourExtractorConfig(opencv_threads=-1), "left", live=False)
        with pytest.raises(ValueError, match="integer"):     # 1.5 from a YAML file
            VisionProcessor(ContourExtractorConfig(opencv_threads=1.5), "left",  # type: ignore[arg-type]
                            live=False)
    finally:
        cv2.setNumThreads(before)
