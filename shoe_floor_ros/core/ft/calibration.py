"""F/T calibration: raw channels -> wrench [N, N m] with a 6x6 matrix and counts per unit, plus the
explicit tare (bias) averaged over N samples (never automatic).

``wrench = (C @ raw) / (cpf, cpf, cpf, cpt, cpt, cpt)``; for an ATI Net F/T the box already
applies its calibration, so C = I and cpf/cpt are the box's counts per force / torque.
Pure Python on the hot path (a 6x6 product is faster than NumPy's call overhead at 1 kHz).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from shoe_floor_ros.core import checks

Vec6 = tuple[float, float, float, float, float, float]
IDENTITY_6X6: tuple[float, ...] = tuple(1.0 if i == j else 0.0 for i in range(6) for j in range(6))


@dataclass
class FtCalibration:
    matrix: tuple[float, ...] = IDENTITY_6X6  # row-major 6x6
    counts_per_force: float = 1_000_000.0
    counts_per_torque: float = 1_000_000.0
    _rows: list[list[float]] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        m = np.asarray(self.matrix, dtype=float)
        if m.size != 36 or not np.all(np.isfinite(m)):
            raise ValueError(f"calibration matrix needs 36 finite values, got {m.size}")
        if np.linalg.matrix_rank(m.reshape(6, 6)) < 6:
            raise ValueError("calibration matrix is singular")
        checks.positive(self, "counts_per_force", "counts_per_torque")
        scale = [1.0 / self.counts_per_force] * 3 + [1.0 / self.counts_per_torque] * 3
        self._rows = [[float(m[i * 6 + j]) * scale[i] for j in range(6)] for i in range(6)]

    def apply(self, raw: Sequence[float]) -> Vec6:
        r = self._rows
        c = [r[i][0] * raw[0] + r[i][1] * raw[1] + r[i][2] * raw[2] + r[i][3] * raw[3]
             + r[i][4] * raw[4] + r[i][5] * raw[5] for i in range(6)]
        return (c[0], c[1], c[2], c[3], c[4], c[5])

    def invert(self, wrench: Sequence[float] | np.ndarray) -> np.ndarray:
        """Raw channels that calibrate to ``wrench`` (emulators streaming recorded wrenches)."""
        return np.linalg.solve(np.asarray(self._rows), np.asarray(wrench, dtype=float))


class Tare:
    """Bias = mean of the next ``n`` wrenches after :meth:`start`; subtracted until the next tare."""

    def __init__(self) -> None:
        self.bias: list[float] = [0.0] * 6
        self._acc: list[float] | None = None
        self._need = 0
        self._got = 0

    @property
    def collecting(self) -> bool:
        return self._acc is not None

    def start(self, n: int) -> None:
        if n < 1:
            raise ValueError(f"tare needs at least one sample, got {n}")
        self._acc, self._need, self._got = [0.0] * 6, n, 0

    def cancel(self) -> None:
        self._acc = None

    def feed(self, wrench: Sequence[float]) -> bool:
        """Add an untared sample while collecting; True when the new bias has just been set."""
        if self._acc is None:
            return False
        for i in range(6):
            self._acc[i] += wrench[i]
        self._got += 1
        if self._got < self._need:
            return False
        self.bias = [a / self._got for a in self._acc]
        self._acc = None
        return True

    def apply(self, wrench: Sequence[float]) -> Vec6:
        b = self.bias
        return (wrench[0] - b[0], wrench[1] - b[1], wrench[2] - b[2],
                wrench[3] - b[3], wrench[4] - b[4], wrench[5] - b[5])
