"""Vision core against the synthetic renderer's ground truth (SFI Sec. 2).

Real OpenCV on real rendered images: contour IoU, dot centroid error, identification at the hard
(0.1 mm) and soft (1 mm) soles' deformation magnitudes, stick/slip labels, lens distortion.
"""

from __future__ import annotations

import numpy as np
import pytest

from shoe_floor_ros.core.vision.camera_model import CameraModel
from shoe_floor_ros.core.vision.contour import polygon_iou
from shoe_floor_ros.core.vision.pipeline import DOT_LOST, DOT_OUTSIDE, DOT_SLIP, VisionPipeline
from shoe_floor_ros.core.vision.render import RenderOptions, contact_patch, render_frame
from shoe_floor_ros.core.vision.sole_layout import (
    inverse_transform_points,
    make_sole_layout,
    transform_points,
)

LAY = make_sole_layout()
POSE = (-0.12, 0.012, 0.12)
DT_NS = 8_928_571  # 112 fps
NOISY = RenderOptions(noise_std=3.0, blur_sigma_px=0.8, lighting_amplitude=0.15, seed=3)


def shear_field(amplitude_m: float, poly: np.ndarray) -> np.ndarray:
    """Smooth deformation in the shoe frame, largest at the back of the contact (Fig. 11)."""
    x = LAY.dots_m[:, 0]
    w = np.clip(1.0 - x / 0.27, 0, 1)[:, None]
    d = amplitude_m * w * np.column_stack([np.cos(3 * x / 0.27), 0.5 * np.sin(5 * x / 0.27)])
    return d


def run(pipe: VisionPipeline, frames: list[np.ndarray]):
    res = None
    for i, img in enumerate(frames):
        res = pipe.process(img, 10**18 + i * DT_NS)
    return res


def identified_correctly(res, truth) -> tuple[int, int, int]:
    """(visible dots, identified, identified at the right place: within 1 px of the truth)."""
    found = res.state != DOT_LOST
    ids = res.dot_ids[found]
    err = np.hypot(*(res.dot_px[found] - truth.dot_px[ids]).T)
    vis = truth.dot_visible
    good = np.count_nonzero(vis[ids] & (err < 1.0))
    return int(vis.sum()), int(np.count_nonzero(vis[ids])), int(good)


def centroid_errors(res, truth) -> np.ndarray:
    found = res.state != DOT_LOST
    ids = res.dot_ids[found]
    keep = truth.dot_visible[ids]
    return np.hypot(*(res.dot_px[found][keep] - truth.dot_px[ids[keep]]).T)


@pytest.mark.parametrize("x_range", [(0.0, 0.06), (0.0, 0.27), (0.17, 0.27)],
                         ids=["heel_contact", "flat_foot", "toe_off"])
def test_contour_iou_and_dots(x_range: tuple[float, float]) -> None:
    poly = contact_patch(LAY, *x_range)
    img, truth = render_frame(POSE, poly, shear_field(0.3e-3, poly), options=NOISY)
    res = run(VisionPipeline(), [img])
    assert res.valid and res.contour.valid, res.reason
    assert polygon_iou(res.contour_px, truth.contour_px) >= 0.95
    assert np.median(centroid_errors(res, truth)) <= 0.3
    n_vis, _, good = identified_correctly(res, truth)
    assert good >= 0.99 * n_vis
    # pose from landmarks and the contour in frame B (C1 at the origin, x >= 0)
    assert np.allclose(res.pose[:2], POSE[:2], atol=0.2e-3) and abs(res.pose[2] - POSE[2]) < 2e-3
    c = res.contour
    assert c.x_m.min() == pytest.approx(0.0, abs=1e-12)
    assert c.origin_in_shoe_x_m == pytest.approx(poly[:, 0].min(), abs=1.5e-3)
    assert c.length_m == pytest.approx(np.ptp(poly[:, 0]), abs=2e-3)
    assert c.area_m2 == pytest.approx(_area(poly), rel=0.05)


def _area(p: np.ndarray) -> float:
    return float(0.5 * abs(np.dot(p[:, 0], np.roll(p[:, 1], -1)) - np.dot(p[:, 1], np.roll(p[:, 0], -1))))


