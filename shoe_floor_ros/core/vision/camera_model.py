"""Floor camera model: intrinsics, lens distortion, floor-plane scale (SFI Sec. 2, Fig. 2).

The camera looks up through the transparent floor: 1024x1024 px over 350x350 mm, 0.3 mm/px,
lens distortion error about 0.07 mm. Pixels are mapped to the floor plane by a pinhole model with
OpenCV's radial/tangential distortion (k1, k2, p1, p2, k3). The floor plane is at distance
``D = scale_m_per_px * fx_px`` from the optical centre, so an ideal (undistorted) pixel
``(u, v)`` is the floor point ``X = (u - cx) * D / fx``, ``Y = (v - cy) * D / fy``.

Frames (docs/topics.md): ``floor`` has its origin at the principal point on the floor plane,
x along image columns (the walkway), y along image rows, z up; ``camera_optical`` has z up through
the floor and x, y along columns, rows, so the two differ only by the translation D along z.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import cv2
import numpy as np

from shoe_floor_ros.core import checks
from shoe_floor_ros.core.vision.vision_numba import project_floor_points_nb

# lens error ~0.07 mm = 0.23 px in the image corners at fx = 2000 px (SFI Sec. 2)
DEFAULT_DISTORTION: tuple[float, ...] = (0.0025, 0.0, 0.0, 0.0, 0.0)
_ZERO3 = np.zeros(3)                         # rvec = tvec = 0: the points are in the camera frame
_UNDISTORT_CRITERIA = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 20, 1e-9)


@dataclass
class CameraModel:
    """Intrinsics + distortion + floor scale. All pixel quantities in px, floor in metres."""

    width_px: int = 1024
    height_px: int = 1024
    fx_px: float = 2000.0
    fy_px: float = 2000.0
    cx_px: float = 511.5
    cy_px: float = 511.5
    distortion: tuple[float, ...] = field(default_factory=lambda: DEFAULT_DISTORTION)
    scale_m_per_px: float = 0.3e-3

    def __post_init__(self) -> None:
        if self.width_px <= 0 or self.height_px <= 0:
            raise ValueError(f"image size must be > 0, got {self.width_px}x{self.height_px}")
        checks.positive(self, "fx_px", "fy_px", "scale_m_per_px")
        self.distortion = tuple(float(d) for d in self.distortion)
        if len(self.distortion) not in (4, 5, 8) or not all(np.isfinite(self.distortion)):
            raise ValueError(f"distortion must be 4, 5 or 8 finite OpenCV coefficients, got "
                             f"{self.distortion}")

    # ----- matrices
    @property
    def camera_matrix(self) -> np.ndarray:
        return np.array([[self.fx_px, 0.0, self.cx_px], [0.0, self.fy_px, self.cy_px],
                         [0.0, 0.0, 1.0]])

    @property
    def dist(self) -> np.ndarray:
        return np.asarray(self.distortion, dtype=np.float64)

    def _k14(self) -> np.ndarray:
        """The distortion coefficients zero-padded to OpenCV's 14."""
        k = np.zeros(14)
        k[: len(self.distortion)] = self.distortion
        return k

    def _k_dist(self) -> tuple[np.ndarray, np.ndarray]:
        """(camera_matrix, dist) built once per intrinsics (the per-point calls run per frame)."""
        key = (self.fx_px, self.fy_px, self.cx_px, self.cy_px, self.distortion)
        cached = self.__dict__.get("_k_dist_cache")
        if cached is None or cached[0] != key:
            cached = (key, self.camera_matrix, self.dist)
            self.__dict__["_k_dist_cache"] = cached
        return cached[1], cached[2]

    @property
    def floor_distance_m(self) -> float:
        """D: optical centre to floor plane [m] (in pixel-consistent units)."""
        return self.scale_m_per_px * self.fx_px

    # ----- points
    def floor_to_px(self, xy_m: np.ndarray, use_opencv: bool = False) -> np.ndarray:
        """Floor points (N, 2) [m] -> distorted image points (N, 2) [px]: OpenCV's projection
        in numba (:func:`.vision_numba.project_floor_points_nb`, bit-equal to
        ``cv2.projectPoints``, which ``use_opencv`` calls)."""
        xy = np.asarray(xy_m, dtype=np.float64).reshape(-1, 2)
        if len(xy) == 0:
            return np.zeros((0, 2))
        d = self.floor_distance_m
        if not use_opencv:
            px: np.ndarray = project_floor_points_nb(np.ascontiguousarray(xy), d, self.fx_px,
                                                     self.fy_px, self.cx_px, self.cy_px,
                                                     self._k14())
            return px
        obj = np.empty((len(xy), 3))
        obj[:, :2] = xy / d
        obj[:, 2] = 1.0
        k, dist = self._k_dist()
        px, _ = cv2.projectPoints(obj.reshape(-1, 1, 3), _ZERO3, _ZERO3, k, dist)
        return px.reshape(-1, 2)

    def px_to_floor(self, uv_px: np.ndarray) -> np.ndarray:
        """Distorted image points (N, 2) [px] -> floor points (N, 2) [m] (OpenCV undistortion)."""
        uv = np.asarray(uv_px, dtype=np.float64).reshape(-1, 2)
        if len(uv) == 0:
            return np.zeros((0, 2))
        if any(self.distortion):
            k, dist = self._k_dist()
            n = cv2.undistortPoints(uv.reshape(-1, 1, 2), k, dist, criteria=_UNDISTORT_CRITERIA
                                    ).reshape(-1, 2)
        else:
            n = np.column_stack([(uv[:, 0] - self.cx_px) / self.fx_px,
                                 (uv[:, 1] - self.cy_px) / self.fy_px])
        d = self.floor_distance_m
        return n * d

    def px_per_m(self) -> float:
        return 1.0 / self.scale_m_per_px

    # ----- images
    @cached_property
    def _undistort_maps(self) -> tuple[np.ndarray, np.ndarray]:
        return cv2.initUndistortRectifyMap(self.camera_matrix, self.dist, None, self.camera_matrix,
                                           (self.width_px, self.height_px), cv2.CV_16SC2)

    def undistort_image(self, img: np.ndarray) -> np.ndarray:
        """An ideal pinhole image (same K) from a distorted one (cv2.remap, maps cached)."""
        m1, m2 = self._undistort_maps
        return cv2.remap(img, m1, m2, cv2.INTER_LINEAR)

    def to_camera_info_fields(self) -> dict[str, Any]:
        """Fields of a sensor_msgs/CameraInfo (plumb_bob / rational_polynomial)."""
        k = self.camera_matrix
        p = np.hstack([k, np.zeros((3, 1))])
        return {"width": self.width_px, "height": self.height_px,
                "distortion_model": "rational_polynomial" if len(self.distortion) == 8 else "plumb_bob",
                "d": list(self.distortion), "k": k.ravel().tolist(),
                "r": np.eye(3).ravel().tolist(), "p": p.ravel().tolist()}
