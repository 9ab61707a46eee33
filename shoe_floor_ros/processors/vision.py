"""Vision processor: floor camera frames -> contact contour and dot field of one foot.

SFI Sec. 2, Figs. 2(d), 6, 10 through :class:`~shoe_floor_ros.core.vision.pipeline.VisionPipeline`
(laser contour, landmark registration, dot identification, deformation, stick/slip). Inputs:
``/camera/image_raw`` (and, offline, ``/camera/image_compressed``: PNG frames the simulator may
store downscaled; offline, a frame of the camera's aspect but another size is scaled to the
configured camera, which costs accuracy; live, a frame not of the camera's size is malformed)
and ``/camera/camera_info`` (when ``use_camera_info``; used when its size is the configured
camera's, the floor scale following from the configured floor distance).
Outputs, stamped with the image's stamp: ``contact/contour`` (frame ``<foot>_contact``),
``contact/dots`` (frame ``floor``) and, live, ``contact/markers`` at ``markers_rate_hz``. An
unmeasurable frame (blank, no laser, landmarks not found) is published ``valid = false``.
"""

from __future__ import annotations

import time
from typing import Any

import cv2
import numpy as np

from shoe_floor_ros.core.interfaces import ContactPolygon, Stamped
from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.core.vision.camera_model import CameraModel
from shoe_floor_ros.core.vision.pipeline import ContourExtractorConfig, FrameResult, VisionPipeline
from shoe_floor_ros.core.vision.sole_layout import make_sole_layout
from shoe_floor_ros.msgconv.vision import (
    build_contact_contour,
    build_dot_field,
    build_markers,
    camera_from_info,
    compressed_to_numpy,
    image_from_cdr,
    image_to_numpy,
    published_contour,
    published_slip_fraction,
    rclpy_vision_types,
    rosbags_vision_types,
)
from shoe_floor_ros.processors.base import DECODE_ERRORS, Health, Output, Processor

RAW, COMPRESSED, INFO = "/camera/image_raw", "/camera/image_compressed", "/camera/camera_info"
CONTOUR, DOTS, MARKERS = "contact/contour", "contact/dots", "contact/markers"


