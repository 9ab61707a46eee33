"""Offline twin of ``contour_extractor``: camera frames in a bag -> contact contour and dot field.

Consumes ``/camera/image_raw`` (sensor_msgs/Image) and ``/camera/image_compressed``
(sensor_msgs/CompressedImage, PNG; the simulator stores frames compressed and possibly
downscaled: a smaller frame of the same aspect is scaled back to the configured camera size,
which costs accuracy) and ``/camera/camera_info`` (used when its size is the configured camera's;
the floor scale follows from the configured floor distance); runs the same
:class:`VisionPipeline` as the node and emits ``/<foot>/contact/contour`` and
``/<foot>/contact/dots`` (rosbags messages) to later stages.

The foot is the one whose ``/<foot>/contour_extractor`` has parameters in the params file (its
``foot``, ``camera.*``, ``vision.*`` and ``layout.*`` are used), else the first foot. Writes
``vision_<foot>.csv`` (one row per frame: ``COLUMNS``). Undecodable frames are counted, dropped.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

import cv2

from shoe_floor_ros.config import config_from_dict, node_params
from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.core.vision.pipeline import (
    DOT_LOST,
    DOT_SLIP,
    DOT_STICK,
    ContourExtractorConfig,
    VisionPipeline,
)
from shoe_floor_ros.core.vision.sole_layout import make_sole_layout
from shoe_floor_ros.msgconv.vision import (
    build_contact_contour,
    build_dot_field,
    camera_from_info,
    compressed_to_numpy,
    image_to_numpy,
    rosbags_vision_types,
)
from shoe_floor_ros.offline.pipeline import Envelope, Stage

COLUMNS = ("t_s", "valid", "reason", "contour_valid", "area_m2", "length_m", "dots", "stick", "slip",
           "lost", "slip_area_fraction", "landmarks", "process_ms")
IMAGE_TOPICS = ("/camera/image_raw", "/camera/image_compressed")


def extractor_config(params: dict[str, dict[str, Any]], foot: str) -> ContourExtractorConfig:
    return config_from_dict(ContourExtractorConfig, node_params(params, f"/{foot}/contour_extractor"))


class VisionStage(Stage):
    name = "vision"

    def __init__(self, foot: str, cfg: Any) -> None:
        super().__init__()
        self.foot = foot
        self.cfg = cfg
        self.pipe = VisionPipeline(cfg.camera, make_sole_layout(cfg.layout), cfg.vision)
        self.inputs = (*IMAGE_TOPICS, "/camera/camera_info")
        self.outputs = (f"/{foot}/contact/contour", f"/{foot}/contact/dots")
        self.types = rosbags_vision_types()
        self.rows: list[list[Any]] = []
        self.frames = self.dropped = self.rescaled = self.valid = self.info_ignored = 0
        self.errors: list[str] = []

    def on_message(self, env: Envelope) -> None:
        msg = env.payload
        if env.topic == "/camera/camera_info":
            try:
                cam = camera_from_info(msg, self.cfg.camera.floor_distance_m)
            except (ValueError, IndexError) as exc:
                self.errors.append(f"camera_info: {exc}")
                return
            base = self.cfg.camera
            if (cam.width_px, cam.height_px) != (base.width_px, base.height_px):
                self.info_ignored += 1   # frames are rescaled to the configured camera instead
            elif cam != self.pipe.camera:
                self.pipe = VisionPipeline(cam, self.pipe.layout, self.cfg.vision)
            return
        stamp_ns = stamp_to_ns(msg.header.stamp)
        try:
            img = (compressed_to_numpy(msg) if env.topic == "/camera/image_compressed"
                   else image_to_numpy(msg))
            cam = self.pipe.camera
            if img.shape != (cam.height_px, cam.width_px):
                h, w = img.shape
                if abs(w * cam.height_px - h * cam.width_px) > max(w, h):
                    raise ValueError(f"frame {w}x{h} does not match the camera aspect")
                img = cv2.resize(img, (cam.width_px, cam.height_px), interpolation=cv2.INTER_LINEAR)
                self.rescaled += 1
            res = self.pipe.process(img, stamp_ns)
        except ValueError as exc:
            self.dropped += 1
            if len(self.errors) < 10:
                self.errors.append(str(exc))
            return
        self.frames += 1
        self.valid += int(res.valid)
        self.emit(self.outputs[0], env.log_time_ns,
                  build_contact_contour(self.types, res, f"{self.foot}_contact"))
        self.emit(self.outputs[1], env.log_time_ns, build_dot_field(self.types, res, "floor"))
        st = res.state
        self.rows.append([f"{stamp_ns / 1e9:.6f}", int(res.valid), res.reason, int(res.contour.valid),
                          f"{res.contour.area_m2:.6e}", f"{res.contour.length_m:.5f}", len(st),
                          int((st == DOT_STICK).sum()), int((st == DOT_SLIP).sum()),
                          int((st == DOT_LOST).sum()), f"{res.slip_area_fraction:.4f}",
                          res.landmarks_found, f"{1e3 * res.process_s:.3f}"])

    def finish(self, out_dir: Path | None) -> dict[str, Any]:
        if out_dir is not None and self.rows:
            with (out_dir / f"vision_{self.foot}.csv").open("w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(COLUMNS)
                w.writerows(self.rows)
        if not self.frames and not self.dropped:
            return {}
        ms = [float(r[-1]) for r in self.rows]
        return {"foot": self.foot, "frames": self.frames, "valid_frames": self.valid,
                "dropped": self.dropped, "rescaled": self.rescaled,
                "mean_process_ms": sum(ms) / len(ms) if ms else 0.0, "errors": self.errors[:3]}


def build(params: dict[str, dict[str, Any]], feet: list[str]) -> list[Stage]:
    if not feet:
        return []
    configured = [f for f in feet if any(k.endswith(f"/{f}/contour_extractor") for k in params)]
    foot = configured[0] if configured else feet[0]
    return [VisionStage(foot, extractor_config(params, foot))]