@pytest.mark.parametrize("amplitude_m", [0.1e-3, 1.0e-3], ids=["hard_sole_0.1mm", "soft_sole_1mm"])
def test_identification_and_deformation(amplitude_m: float) -> None:
    poly = contact_patch(LAY, 0.0, 0.27)
    disp = shear_field(amplitude_m, poly)
    img, truth = render_frame(POSE, poly, disp, options=NOISY)
    res = run(VisionPipeline(), [img])
    n_vis, _, good = identified_correctly(res, truth)
    assert good >= 0.99 * n_vis, (good, n_vis)
    # measured deformation (floor frame, rigid motion removed) vs the drawn one
    found = res.state != DOT_LOST
    ids = res.dot_ids[found]
    want = transform_points(LAY.dots_m[ids] + disp[ids], POSE) - transform_points(LAY.dots_m[ids], POSE)
    err = np.hypot(*(res.disp_m[found] - want).T)
    assert np.median(err) < 0.03e-3          # 0.1 px
    assert np.all(np.isfinite(res.disp_m))


def test_stick_slip_labels() -> None:
    """Rear half sticks to the floor while the shoe moves 0.4 mm; front half slips with it."""
    poly = contact_patch(LAY, 0.0, 0.27)
    pose1 = POSE
    pose2 = (POSE[0] + 0.4e-3, POSE[1] + 0.1e-3, POSE[2] + 0.5e-3)
    f1 = transform_points(LAY.dots_m, pose1)
    slipping = LAY.dots_m[:, 0] > 0.13
    # sticking dots keep their floor position: deformation compensates the shoe motion
    disp2 = inverse_transform_points(f1, pose2) - LAY.dots_m
    disp2[slipping] = 0.0
    img1, _ = render_frame(pose1, poly, options=NOISY)
    img2, truth = render_frame(pose2, poly, disp2, prev_dot_floor_m=f1,
                               options=RenderOptions(**{**NOISY.__dict__, "seed": 4}))
    res = run(VisionPipeline(), [img1, img2])
    found = res.state != DOT_LOST
    ids = res.dot_ids[found]
    want_in = truth.dot_in_contact[ids] & truth.dot_visible[ids]
    got_slip = res.state[found] == DOT_SLIP
    correct = got_slip[want_in] == truth.dot_slip[ids][want_in]
    assert want_in.sum() > 100
    assert correct.mean() >= 0.95
    want_frac = truth.dot_slip[truth.dot_in_contact].mean()
    assert res.slip_area_fraction == pytest.approx(want_frac, abs=0.05)


def test_outside_state_matches_truth() -> None:
    poly = contact_patch(LAY, 0.0, 0.12)
    img, truth = render_frame(POSE, poly, options=NOISY)
    res = run(VisionPipeline(), [img])
    found = res.state != DOT_LOST
    ids = res.dot_ids[found]
    vis = truth.dot_visible[ids]
    outside = res.state[found] == DOT_OUTSIDE
    assert (outside[vis] == ~truth.dot_in_contact[ids][vis]).mean() >= 0.98


def test_lens_distortion_is_removed() -> None:
    """Strong distortion (5 px at the corners): floor positions still within 0.1 mm."""
    cam = CameraModel(distortion=(0.05, -0.02, 0.0005, -0.0003, 0.0))
    corner = cam.floor_to_px(np.array([[0.17, 0.17]]))[0]
    ideal = np.array([0.17, 0.17]) / cam.scale_m_per_px + [cam.cx_px, cam.cy_px]
    assert np.hypot(*(corner - ideal)) > 3.0
    pose = (-0.12, 0.07, -0.3)   # off centre, where distortion is larger
    poly = contact_patch(LAY, 0.0, 0.27)
    img, truth = render_frame(pose, poly, camera=cam, options=NOISY)
    res = run(VisionPipeline(camera=cam), [img])
    assert np.allclose(res.pose[:2], pose[:2], atol=0.1e-3)
    found = res.state != DOT_LOST
    err = np.hypot(*(res.cur_m[found] - truth.dot_floor_m[res.dot_ids[found]]).T)
    assert np.median(err) < 0.05e-3
    assert polygon_iou(res.contour_px, truth.contour_px) >= 0.95
    # and the image undistortion (cv2.remap) puts a dot where the ideal pinhole model does
    und = cam.undistort_image(img)
    ideal_cam = CameraModel(distortion=(0.0, 0.0, 0.0, 0.0, 0.0))
    blobs = VisionPipeline(camera=ideal_cam).detect_blobs(und)
    want = ideal_cam.floor_to_px(truth.dot_floor_m[truth.dot_visible])
    d, _ = __import__("scipy.spatial", fromlist=["cKDTree"]).cKDTree(blobs.centres_px).query(want)
    assert np.median(d) < 0.3


