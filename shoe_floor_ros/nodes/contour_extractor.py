"""contour_extractor: ``/camera/image_raw`` -> contact contour, dot field and markers of a foot.

Seed 000 Sec. 2, Figs. 2(d), 6, 10. A thin adapter over
:class:`shoe_floor_ros.core.vision.pipeline.VisionPipeline` (laser contour, landmark
registration, dot identification, deformation, stick/slip). Publishes, relative to the node's
namespace (the foot, e.g. ``/left``):

- ``contact/contour`` (ContactContour, frame ``<foot>_contact``) every frame,
- ``contact/dots`` (DotField, frame ``floor``) every frame,
- ``contact/markers`` (MarkerArray, frame ``floor``) at ``markers_rate_hz`` (RViz / Foxglove).

Stamps = the image's stamp (exposure time). ``/camera/camera_info``, when received, replaces the
configured intrinsics and distortion (the floor scale follows from the configured floor distance
D = ``camera.scale_m_per_px`` x ``camera.fx_px`` as D / fx). A
malformed image (encoding, size) is counted and dropped; an unmeasurable frame (blank, no laser,
landmarks not found) is published with ``valid = false`` and zeros. /diagnostics: frames,
dropped, invalid, frame gaps (lost images by stamp), processing time. Parameters:
ContourExtractorConfig (``vision.contour.*``, ``vision.dots.*``, ``camera.*``, ``layout.*``).
"""

from __future__ import annotations

import time
from typing import Any

from rclpy.node import Node

from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.core.vision.pipeline import ContourExtractorConfig, VisionPipeline
from shoe_floor_ros.core.vision.sole_layout import make_sole_layout
from shoe_floor_ros.msgconv.vision import (
    build_contact_contour,
    build_dot_field,
    build_markers,
    camera_from_info,
    image_to_numpy,
    rclpy_vision_types,
)
from shoe_floor_ros.ros.diagnostics import WARN, Diagnostics, Status
from shoe_floor_ros.ros.fastdds_profile import ensure_profile
from shoe_floor_ros.ros.malformed import DECODE_ERRORS, MalformedInput
from shoe_floor_ros.ros.params import declare_config
from shoe_floor_ros.ros.qos import for_topic
from shoe_floor_ros.ros.runner import run_node


class ContourExtractor(Node):
    def __init__(self, node_name: str = "contour_extractor", namespace: str = "") -> None:
        super().__init__(node_name, namespace=namespace)
        self.cfg = declare_config(self, ContourExtractorConfig)
        self.types = t = rclpy_vision_types()
        self.pipe = VisionPipeline(self.cfg.camera, make_sole_layout(self.cfg.layout), self.cfg.vision)
        self.pub_contour = self.create_publisher(t.ContactContour, "contact/contour",
                                                 for_topic("contact/contour"))
        self.pub_dots = self.create_publisher(t.DotField, "contact/dots", for_topic("contact/dots"))
        self.pub_markers = self.create_publisher(t.MarkerArray, "contact/markers",
                                                 for_topic("contact/markers"))
        self.create_subscription(t.Image, "/camera/image_raw", self._on_image,
                                 for_topic("/camera/image_raw"))
        if self.cfg.use_camera_info:
            self.create_subscription(t.CameraInfo, "/camera/camera_info", self._on_info,
                                     for_topic("/camera/camera_info"))
        self.contact_frame = f"{self.cfg.foot}_contact"
        self.frames = self.invalid = self.gaps = 0
        self.bad = MalformedInput(self.get_logger())
        self.proc_s_sum = 0.0
        self._last_stamp_ns: int | None = None
        self._last_marker = 0.0
        self.diag = Diagnostics(self, self.cfg.diagnostics_period_s, hardware_id="floor camera")
        self.diag.add("contour_extractor", self._diag)
        print(f"[contour_extractor] {self.get_fully_qualified_name()} ready "
              f"({self.pipe.layout.n_dots} dots, {len(self.pipe.layout.landmarks_m)} landmarks)",
              flush=True)

    def _on_info(self, msg: Any) -> None:
        try:
            cam = camera_from_info(msg, self.cfg.camera.floor_distance_m)
        except DECODE_ERRORS as exc:
            self.bad.drop("/camera/camera_info", exc)
            return
        if cam != self.pipe.camera:
            self.pipe = VisionPipeline(cam, self.pipe.layout, self.cfg.vision)
            print(f"[contour_extractor] camera model from camera_info: fx={cam.fx_px:.1f} "
                  f"d={cam.distortion}", flush=True)

    def _on_image(self, msg: Any) -> None:
        try:
            stamp_ns = stamp_to_ns(msg.header.stamp)
            img = image_to_numpy(msg)
            res = self.pipe.process(img, stamp_ns)
        except DECODE_ERRORS as exc:
            self.bad.drop("/camera/image_raw", exc)
            return
        self.frames += 1
        self.proc_s_sum += res.process_s
        if self._last_stamp_ns is not None and self.cfg.frame_rate_hz > 0:
            gap = (stamp_ns - self._last_stamp_ns) * 1e-9 * self.cfg.frame_rate_hz
            if gap > 1.5:
                self.gaps += round(gap) - 1
        self._last_stamp_ns = stamp_ns
        if not res.valid:
            self.invalid += 1
        self.pub_contour.publish(build_contact_contour(self.types, res, self.contact_frame))
        self.pub_dots.publish(build_dot_field(self.types, res, "floor"))
        now = time.monotonic()
        if self.cfg.markers_rate_hz > 0 and now - self._last_marker >= 1.0 / self.cfg.markers_rate_hz:
            self._last_marker = now
            self.pub_markers.publish(build_markers(self.types, res, "floor", ns=self.cfg.foot))

    def _diag(self, st: Status) -> None:
        st.set("frames", self.frames)
        st.set("dropped_malformed", self.bad.count)
        st.set("invalid_frames", self.invalid)
        st.set("missing_frames_by_stamp", self.gaps)
        st.set("mean_process_ms", 1e3 * self.proc_s_sum / max(self.frames, 1))
        if self.bad.count:
            st.worst(WARN, f"{self.bad.count} malformed messages dropped, last: {self.bad.last_error}")

    def close(self) -> None:
        print(f"[contour_extractor] frames={self.frames} dropped={self.bad.count} "
              f"invalid={self.invalid} missing={self.gaps} "
              f"mean_process_ms={1e3 * self.proc_s_sum / max(self.frames, 1):.2f}", flush=True)


NODE_CLASS = ContourExtractor


def main() -> int:
    ensure_profile()
    return run_node(ContourExtractor)


if __name__ == "__main__":
    raise SystemExit(main())
