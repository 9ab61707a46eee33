"""camera_source: floor camera frames -> ``/camera/image_raw`` (mono8) + latched ``camera_info``.

SFI Sec. 2: 1024x1024 px at 112 fps under the transparent floor, 0.3 mm/px. Sources
(``source``): a device index (``"0"``: ``cv2.VideoCapture(0)``), a video file, a folder of
images (sorted by name, decoded once into memory), or ``synthetic[:N]`` (N frames of a stance
phase from the synthetic renderer, default 56, for demos without a camera). File, folder and
synthetic sources are paced at ``rate_hz`` (``loop`` to repeat); a device is read as fast as it
delivers. Colour frames are
converted to grey. ``header.stamp`` = exposure time on the host clock: the host time just before
the frame was grabbed minus ``exposure_latency_s`` (sensor exposure + read-out latency, config).
Intrinsics, distortion and floor scale come from the ``camera.*`` parameters
(:class:`CameraModel`) and are published once on ``/camera/camera_info`` (transient local).

A frame whose size disagrees with the camera model is counted and dropped. ``max_frames`` > 0
stops after that many frames (prints ``[camera_source] published N`` and exits; so does the end
of a non-looping source); ``wait_subscribers``
holds the stream until that many subscribers are matched. The node sets the Fast DDS SHM profile
(``config/fastdds_shm.xml``) unless ``FASTRTPS_DEFAULT_PROFILES_FILE`` is set.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
import rclpy
from rclpy.node import Node

from shoe_floor_ros.config import ConfigError
from shoe_floor_ros.core.vision.camera_model import CameraModel
from shoe_floor_ros.core.vision.render import walking_sequence
from shoe_floor_ros.msgconv.vision import build_camera_info, image_to_cdr, rclpy_vision_types
from shoe_floor_ros.ros.diagnostics import ERROR, WARN, Diagnostics, Status
from shoe_floor_ros.ros.discovery import wait_matched
from shoe_floor_ros.ros.fastdds_profile import ensure_profile
from shoe_floor_ros.ros.params import declare_config
from shoe_floor_ros.ros.qos import for_topic
from shoe_floor_ros.ros.runner import run_node

IMAGE_EXT = (".png", ".pgm", ".tif", ".tiff", ".bmp", ".jpg", ".jpeg")


@dataclass
class CameraSourceConfig:
    source: str = ""                    # device index, video file, image folder, synthetic[:N]
    rate_hz: float = 112.0              # pacing of file / folder sources
    loop: bool = True
    max_frames: int = 0                 # 0 = endless
    wait_subscribers: int = 0
    exposure_latency_s: float = 0.0
    frame_id: str = "camera_optical"
    diagnostics_period_s: float = 1.0
    camera: CameraModel = field(default_factory=CameraModel)

    def __post_init__(self) -> None:
        if not self.source:
            raise ValueError("source is empty: give a device index, a video file or an image folder")
        if not (np.isfinite(self.rate_hz) and self.rate_hz > 0):
            raise ValueError(f"rate_hz must be > 0, got {self.rate_hz}")


class FrameReader:
    """Frames from a device, a video file or an image folder (no rclpy; used by tests too)."""

    def __init__(self, source: str, loop: bool) -> None:
        self.loop = loop
        self.is_device = source.isdigit()
        self._frames: list[np.ndarray] | None = None
        self._i = 0
        self._cap: cv2.VideoCapture | None = None
        p = Path(source)
        if source.startswith("synthetic"):   # "synthetic" or "synthetic:N": rendered stance phase
            n = int(source.split(":", 1)[1]) if ":" in source else 56
            self._frames = [img for img, _ in walking_sequence(max(n, 2))]
        elif p.is_dir():
            files = sorted(f for f in p.iterdir() if f.suffix.lower() in IMAGE_EXT)
            if not files:
                raise ConfigError(f"camera source {source}: no images ({', '.join(IMAGE_EXT)})")
            self._frames = [self._grey(cv2.imread(str(f), cv2.IMREAD_UNCHANGED), f) for f in files]
        elif self.is_device or p.is_file():
            self._source = int(source) if self.is_device else str(p)
            self._cap = cv2.VideoCapture(self._source)
            if not self._cap.isOpened():
                raise ConfigError(f"camera source {source!r} could not be opened by OpenCV")
        else:
            raise ConfigError(f"camera source {source!r}: not a device index, file or folder")

    @staticmethod
    def _grey(img: np.ndarray | None, where: object) -> np.ndarray:
        if img is None:
            raise ConfigError(f"camera source: {where} could not be decoded")
        if img.ndim == 3:
            img = cv2.cvtColor(img, cv2.COLOR_BGRA2GRAY if img.shape[2] == 4 else cv2.COLOR_BGR2GRAY)
        if img.dtype != np.uint8:
            img = cv2.convertScaleAbs(img, alpha=255.0 / max(float(img.max()), 1.0))
        return np.ascontiguousarray(img)

    def read(self) -> np.ndarray | None:
        """Next frame, or None at the end of a non-looping source."""
        if self._frames is not None:
            if self._i >= len(self._frames):
                if not self.loop:
                    return None
                self._i = 0
            f = self._frames[self._i]
            self._i += 1
            return f
        assert self._cap is not None
        ok, img = self._cap.read()
        if not ok and self.loop and not self.is_device:
            self._cap.set(cv2.CAP_PROP_POS_FRAMES, 0)
            ok, img = self._cap.read()
        return self._grey(img, "frame") if ok else None

    def close(self) -> None:
        if self._cap is not None:
            self._cap.release()


class CameraSource(Node):
    def __init__(self, node_name: str = "camera_source", namespace: str = "") -> None:
        super().__init__(node_name, namespace=namespace)
        self.cfg = declare_config(self, CameraSourceConfig)
        self.types = rclpy_vision_types()
        self.reader = FrameReader(self.cfg.source, self.cfg.loop)
        self.pub = self.create_publisher(self.types.Image, "/camera/image_raw",
                                         for_topic("/camera/image_raw"))
        self.info_pub = self.create_publisher(self.types.CameraInfo, "/camera/camera_info",
                                              for_topic("/camera/camera_info"))
        self.info_pub.publish(build_camera_info(self.types, self.cfg.camera, time.time_ns(),
                                                self.cfg.frame_id))
        self.published = 0
        self.dropped_size = 0
        self._last_pub = time.monotonic()
        self._rate = (time.monotonic(), 0, 0.0)
        self.diag = Diagnostics(self, self.cfg.diagnostics_period_s, hardware_id="floor camera")
        self.diag.add("camera", self._diag)
        self._stop = threading.Event()
        self.finished = False
        self._thread = threading.Thread(target=self._run, name="camera_source", daemon=True)
        self._thread.start()
        print(f"[camera_source] {self.get_fully_qualified_name()} source={self.cfg.source} "
              f"rate_hz={self.cfg.rate_hz}", flush=True)

    def _run(self) -> None:
        cam = self.cfg.camera
        if self.cfg.wait_subscribers > 0:
            wait_matched(lambda: [self.pub.get_subscription_count()], self.cfg.wait_subscribers,
                         float("inf"), self._stop)
        period = 1.0 / self.cfg.rate_hz
        next_t = time.monotonic()
        while not self._stop.is_set():
            if not self.reader.is_device:
                delay = next_t - time.monotonic()
                if delay > 0:
                    self._stop.wait(delay)
                next_t = max(next_t + period, time.monotonic() - period)
            stamp_ns = time.time_ns() - int(self.cfg.exposure_latency_s * 1e9)
            img = self.reader.read()
            if img is None:
                break
            if img.shape != (cam.height_px, cam.width_px):
                self.dropped_size += 1
                continue
            try:
                # serialized here (rosbags CDR, ~0.1 ms): an rclpy message costs ~1 ms per frame
                self.pub.publish(image_to_cdr(img, stamp_ns, self.cfg.frame_id))
            except Exception:  # rclpy raises RCLError once Ctrl-C has shut the context down
                if rclpy.ok():
                    raise
                break
            self.published += 1
            self._last_pub = time.monotonic()
            if 0 < self.cfg.max_frames <= self.published:
                break
        self.finished = True
        print(f"[camera_source] published {self.published} dropped_size={self.dropped_size}",
              flush=True)
        if not self._stop.is_set():
            # the stream ended (max_frames / end of file): let DDS drain, then end the process
            self._stop.wait(0.5)
            rclpy.try_shutdown()

    def _diag(self, st: Status) -> None:
        t0, n0, _ = self._rate
        now = time.monotonic()
        rate = (self.published - n0) / max(now - t0, 1e-9)
        self._rate = (now, self.published, rate)
        st.set("published", self.published)
        st.set("rate_hz", rate)
        st.set("dropped_wrong_size", self.dropped_size)
        if self.dropped_size:
            st.worst(WARN, "frames of the wrong size dropped")
        if not self.finished and now - self._last_pub > 1.0:
            st.worst(ERROR, "no frame for > 1 s")

    def close(self) -> None:
        self._stop.set()
        self._thread.join(2.0)
        self.reader.close()


NODE_CLASS = CameraSource


def main() -> int:
    ensure_profile()
    return run_node(CameraSource)


if __name__ == "__main__":
    raise SystemExit(main())
