"""numba twin of the stance-model contour (:func:`~shoe_floor_ros.core.pressure.stance_contour.
outline_between` and :func:`~shoe_floor_ros.core.pressure.stance_contour.sole_half_width`, the
NumPy references): the configured sole outline clipped to shoe x in [x0, x1], one call per frame
without temporaries. The same operations in the same order (``np.linspace``'s steps, ``np.clip``
as min/max that keeps NaN), so the vertices are bit-identical (``test/test_pressure_model.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def _clip(v: float, lo: float, hi: float) -> float:
    """``np.clip`` of one value (NaN stays NaN)."""
    if v < lo:
        return lo
    if v > hi:
        return hi
    return v


@njit(cache=True, nogil=True)
def half_width_nb(x: float, length: float, heel_w: float, ball_w: float, heel_round: float,
                  toe_round: float) -> float:
    """``sole_half_width`` at one shoe-frame x."""
    t = _clip((x / length - 0.2) / 0.5, 0.0, 1.0)
    hw = 0.5 * (heel_w + (ball_w - heel_w) * t * t * (3 - 2 * t))
    a = 1.0 - _clip(x / heel_round, 0.0, 1.0)
    r_h = math.sqrt(_clip(1.0 - a * a, 0.0, 1.0))
    b = 1.0 - _clip((length - x) / toe_round, 0.0, 1.0)
    r_t = math.sqrt(_clip(1.0 - b * b, 0.0, 1.0))
    return hw * r_h * r_t if (x >= 0 and x <= length) else 0.0


@njit(cache=True, nogil=True)
def outline_between_nb(x0: float, x1: float, n: int, length: float, heel_w: float, ball_w: float,
                       heel_round: float, toe_round: float) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) in B of ``outline_between``: ``n`` points forward along y-, then back along y+
    without its zero-width tips; x relative to ``x0``."""
    xs = np.empty(n)
    hw = np.empty(n)
    div = n - 1
    delta = x1 - x0
    step = delta / div
    for i in range(n):              # np.linspace(x0, x1, n)
        xs[i] = (i / div * delta if step == 0 else i * step) + x0
    xs[n - 1] = x1
    keep = 0
    for i in range(n):
        hw[i] = half_width_nb(xs[i], length, heel_w, ball_w, heel_round, toe_round)
        if hw[i] > 0:
            keep += 1
    x = np.empty(n + keep)
    y = np.empty(n + keep)
    for i in range(n):
        x[i] = xs[i] - x0
        y[i] = -hw[i]
    j = n
    for i in range(n - 1, -1, -1):
        if hw[i] > 0:
            x[j] = xs[i] - x0
            y[j] = hw[i]
            j += 1
    return x, y