class VisionProcessor(Processor):
    node_name = "contour_extractor"
    diag_name = "contour_extractor"
    config_class = ContourExtractorConfig

    def __init__(self, cfg: ContourExtractorConfig, foot: str, live: bool = True) -> None:
        super().__init__(cfg, foot, live)
        self.cfg = cfg
        self.types = rclpy_vision_types() if live else rosbags_vision_types()
        self.pipe = VisionPipeline(cfg.camera, make_sole_layout(cfg.layout), cfg.vision)
        self.decoders = {RAW: self._decode_raw}
        if live:     # frames taken serialized: decoded as a view of the bytes (no copy)
            self.decoders[RAW] = self._decode_raw_cdr
            self.raw_inputs = frozenset({RAW})
        if live:     # the newest frames, not a backlog (the recorder keeps its own queue)
            if (not isinstance(cfg.image_queue_depth, int) or isinstance(cfg.image_queue_depth, bool)
                    or cfg.image_queue_depth < 1):
                raise ValueError(f"image_queue_depth must be an integer >= 1, got "
                                 f"{cfg.image_queue_depth!r}")
            self.queue_depth = {RAW: cfg.image_queue_depth}
        if not live:
            self.decoders[COMPRESSED] = self._decode_compressed
        if cfg.use_camera_info:
            self.decoders[INFO] = self._decode_info
        self.outputs = (CONTOUR, DOTS, MARKERS) if live else (CONTOUR, DOTS)
        self.contact_frame = f"{foot}_contact"
        self.frames = self.invalid = self.gaps = self.rescaled = self.info_ignored = 0
        self.arrived = self.decimated = 0
        if cfg.frame_decimation < 1:
            raise ValueError(f"frame_decimation must be >= 1, got {cfg.frame_decimation}")
        if not cfg.max_frame_lag_s >= 0:
            raise ValueError(f"max_frame_lag_s must be >= 0, got {cfg.max_frame_lag_s}")
        if live and cfg.max_frame_lag_s > 0:  # a frame that waited longer: its contour would
            self.max_queue_wait_s = {RAW: cfg.max_frame_lag_s}   # be too old to use
        if (not isinstance(cfg.opencv_threads, int) or isinstance(cfg.opencv_threads, bool)
                or cfg.opencv_threads < 0):
            raise ValueError(f"opencv_threads must be an integer >= 0, got {cfg.opencv_threads!r}")
        if cfg.opencv_threads:
            # the frame's OpenCV calls are small (~0.1 ms): a second worker thread costs more
            # CPU than it saves and competes with the other stages / the alert chain's core
            cv2.setNumThreads(cfg.opencv_threads)
        self.process_s = 0.0
        self._stale_since_frame = 0     # frames skipped as stale since the last one stepped
        self._last_stamp_ns: int | None = None
        self._last_marker = 0.0

    # ------------------------------------------------------------------ decode
    def _fit(self, stamp_ns: int, img: np.ndarray) -> Stamped[np.ndarray]:
        cam = self.pipe.camera
        if img.shape != (cam.height_px, cam.width_px) and not self.live:
            h, w = img.shape
            if abs(w * cam.height_px - h * cam.width_px) > max(w, h):
                raise ValueError(f"frame {w}x{h} does not match the camera aspect")
            img = cv2.resize(img, (cam.width_px, cam.height_px), interpolation=cv2.INTER_LINEAR)
            self.rescaled += 1
        return Stamped(stamp_ns, img)

    def _decode_raw(self, msg: Any) -> Stamped[np.ndarray]:
        return self._fit(stamp_to_ns(msg.header.stamp), image_to_numpy(msg))

    def _decode_raw_cdr(self, raw: bytes) -> Stamped[np.ndarray]:
        return self._decode_raw(image_from_cdr(raw))

    def _decode_compressed(self, msg: Any) -> Stamped[np.ndarray]:
        return self._fit(stamp_to_ns(msg.header.stamp), compressed_to_numpy(msg))

    def _decode_info(self, msg: Any) -> CameraModel:
        return camera_from_info(msg, self.cfg.camera.floor_distance_m)

    # ------------------------------------------------------------------ step
    def step(self, topic: str, value: Any, now_ns: int | None) -> list[Output]:
        if topic == INFO:
            self._use_camera(value)
            return []
        frame: Stamped[np.ndarray] = value
        # frames that never arrived, by stamp gaps (decimated ones did arrive)
        if self._last_stamp_ns is not None and self.cfg.frame_rate_hz > 0:
            gap = (frame.stamp_ns - self._last_stamp_ns) * 1e-9 * self.cfg.frame_rate_hz
            if gap > 1.5:         # frames skipped as stale since did arrive: not missing
                self.gaps += max(round(gap) - 1 - self._stale_since_frame, 0)
        self._stale_since_frame = 0
        self._last_stamp_ns = frame.stamp_ns
        self.arrived += 1
        if (self.arrived - 1) % self.cfg.frame_decimation:   # explicit decimation (reported)
            self.decimated += 1
            return []
        try:
            res = self.pipe.process(frame.value, frame.stamp_ns)
        except DECODE_ERRORS as exc:       # an image the pipeline cannot take: malformed
            self.drop(topic, exc)
            return []
        self.frames += 1
        self.process_s += res.process_s
        if not res.valid:
            self.invalid += 1
        out: list[Output] = [(CONTOUR, res), (DOTS, res)]
        if self.live and self.cfg.markers_rate_hz > 0:
            now = time.monotonic()
            if now - self._last_marker >= 1.0 / self.cfg.markers_rate_hz:
                self._last_marker = now
                out.append((MARKERS, res))
        return out

    def skip_stale(self, topic: str, waited_s: float) -> None:
        super().skip_stale(topic, waited_s)
        self._stale_since_frame += 1

    def _use_camera(self, cam: CameraModel) -> None:
        base = self.cfg.camera
        if (cam.width_px, cam.height_px) != (base.width_px, base.height_px):
            self.info_ignored += 1   # frames are rescaled to the configured camera instead
        elif cam != self.pipe.camera:
            self.pipe = VisionPipeline(cam, self.pipe.layout, self.cfg.vision)
            self.log(f"camera model from camera_info: fx={cam.fx_px:.1f} d={cam.distortion}")

    # ------------------------------------------------------------------ encode
    def encode(self, topic: str, out: FrameResult, now_ns: int | None) -> Any:
        if topic == CONTOUR:
            return build_contact_contour(self.types, out, self.contact_frame)
        if topic == DOTS:
            return build_dot_field(self.types, out, "floor")
        return build_markers(self.types, out, "floor", ns=self.foot)

    def handoff(self, topic: str, out: FrameResult) -> Stamped[ContactPolygon | float | None]:
        if topic == CONTOUR:
            return Stamped(out.stamp_ns, published_contour(out))
        return Stamped(out.stamp_ns, published_slip_fraction(out))

    # ------------------------------------------------------------------ reporting
    def mean_process_ms(self) -> float:
        return 1e3 * self.process_s / max(self.frames, 1)

    def health(self) -> Health:
        h = Health({"frames": self.frames, "dropped_malformed": self.malformed.count,
                    "invalid_frames": self.invalid, "missing_frames_by_stamp": self.gaps,
                    "decimated_frames": self.decimated,
                    "stale_frames_skipped": self.stale,
                    "frame_decimation": self.cfg.frame_decimation,
                    "mean_process_ms": self.mean_process_ms()})
        if self.malformed.count:
            h.warning = (f"{self.malformed.count} malformed messages dropped, last: "
                         f"{self.malformed.last_error}")
        elif self.stale > self.frames:
            h.warning = (f"{self.stale} frames skipped as stale against {self.frames} processed: "
                         "the extractor does not keep up with the camera")
        return h

    def banner(self) -> str:
        return (f"ready ({self.pipe.layout.n_dots} dots, "
                f"{len(self.pipe.layout.landmarks_m)} landmarks)")

    def close(self) -> str | None:
        return (f"frames={self.frames} dropped={self.malformed.count} invalid={self.invalid} "
                f"missing={self.gaps} stale={self.stale} "
                f"mean_process_ms={self.mean_process_ms():.2f}")
