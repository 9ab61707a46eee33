"""Per-frame vision pipeline: contour + dots + landmarks -> contact contour and dot field.

SFI Sec. 2 and Figs. 2(d), 6, 10. One :class:`VisionPipeline` per camera stream keeps the
previous frame (pose, dot positions and deformations, the sole's image region) so dots are
tracked frame to frame and motion relative to the floor gives stick/slip. Used unchanged by the
``contour_extractor`` node, the offline ``vision`` stage and ``shoe-floor bench vision``.

Frames: the contour is returned in the contact frame B (docs/topics.md, SFI Sec. 3.1):
origin at the rear tip C1 (rear-most contour point along the shoe's x axis; y = the mean of the
rear-most vertices), x parallel to the shoe's x axis (forward, through the front tip C2 up to
rounding), so ``heading_in_shoe_rad = 0`` and ``origin_in_shoe_*`` = C1 in the shoe frame. The
shoe pose comes from the landmarks; when it is unknown (landmarks never seen) the contour is
expressed along the floor x axis and the origin-in-shoe fields are 0. Dots are in the floor frame.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import cv2
import numpy as np

from shoe_floor_ros.core.interfaces import ContactPolygon, ContourSource
from shoe_floor_ros.core.vision.camera_model import CameraModel
from shoe_floor_ros.core.vision.contour import ContourConfig, detect_contour
from shoe_floor_ros.core.vision.dots import (
    Blobs,
    DotConfig,
    Pose,
    identify_dots,
    register_landmarks,
    rigid_fit,
)
from shoe_floor_ros.core.vision.dots import detect_blobs as _detect_blobs
from shoe_floor_ros.core.vision.sole_layout import (
    SoleLayout,
    SoleLayoutParams,
    inverse_transform_points,
    make_sole_layout,
    points_in_polygon,
    transform_points,
)
from shoe_floor_ros.core.vision.vision_numba import points_in_polygon_nb

#: the steps of :meth:`VisionPipeline.process` timed in :attr:`VisionPipeline.step_s`
STEPS = ("check", "contour", "blobs", "registration", "dots")

DOT_STICK, DOT_SLIP, DOT_LOST, DOT_OUTSIDE = 0, 1, 2, 3   # = DotField.DOT_*


@dataclass
class VisionConfig:
    contour: ContourConfig = field(default_factory=ContourConfig)
    dots: DotConfig = field(default_factory=DotConfig)
    use_roi: bool = True              # search only around the sole's last image region
    roi_margin_px: int = 60
    blank_std_threshold: float = 3.0  # grey-level std below this: black / white / blank frame


@dataclass
class ContourExtractorConfig:
    """Parameters of the ``contour_extractor`` node and its offline twin (no rclpy here)."""

    foot: str = "left"
    frame_rate_hz: float = 112.0        # nominal camera rate (gap / loss estimate)
    frame_decimation: int = 1           # process 1 frame in N (explicit, reported; 1 = every frame)
    # live: a frame that waited longer than this [s] in the subscription queue (take time - DDS
    # receive time: independent of the stamps' clock, e.g. a replayed bag's) is skipped,
    # counted (stale_frames_skipped), so a busy extractor catches up to the newest frames
    # instead of working through its queue; = the pressure model's contour_max_age_s, beyond
    # which a contour is not used anyway (0 = process every frame however late)
    max_frame_lag_s: float = 0.05
    # live: the image subscription's queue [frames]; small, so a busy extractor takes the newest
    # frames (the qos.py image class keeps 30 = 270 ms, for recorders, which must lose none)
    image_queue_depth: int = 5
    opencv_threads: int = 1             # cv2.setNumThreads for the process (0 = leave as is)
    markers_rate_hz: float = 15.0
    use_camera_info: bool = True
    diagnostics_period_s: float = 1.0
    camera: CameraModel = field(default_factory=CameraModel)
    vision: VisionConfig = field(default_factory=VisionConfig)
    layout: SoleLayoutParams = field(default_factory=SoleLayoutParams)


@dataclass
class FrameResult:
    valid: bool
    reason: str
    stamp_ns: int
    contour: ContactPolygon
    contour_floor_m: np.ndarray       # (M, 2)
    contour_px: np.ndarray            # (M, 2)
    contour_closed: bool
    pose: Pose | None                 # shoe frame in the floor frame
    landmarks_found: int
    dot_ids: np.ndarray               # (N,) uint32 layout index
    ref_m: np.ndarray                 # (N, 2) unloaded reference, floor
    cur_m: np.ndarray                 # (N, 2) current, floor
    disp_m: np.ndarray                # (N, 2) deformation, floor
    state: np.ndarray                 # (N,) uint8 DOT_*
    dot_px: np.ndarray                # (N, 2) image position (detected or predicted)
    slip_area_fraction: float
    n_blobs: int
    process_s: float

    @property
    def dots_valid(self) -> bool:
        return self.pose is not None


def _empty_result(reason: str, stamp_ns: int, t0: float) -> FrameResult:
    z2 = np.zeros((0, 2))
    return FrameResult(False, reason, stamp_ns, ContactPolygon.empty(), z2, z2, False, None, 0,
                       np.zeros(0, np.uint32), z2, z2, z2, np.zeros(0, np.uint8), z2, 0.0, 0,
                       time.perf_counter() - t0)


def contact_frame_polygon(contour_floor_m: np.ndarray, pose: Pose | None) -> ContactPolygon:
    """Floor-frame contour -> :class:`ContactPolygon` in the contact frame B (module docstring)."""
    if len(contour_floor_m) < 3:
        return ContactPolygon.empty()
    shoe = (inverse_transform_points(contour_floor_m, pose) if pose is not None
            else np.asarray(contour_floor_m, float))
    x, y = shoe[:, 0], shoe[:, 1]
    x0 = float(x.min())
    tol = 1e-4 * max(float(np.ptp(x)), 1e-6) + 1e-9
    y0 = float(np.mean(y[x <= x0 + tol]))
    bx, by = x - x0, y - y0
    a2 = np.dot(bx, np.roll(by, -1)) - np.dot(by, np.roll(bx, -1))
    if a2 < 0:  # counter-clockwise in B
        bx, by = bx[::-1].copy(), by[::-1].copy()
    known = pose is not None
    return ContactPolygon(bx, by, ContourSource.VISION, x0 if known else 0.0, y0 if known else 0.0,
                          0.0)


class VisionPipeline:
    """Stateful frame processor (see module docstring)."""

    def __init__(self, camera: CameraModel | None = None, layout: SoleLayout | None = None,
                 config: VisionConfig | None = None) -> None:
        self.camera = camera or CameraModel()
        self.layout = layout or make_sole_layout()
        self.cfg = config or VisionConfig()
        s = self.camera.scale_m_per_px
        self.dot_radius_px = self.layout.dot_radius_m / s
        self.landmark_radius_px = self.layout.landmark_radius_m / s
        self.step_s = dict.fromkeys(STEPS, 0.0)   # seconds per step, summed over the frames
        self.reset()

    def reset(self) -> None:
        n = self.layout.n_dots
        self._pose: Pose | None = None
        self._disp_shoe = np.zeros((n, 2))
        self._prev_floor = np.full((n, 2), np.nan)
        self._prev_stamp_ns: int | None = None
        self._roi: tuple[int, int, int, int] | None = None

    # ------------------------------------------------------------------ helpers
    def _check(self, img: np.ndarray) -> None:
        if not isinstance(img, np.ndarray) or img.dtype != np.uint8 or img.ndim != 2:
            raise ValueError(f"expected a 2-D uint8 (mono8) image, got "
                             f"{getattr(img, 'dtype', type(img))} {getattr(img, 'shape', '')}")
        if img.shape != (self.camera.height_px, self.camera.width_px):
            raise ValueError(f"image is {img.shape[1]}x{img.shape[0]}, camera model is "
                             f"{self.camera.width_px}x{self.camera.height_px}")

    def _sole_roi(self, pose: Pose) -> tuple[int, int, int, int] | None:
        px = self.camera.floor_to_px(transform_points(self.layout.outline_m, pose))
        m = self.cfg.roi_margin_px
        w, h = self.camera.width_px, self.camera.height_px
        u0, v0 = np.floor(px.min(0)).astype(int) - m
        u1, v1 = np.ceil(px.max(0)).astype(int) + m
        u0, v0, u1, v1 = max(u0, 0), max(v0, 0), min(u1, w), min(v1, h)
        if u1 - u0 < 16 or v1 - v0 < 16:
            return None
        return (int(u0), int(v0), int(u1), int(v1))

    def detect_blobs(self, img: np.ndarray, roi: tuple[int, int, int, int] | None = None) -> Blobs:
        return _detect_blobs(img, self.cfg.dots, self.dot_radius_px, self.landmark_radius_px, roi)

    def _in_polygon(self, pts: np.ndarray, poly: np.ndarray) -> np.ndarray:
        if not self.cfg.dots.use_numba:
            return points_in_polygon(pts, poly)
        inside: np.ndarray = points_in_polygon_nb(
            np.ascontiguousarray(pts, np.float64).reshape(-1, 2),
            np.ascontiguousarray(poly, np.float64).reshape(-1, 2))
        return inside

    def _lap(self, step: str, t: float) -> float:
        now = time.perf_counter()
        self.step_s[step] += now - t
        return now

    # ------------------------------------------------------------------ main
    def process(self, img: np.ndarray, stamp_ns: int) -> FrameResult:
        """One frame. Raises ValueError for a malformed image (wrong type/size); a blank or
        unmeasurable frame gives an invalid result with a reason instead."""
        t0 = time.perf_counter()
        self._check(img)
        sub = img[::8, ::8]
        _, std = cv2.meanStdDev(sub)
        if float(std[0, 0]) < self.cfg.blank_std_threshold:
            return _empty_result(f"blank frame (grey std {float(std[0, 0]):.2f})", stamp_ns, t0)
        cam, lay, dcfg = self.camera, self.layout, self.cfg.dots
        roi = self._roi if self.cfg.use_roi else None
        t = self._lap("check", t0)
        contour = detect_contour(img, self.cfg.contour, roi)
        t = self._lap("contour", t)
        blobs = self.detect_blobs(img, roi)
        t = self._lap("blobs", t)
        lm_sel = blobs.is_landmark
        lm_floor = cam.px_to_floor(blobs.centres_px[lm_sel])
        reg = register_landmarks(lm_floor, lay, dcfg, self._pose)
        t = self._lap("registration", t)
        if reg.pose is None and roi is not None:   # lost the sole out of the region: full frame
            roi = None
            contour = detect_contour(img, self.cfg.contour, None)
            t = self._lap("contour", t)
            blobs = self.detect_blobs(img, None)
            t = self._lap("blobs", t)
            lm_sel = blobs.is_landmark
            lm_floor = cam.px_to_floor(blobs.centres_px[lm_sel])
            reg = register_landmarks(lm_floor, lay, dcfg, self._pose)
            t = self._lap("registration", t)
        contour_floor = cam.px_to_floor(contour.polygon_px) if contour.valid else np.zeros((0, 2))
        pose = reg.pose
        if pose is not None and len(contour_floor) >= 3:
            # landmarks outside the contact are not deformed: prefer them for the rigid motion
            outside = ~self._in_polygon(lm_floor[reg.detected_index], contour_floor)
            if outside.sum() >= max(dcfg.min_landmarks, 4):
                pose = rigid_fit(lay.landmarks_m[reg.layout_index[outside]],
                                 lm_floor[reg.detected_index[outside]])
        polygon = contact_frame_polygon(contour_floor, pose if pose is not None else self._pose)
        if pose is None:
            res = _empty_result("landmarks not found" if contour.valid else contour.reason,
                                stamp_ns, t0)
            res.contour, res.contour_floor_m, res.contour_px = polygon, contour_floor, contour.polygon_px
            res.contour_closed = contour.closed
            res.valid = contour.valid
            res.landmarks_found = reg.n_matched
            res.n_blobs = len(blobs.area_px)
            self._roi = None
            self._prev_stamp_ns = stamp_ns
            self._prev_floor[:] = np.nan
            res.process_s = time.perf_counter() - t0
            return res
        t = self._lap("registration", t)
        res = self._dots(blobs, pose, contour_floor, stamp_ns)
        self._lap("dots", t)
        res.contour, res.contour_floor_m, res.contour_px = polygon, contour_floor, contour.polygon_px
        res.contour_closed = contour.closed
        res.landmarks_found = reg.n_matched
        res.valid = True
        res.reason = contour.reason if contour.valid else f"dots only: {contour.reason}"
        self._pose = pose
        self._roi = self._sole_roi(pose)
        res.process_s = time.perf_counter() - t0
        return res

    def _dots(self, blobs: Blobs, pose: Pose, contour_floor: np.ndarray, stamp_ns: int) -> FrameResult:
        cam, lay, dcfg = self.camera, self.layout, self.cfg.dots
        n = lay.n_dots
        ref = transform_points(lay.dots_m, pose)
        pred = transform_points(lay.dots_m + self._disp_shoe, pose)
        pred_px = cam.floor_to_px(pred)
        r = self.dot_radius_px + 1
        in_view = ((pred_px[:, 0] >= r) & (pred_px[:, 0] < cam.width_px - r)
                   & (pred_px[:, 1] >= r) & (pred_px[:, 1] < cam.height_px - r))
        dsel = ~blobs.is_landmark
        det_px = blobs.centres_px[dsel]
        det_m = cam.px_to_floor(det_px)
        gate = dcfg.dot_gate_fraction * lay.params.dot_pitch_m
        li, di = identify_dots(det_m, pred, gate, dcfg.use_numba)
        cur = pred.copy()
        cur_px = pred_px.copy()
        found = np.zeros(n, bool)
        cur[li] = det_m[di]
        cur_px[li] = det_px[di]
        found[li] = True
        keep = found | in_view
        state = np.full(n, DOT_LOST, np.uint8)
        in_contact = (self._in_polygon(cur, contour_floor) if len(contour_floor) >= 3
                      else np.zeros(n, bool))
        state[found & ~in_contact] = DOT_OUTSIDE
        stick_or_slip = found & in_contact
        state[stick_or_slip] = DOT_STICK
        dt = ((stamp_ns - self._prev_stamp_ns) * 1e-9 if self._prev_stamp_ns is not None
              else math.inf)
        if 0 < dt <= dcfg.max_frame_gap_s:
            moved = np.hypot(*(cur - self._prev_floor).T)          # NaN where unknown
            with np.errstate(invalid="ignore"):
                slipping = stick_or_slip & (moved / dt > dcfg.slip_speed_threshold_m_s)
            state[slipping] = DOT_SLIP
        disp = np.where(found[:, None], cur - ref, 0.0)
        # state for the next frame
        disp_shoe = inverse_transform_points(cur, pose) - lay.dots_m
        self._disp_shoe = np.where(found[:, None], disp_shoe, self._disp_shoe)
        self._prev_floor = np.where(found[:, None], cur, np.nan)
        self._prev_stamp_ns = stamp_ns
        n_stick = int(np.count_nonzero(state[keep] == DOT_STICK))
        n_slip = int(np.count_nonzero(state[keep] == DOT_SLIP))
        frac = n_slip / (n_stick + n_slip) if n_stick + n_slip else 0.0
        ids = np.flatnonzero(keep).astype(np.uint32)
        return FrameResult(True, "ok", stamp_ns, ContactPolygon.empty(), np.zeros((0, 2)),
                           np.zeros((0, 2)), False, pose, 0, ids, ref[keep], cur[keep], disp[keep],
                           state[keep], cur_px[keep], frac, len(blobs.area_px), 0.0)
