"""Known synthetic pressure cases (validation, benchmark, simulator): SFI Fig. 8 pattern.

A 32-unit validation array on the default sole outline (:func:`validation_layout`: 10 transverse
sections, n_x = 2..4, so a consistency check tests the fit, not an underdetermined section; the
device's layout, the one default, is :func:`shoe_floor_ros.core.psecr.layout.default_layout`,
which ``synthetic_case(layout=...)`` takes as well), a forward-model field at a given
stance fraction (single heel peak, double heel/toe peak, single toe peak), and the sensor
readings it implies: PSECR unit forces F_sj = p(x_j, y_j) A_unit, the total wrench of the field and
the heel/toe split s_H, s_T.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shoe_floor_ros.core.interfaces import (
    CalibratedPsecrFrame,
    ContactPolygon,
    ForceInput,
    GridField,
    GridSpec,
)
from shoe_floor_ros.core.pressure.contact_frame import ContactFrame
from shoe_floor_ros.core.pressure.estimator import PressureEstimator
from shoe_floor_ros.core.pressure.model import (
    PressureModelParams,
    default_grid,
    evaluate_on_frame,
    evaluate_points,
)
from shoe_floor_ros.core.pressure.stance_contour import (
    SoleOutlineConfig,
    sole_half_width,
    stance_contour,
)
from shoe_floor_ros.core.psecr.layout import PsecrLayout

SECTION_X_FRACTIONS = (0.06, 0.14, 0.22, 0.32, 0.42, 0.52, 0.62, 0.72, 0.82, 0.91)
UNITS_PER_SECTION = (2, 3, 3, 3, 4, 4, 4, 4, 3, 2)     # 32 units
UNIT_AREA_M2 = 1e-4


def validation_layout(cfg: SoleOutlineConfig | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(unit_x_m, unit_y_m, section_index) of the 32-unit validation array in the shoe frame:
    sections at fixed fractions of the outline's length, units spread over 60 % of its half-width."""
    cfg = cfg or SoleOutlineConfig()
    xs, ys, idx = [], [], []
    for k, (fx, n) in enumerate(zip(SECTION_X_FRACTIONS, UNITS_PER_SECTION)):
        x = fx * cfg.length_m
        hw = float(sole_half_width(cfg, np.array([x]))[0])
        u = np.linspace(-0.6, 0.6, n) if n > 1 else np.zeros(1)
        xs += [x] * n
        ys += list(u * hw)
        idx += [k] * n
    return np.array(xs), np.array(ys), np.array(idx, dtype=np.uint16)


# true lateral shapes (a_0..a_5, all meeting the edge constraints), alternating per section
TRUE_SHAPES = (np.array([1.0, 0.15, -1.0, -0.15, 0.0, 0.0]),
               np.array([1.0, 0.2, -0.8, -0.1, -0.2, -0.1]),
               np.array([1.0, -0.1, -1.0, 0.1, 0.0, 0.0]))


@dataclass
class SyntheticCase:
    stance_fraction: float
    polygon: ContactPolygon
    params: PressureModelParams           # the truth (sections in B)
    truth: GridField                      # forward model on the grid [Pa]
    forces: ForceInput
    psecr: CalibratedPsecrFrame
    heel_peak_x_m: float | None           # true peak x in B (None: term absent)
    toe_peak_x_m: float | None


def fig8_params(stance_fraction: float, length_m: float) -> tuple[float, float, float, float, float]:
    """(s_H, s_T, heel peak x, toe peak x, sigma) for S = 12 %, 46 %, 92 %-like phases."""
    s = stance_fraction
    if s < 0.3:       # single heel peak
        return 620.0, 0.0, min(0.045, 0.35 * length_m), 0.8 * length_m, 0.3
    if s < 0.7:       # double heel/toe peak
        return 380.0, 330.0, 0.045, length_m - 0.065, 0.3
    return 0.0, 640.0, 0.2 * length_m, length_m - 0.045, 0.3   # single toe peak


def synthetic_case(stance_fraction: float, cell_size_m: float = 0.005,
                   outline: SoleOutlineConfig | None = None, noise_rel: float = 0.0,
                   rng: np.random.Generator | None = None,
                   polygon: ContactPolygon | None = None, tied: bool = False,
                   layout: PsecrLayout | None = None) -> SyntheticCase:
    """The case at ``stance_fraction``; ``tied``: the toe peak lies as far from C2 as the heel
    peak from C1 (the paper's tie, as read in docs/pressure.md); ``layout``: a PSECR layout in the
    shoe frame (e.g. the device's ``default_layout``) instead of :func:`validation_layout`."""
    outline = outline or SoleOutlineConfig()
    poly = polygon if polygon is not None else stance_contour(outline, stance_fraction)
    frame = ContactFrame.from_polygon(poly)
    l_s = frame.length_m
    s_h, s_t, xh, xt, sig = fig8_params(stance_fraction, l_s)
    if tied:
        xt = l_s - xh
    ux, uy, sec = validation_layout(outline) if layout is None else (
        np.asarray(layout.x_m, float), np.asarray(layout.y_m, float),
        np.asarray(layout.section_index, int))
    bx, by = frame.shoe_to_contact(ux, uy)
    ids = np.unique(sec)
    sec_x = np.array([bx[sec == k].mean() for k in ids])
    coeffs = np.stack([TRUE_SHAPES[k % len(TRUE_SHAPES)] for k in range(len(sec_x))])
    params = PressureModelParams.from_peaks(s_h, s_t, xh, xt, l_s, sig, legendre_order=5,
                                            section_x_m=sec_x, legendre_coefficients=coeffs)
    grid = default_grid(poly, cell_size_m)
    p, mask, _ = evaluate_on_frame(params, frame, grid)
    truth = GridField(grid, p, mask)
    fz = float(p.sum()) * grid.cell_area_m2
    xs, ys = grid.centres()
    cx, cy = float((p * xs).sum() / p.sum()), float((p * ys).sum() / p.sum())
    sx, sy = frame.contact_to_shoe(cx, cy)
    forces = ForceInput(fz, float(sy) * fz, -float(sx) * fz, s_h, s_t)
    # PSECR readings at the unit positions (one value per unit, each unit shared by one section:
    # evaluate at the section's x so the truth is the model's own section)
    pu = evaluate_points(params, frame, sec_x[np.searchsorted(ids, sec)], by)
    force = pu * UNIT_AREA_M2
    if noise_rel > 0:
        rng = rng or np.random.default_rng(0)
        force = np.maximum(force * (1.0 + noise_rel * rng.standard_normal(force.shape)), 0.0)
    psecr = CalibratedPsecrFrame(force, np.zeros(len(force), np.uint8), ux, uy, sec)
    return SyntheticCase(stance_fraction, poly, params, truth, forces, psecr,
                         xh if s_h > 0 else None, xt if s_t > 0 else None)


def grid_like(case: SyntheticCase, cell_size_m: float) -> GridSpec:
    return default_grid(case.polygon, cell_size_m)


def warm_up_estimator(estimator: PressureEstimator, stance_fraction: float = 0.46) -> None:
    """One synthetic frame through ``estimator`` (compiles/loads its numba kernels), forgotten."""
    case = synthetic_case(stance_fraction)
    estimator.warm_up(case.polygon, case.forces, case.psecr, stance_fraction)
