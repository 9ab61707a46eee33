"""PSECR unit calibration raw -> N, and saturated / dead flags (SFI Sec. 2: each unit was
calibrated against a reference F/T sensor on a linear stage).

``force_i = gain_i * interp(raw_i - offset_raw_i; curve_raw, curve_force_n)``: one monotone curve
shape (conductive rubber is non-linear, stiffening with load) scaled per unit. A unit is
*saturated* when raw >= ``saturation_raw`` (the ADC or the rubber is at its limit: the true force
is unknown), *dead* when raw <= ``dead_raw_max`` (open circuit: an unloaded live unit reads its
offset, well above 0) or when listed in ``dead_units``. Flagged units publish force 0 (msg contract).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

STATUS_OK = 0
STATUS_SATURATED = 1
STATUS_DEAD = 2
STATUS_INVALID = 4

# 12-bit ADC, F = 80 N (raw / 3900)^1.5 above the unloaded offset
DEFAULT_CURVE_RAW = (0.0, 250.0, 500.0, 1000.0, 1500.0, 2000.0, 2500.0, 3000.0, 3500.0, 3900.0)
DEFAULT_CURVE_FORCE_N = (0.0, 1.298, 3.672, 10.387, 19.082, 29.379, 41.059, 53.973, 68.014, 80.0)


@dataclass
class PsecrCalibration:
    n_units: int = 32
    curve_raw: tuple[float, ...] = DEFAULT_CURVE_RAW
    curve_force_n: tuple[float, ...] = DEFAULT_CURVE_FORCE_N
    unit_gain: tuple[float, ...] = (1.0,) * 32
    unit_offset_raw: tuple[float, ...] = (100.0,) * 32
    saturation_raw: float = 4000.0
    dead_raw_max: float = 5.0
    dead_units: tuple[int, ...] = (-1,)  # unit indices known dead (-1 = none; ROS lists need a type)
    _cr: np.ndarray = field(init=False, repr=False)
    _cf: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        cr, cf = np.asarray(self.curve_raw, float), np.asarray(self.curve_force_n, float)
        if cr.size < 2 or cr.size != cf.size:
            raise ValueError("curve_raw and curve_force_n need the same length >= 2")
        if not (np.all(np.diff(cr) > 0) and np.all(np.diff(cf) >= 0)):
            raise ValueError("calibration curve must be increasing in raw and non-decreasing in force")
        if not (np.all(np.isfinite(cr)) and np.all(np.isfinite(cf))):
            raise ValueError("calibration curve must be finite")
        for name in ("unit_gain", "unit_offset_raw"):
            v = np.asarray(getattr(self, name), float)
            if v.size != self.n_units or not np.all(np.isfinite(v)):
                raise ValueError(f"{name} needs {self.n_units} finite values, got {v.size}")
        self._cr, self._cf = cr, cf
        self._gain = np.asarray(self.unit_gain, float)
        self._offset = np.asarray(self.unit_offset_raw, float)
        self._dead = np.zeros(self.n_units, bool)
        for i in self.dead_units:
            if 0 <= i < self.n_units:
                self._dead[i] = True

    def apply(self, raw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(force_n, status) of one frame; force is 0 where status != OK."""
        raw = np.asarray(raw, float)
        force = self._gain * np.interp(raw - self._offset, self._cr, self._cf, left=0.0)
        status = np.zeros(self.n_units, np.uint8)
        status[raw >= self.saturation_raw] |= STATUS_SATURATED
        status[(raw <= self.dead_raw_max) | self._dead] |= STATUS_DEAD
        status[~np.isfinite(force)] |= STATUS_INVALID
        force[status != STATUS_OK] = 0.0
        return force, status

    def invert(self, force_n: np.ndarray) -> np.ndarray:
        """Raw values that calibrate to ``force_n`` (emulators); clipped to the curve's range."""
        f = np.clip(np.asarray(force_n, float) / self._gain, self._cf[0], self._cf[-1])
        raw: np.ndarray = np.interp(f, self._cf, self._cr) + self._offset
        return raw