def test_default_distortion_matches_paper_lens_error() -> None:
    """SFI Sec. 2: lens distortion error about 0.07 mm over the 350 mm field."""
    cam = CameraModel()
    xy = np.array([[0.15, 0.15], [-0.15, 0.1], [0.0, -0.15]])
    ideal = xy / cam.scale_m_per_px + [cam.cx_px, cam.cy_px]
    err_m = np.hypot(*(cam.floor_to_px(xy) - ideal).T) * cam.scale_m_per_px
    assert 0.02e-3 < err_m.max() < 0.1e-3
    assert np.allclose(cam.px_to_floor(cam.floor_to_px(xy)), xy, atol=1e-9)


def test_layout_is_deterministic_and_asymmetric() -> None:
    a, b = make_sole_layout(), make_sole_layout.__wrapped__()
    assert np.array_equal(a.dots_m, b.dots_m) and np.array_equal(a.landmarks_m, b.landmarks_m)
    assert len(a.landmarks_m) == 25 and a.n_dots > 150
    # no rigid motion other than the identity maps the landmark set onto itself (within 2 mm)
    from scipy.spatial import cKDTree

    from shoe_floor_ros.core.vision.dots import rigid_fit
    lm = a.landmarks_m
    tree = cKDTree(lm)
    for i in range(len(lm)):
        for j in range(len(lm)):
            if i == j:
                continue
            d_ij = np.hypot(*(lm[i] - lm[(i + 1) % 25]))
            for k in range(len(lm)):
                if k in (i, j) or abs(np.hypot(*(lm[j] - lm[k])) - d_ij) > 1e-3:
                    continue
                pose = rigid_fit(lm[[i, (i + 1) % 25]], lm[[j, k]])
                d, _ = tree.query(transform_points(lm, pose))
                assert np.count_nonzero(d < 2e-3) < 10


def test_harsh_imaging_conditions() -> None:
    """Noise 8 grey levels, 1.5 px blur, +-30 % uneven lighting: still within the targets."""
    poly = contact_patch(LAY, 0.0, 0.27)
    opts = RenderOptions(noise_std=8.0, blur_sigma_px=1.5, lighting_amplitude=0.3, seed=9)
    img, truth = render_frame(POSE, poly, shear_field(1.0e-3, poly), options=opts)
    res = run(VisionPipeline(), [img])
    assert polygon_iou(res.contour_px, truth.contour_px) >= 0.95
    assert np.median(centroid_errors(res, truth)) <= 0.3
    n_vis, _, good = identified_correctly(res, truth)
    assert good >= 0.99 * n_vis


def test_simulator_resolution_256px_frames_upscaled() -> None:
    """The simulator stores 256 px frames (1.2 mm/px); the offline stage scales them back up."""
    import cv2

    w = 256
    cam = CameraModel(width_px=w, height_px=w, fx_px=500.0, fy_px=500.0, cx_px=127.5, cy_px=127.5,
                      scale_m_per_px=1.2e-3)
    pipe = VisionPipeline()
    for k, x1 in enumerate((0.1, 0.27)):
        img, truth = render_frame((-0.135, 0.0, 0.0), contact_patch(LAY, 0.0, x1), camera=cam,
                                  options=RenderOptions(noise_std=2.0, seed=k))
        up = cv2.resize(img, (1024, 1024), interpolation=cv2.INTER_LINEAR)
        res = pipe.process(up, k * DT_NS)
        truth_px = (truth.contour_px + 0.5) * 1024 / w - 0.5
        assert polygon_iou(res.contour_px, truth_px) >= 0.95
        found = res.state != DOT_LOST
        err = np.hypot(*(res.cur_m[found] - truth.dot_floor_m[res.dot_ids[found]]).T)
        assert found.sum() >= 0.95 * LAY.n_dots and np.median(err) < 0.3e-3
