"""Sensor wrench -> shoe frame, and the sum of both sensors (the ground reaction on the shoe,
SFI Sec. 2 and Sec. 4: RCOF = shear / normal of the total force).

A sensor at position p with orientation R (sensor axes in the shoe frame) measuring (F_s, T_s) about
its own origin gives, about the shoe-frame origin: F = R F_s, T = R T_s + p x (R F_s).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

Vec6 = tuple[float, float, float, float, float, float]


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll): fixed-axis roll, pitch, yaw (REP 103, URDF ``rpy``)."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


@dataclass
class SensorPose:
    position_m: tuple[float, ...] = (0.0, 0.0, 0.0)     # 3 values (checked in __post_init__)
    rpy_rad: tuple[float, ...] = (0.0, 0.0, 0.0)  # fixed-axis roll, pitch, yaw (REP 103), 3 values
    _r: list[list[float]] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if len(self.position_m) != 3 or len(self.rpy_rad) != 3:
            raise ValueError("sensor pose needs position_m (3) and rpy_rad (3)")
        if not np.all(np.isfinite(self.position_m)) or not np.all(np.isfinite(self.rpy_rad)):
            raise ValueError("sensor pose must be finite")
        self._r = rpy_matrix(*self.rpy_rad).tolist()

    def to_shoe(self, w: Sequence[float]) -> Vec6:
        r, (px, py, pz) = self._r, self.position_m
        fx = r[0][0] * w[0] + r[0][1] * w[1] + r[0][2] * w[2]
        fy = r[1][0] * w[0] + r[1][1] * w[1] + r[1][2] * w[2]
        fz = r[2][0] * w[0] + r[2][1] * w[1] + r[2][2] * w[2]
        tx = r[0][0] * w[3] + r[0][1] * w[4] + r[0][2] * w[5] + py * fz - pz * fy
        ty = r[1][0] * w[3] + r[1][1] * w[4] + r[1][2] * w[5] + pz * fx - px * fz
        tz = r[2][0] * w[3] + r[2][1] * w[4] + r[2][2] * w[5] + px * fy - py * fx
        return (fx, fy, fz, tx, ty, tz)

    def from_shoe(self, w: Sequence[float]) -> Vec6:
        """Inverse of :meth:`to_shoe` (emulators split a shoe-frame wrench per sensor)."""
        r = np.asarray(self._r)
        f = np.asarray(w[:3], dtype=float)
        t = np.asarray(w[3:], dtype=float) - np.cross(self.position_m, f)
        return tuple(np.concatenate([r.T @ f, r.T @ t]).tolist())


def sum_wrenches(parts: Sequence[Sequence[float]]) -> Vec6:
    s = [sum(p[i] for p in parts) for i in range(6)]
    return (s[0], s[1], s[2], s[3], s[4], s[5])


def center_of_pressure(w: Sequence[float], min_fz_n: float = 1.0) -> tuple[float, float] | None:
    """COP on the sole plane z = 0 of the shoe frame: x = -Ty/Fz, y = Tx/Fz (None when unloaded)."""
    if w[2] < min_fz_n:
        return None
    return (-w[4] / w[2], w[3] / w[2])
