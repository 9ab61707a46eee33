"""Normal-load estimator: PSECR + F/T + contact contour -> pressure field (SFI Sec. 3.1).

Per frame:

1. Contact frame B from the contour; PSECR units mapped from the shoe frame into B and grouped by
   their transverse section (``section_index``), section x = mean x of its units.
2. Lateral shape per section (Eq. 2): rows f_j = F_sj / (S_Cx K) with S_Cx the area under the
   piecewise-linear profile C- E_1 .. E_nx C+ (Fig. 4b) and K = 1/(y+ - y-), then
   ``lateral_refinements`` passes that replace the piecewise-linear section mean by the fitted
   shape's own (F_j ~ m g(u_j), m by least squares): the rows become consistent with a_0 = 1.
   Constrained least squares in :mod:`.legendre` (a_0 = 1, zero at both edges, Tikhonov term, so
   n_x = 1 is solved with the minimum-norm coefficients and flagged). Only units with status OK,
   a finite reading and inside the patch (|u| <= 1) are used.
3. Longitudinal part (Eq. 1): s_H, s_T from the hindfoot and forefoot F/T normal forces; the peak
   locations and sigma are fitted (damped Gauss-Newton, warm-started from the previous frame and
   held to it by a weak prior) to the section loads q_k = m_k (y+ - y-) (proportional to f_nx(x_k))
   and to the measured COP x (total wrench, COP_x = -M_y / F_z in the shoe frame, mapped into B).
   Optional tie (``tie_peaks``): the paper's mu_H + mu_T = l_s, read as peak x-coordinates in B,
   i.e. the heel peak lies as far from C1 as the toe peak from C2 (docs/pressure.md).
4. Field on the grid (:mod:`.model`): negative lobes clamped, sections renormalised, the whole
   field scaled so that its integral equals the measured total normal force exactly.

Bad input never yields a number: a non-finite wrench or contour gives ``FLAG_BAD_INPUT`` and a
zero field; a non-finite, dead or saturated unit is dropped and counted.

``use_numba`` (default): steps 1-4 of a checked frame in one numba call
(:mod:`.estimate_numba`, built from :mod:`.frame_numba`, :mod:`.lateral_numba`,
:mod:`.field_numba` and the LM of :mod:`.longitudinal_fit`). ``use_numba = False``: the NumPy
reference of the same algorithm (``_lateral``, ``_fit_longitudinal`` with ``lm_numpy``,
:func:`.model.evaluate_on_frame`), kept and tested to agree (``test/test_pressure_numba.py``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from enum import IntFlag

import numpy as np
from numpy.polynomial import legendre as npleg

from shoe_floor_ros.core.interfaces import (
    CalibratedPsecrFrame,
    ContactPolygon,
    ContourSource,
    ForceInput,
    GridField,
    GridSpec,
)
from shoe_floor_ros.core.pressure import estimate_numba as enb
from shoe_floor_ros.core.pressure.contact_frame import ContactFrame
from shoe_floor_ros.core.pressure.field_numba import INTERP_LINEAR, INTERP_NEAREST
from shoe_floor_ros.core.pressure.frame_numba import (
    POLYGON_NON_FINITE,
    POLYGON_OK,
    polygon_check_nb,
)
from shoe_floor_ros.core.pressure.legendre import (
    MAX_ORDER,
    default_coefficients,
    edge_constraints,
    fit_sections,
)
from shoe_floor_ros.core.pressure.lognormal import longitudinal_profile
from shoe_floor_ros.core.pressure.longitudinal_fit import (
    decode_theta,
    lm_numpy,
    longitudinal_residuals,
)
from shoe_floor_ros.core.pressure.model import (
    INTERPOLATIONS,
    PressureModelParams,
    contact_mask,
    default_grid,
    evaluate_on_frame,
    grid_axes,
)

STATUS_OK = 0   # PsecrReadings.STATUS_OK


class PressureFlags(IntFlag):
    """Mirrors ``PressureField.FLAG_*``."""

    OK = 0
    NO_CONTACT = 1
    BAD_INPUT = 2
    EDGE_OF_STANCE = 4
    UNDERDETERMINED = 8


# the flags as plain ints for the per-frame path (IntFlag arithmetic is slow)
_NO_CONTACT = int(PressureFlags.NO_CONTACT)
_BAD_INPUT = int(PressureFlags.BAD_INPUT)
_EDGE_OF_STANCE = int(PressureFlags.EDGE_OF_STANCE)
_UNDERDETERMINED = int(PressureFlags.UNDERDETERMINED)


@dataclass
class PressureEstimatorConfig:
    """Estimator settings (node parameters of ``pressure_estimator``)."""

    cell_size_m: float = 0.005
    legendre_order: int = 5
    section_interpolation: str = "linear"     # linear | nearest
    legendre_regularisation: float = 1e-4
    lateral_refinements: int = 2
    tie_peaks: bool = False                   # paper's mu_H + mu_T = l_s (read as peak positions)
    fit_sigma: bool = True
    sigma_mode: str = "frame"                 # frame: sigma fitted every frame; stance: fitted on
                                              # the first sigma_stance_frames of a stance, then
                                              # held at their median (the paper's reading)
    sigma_stance_frames: int = 8
    sigma_default: float = 0.4                # Table 1's 0.4 read as the log-normal sigma
    sigma_min: float = 0.05
    sigma_max: float = 1.2
    peak_margin_fraction: float = 0.04        # fitted peaks stay this fraction of l_s off the tips
    heel_peak_fraction_default: float = 0.2   # initial heel peak, fraction of l_s from C1
    toe_peak_fraction_default: float = 0.75   # initial toe peak, fraction of l_s from C1
    cop_tolerance_m: float = 0.002            # COP residual scale in the fit
    prior_weight: float = 0.05                # weak pull to the previous frame's parameters
    max_iterations: int = 12
    step_tolerance: float = 1e-4              # stop when the parameter step is below this
    restart_cost: float = 1.0                 # warm fit worse than this: also try a cold start
    use_numba: bool = True                    # False: the NumPy reference of the whole frame
    min_total_force_n: float = 20.0           # below: no contact
    max_abs_force_n: float = 20_000.0         # above: not a shoe load (sensor fault, bad frame)
    max_abs_moment_nm: float = 2_000.0
    edge_of_stance_fraction: float = 0.05     # paper drops the first/last 5 % of stance

    def __post_init__(self) -> None:
        if not (self.cell_size_m > 0 and math.isfinite(self.cell_size_m)):
            raise ValueError(f"cell_size_m must be > 0, got {self.cell_size_m}")
        if not 1 <= int(self.legendre_order) <= MAX_ORDER:
            raise ValueError(f"legendre_order must be 1..{MAX_ORDER}, got {self.legendre_order}")
        if self.section_interpolation not in INTERPOLATIONS:
            raise ValueError(f"section_interpolation must be one of {INTERPOLATIONS}")
        if not 0 < self.sigma_min < self.sigma_default < self.sigma_max:
            raise ValueError("need 0 < sigma_min < sigma_default < sigma_max")
        if not 0 <= self.peak_margin_fraction < 0.45:
            raise ValueError("peak_margin_fraction must be in [0, 0.45)")
        if self.legendre_regularisation <= 0:
            raise ValueError("legendre_regularisation must be > 0")
        if self.sigma_mode not in ("frame", "stance"):
            raise ValueError(f"sigma_mode must be frame or stance, got {self.sigma_mode!r}")
        if int(self.sigma_stance_frames) < 1:
            raise ValueError("sigma_stance_frames must be >= 1")


@dataclass
class PressureEstimate:
    valid: bool
    flags: int
    field: GridField                    # pressure [Pa] in B, with the in-contact mask
    total_force_n: float
    cop_x_m: float                      # in B
    cop_y_m: float
    contact_length_m: float
    params: PressureModelParams
    contour_source: int = int(ContourSource.NONE)
    measured_cop_x_m: float = 0.0       # from the wrench, in B
    measured_cop_y_m: float = 0.0
    used_units: int = 0
    dropped_units: int = 0              # dead, saturated, non-finite
    underdetermined_sections: int = 0
    clamped_fraction: float = 0.0
    iterations: int = 0
    notes: list[str] = dataclasses.field(default_factory=list)  # (a member is named field)


def _zero_params(order: int) -> PressureModelParams:
    return PressureModelParams(0.0, 0.0, 0.0, 0.4, 0.0, 0.4, order,
                               np.zeros(0), np.zeros((0, order + 1)))


def _logit(p: float) -> float:
    p = min(max(p, 1e-4), 1 - 1e-4)
    return math.log(p / (1 - p))


class PressureEstimator:
    """Stateful per-foot estimator (warm start between frames). See the module docstring."""

    def __init__(self, config: PressureEstimatorConfig | None = None) -> None:
        self.cfg = config or PressureEstimatorConfig()
        self._theta_prev: np.ndarray | None = None   # (logit x_H/l, logit x_T/l, log sigma)
        self._sigma_fits: list[float] = []           # sigma_mode stance: this stance's fits
        self._sigma_held: float | None = None        # ... and the held value (theta units)
        self._group_key: tuple[bytes, bytes] | None = None
        self._group: tuple[np.ndarray, np.ndarray] | None = None
        self._default_theta = self._theta_default()
        order = int(self.cfg.legendre_order)
        ec = edge_constraints(order)
        self._a_p = np.ascontiguousarray(ec.particular, float)
        self._z_basis = np.ascontiguousarray(ec.null_basis, float)
        self._default_coeffs = default_coefficients(order)
        self._info = np.zeros(enb.N_INFO)           # the numba kernel's scalars, reused
        self._free_all = np.array(self._free_indices(True), dtype=np.int64)
        self._free_held = np.array(self._free_indices(False), dtype=np.int64)
        # the kernel's configuration arguments, converted once
        c = self.cfg
        self._kernel_cfg = (
            self._a_p, self._z_basis, self._default_coeffs, float(c.legendre_regularisation),
            int(c.lateral_refinements), float(c.max_abs_force_n),
            INTERP_NEAREST if c.section_interpolation == "nearest" else INTERP_LINEAR)
        self._lm_cfg = (int(c.max_iterations), float(c.step_tolerance), float(c.restart_cost),
                        float(c.cop_tolerance_m), float(c.prior_weight), float(c.sigma_min),
                        float(c.sigma_max), bool(c.tie_peaks), float(c.peak_margin_fraction))

    def reset(self) -> None:
        """New stance (no contact): forget the warm start and a held sigma."""
        self._theta_prev = None
        self._sigma_fits = []
        self._sigma_held = None

    def warm_up(self, polygon: ContactPolygon, forces: ForceInput, psecr: CalibratedPsecrFrame,
                stance_fraction: float | None = None) -> None:
        """Run one frame (compiles/loads the numba kernels), then forget it; a ready-made frame:
        :func:`shoe_floor_ros.core.pressure.synthetic.warm_up_estimator`."""
        self.estimate(polygon, forces, psecr, stance_fraction)
        self.reset()
        self._group_key = self._group = None

    # ---------------------------------------------------------------- public
    def estimate(self, polygon: ContactPolygon, forces: ForceInput, psecr: CalibratedPsecrFrame,
                 stance_fraction: float | None = None,
                 grid: GridSpec | None = None) -> PressureEstimate:
        cfg = self.cfg
        flags = 0
        if stance_fraction is not None and math.isfinite(stance_fraction) and (
                stance_fraction < cfg.edge_of_stance_fraction
                or stance_fraction > 1.0 - cfg.edge_of_stance_fraction):
            flags |= _EDGE_OF_STANCE
        src = int(polygon.source)
        isf = math.isfinite
        if not (isf(forces.normal_force_n) and isf(forces.moment_x_nm)
                and isf(forces.moment_y_nm) and isf(forces.heel_force_n)
                and isf(forces.toe_force_n)):
            return self._invalid(polygon, grid, flags | _BAD_INPUT, src, "non-finite wrench")
        if (max(abs(forces.normal_force_n), abs(forces.heel_force_n), abs(forces.toe_force_n))
                > cfg.max_abs_force_n
                or max(abs(forces.moment_x_nm), abs(forces.moment_y_nm)) > cfg.max_abs_moment_nm):
            return self._invalid(polygon, grid, flags | _BAD_INPUT, src,
                                 "wrench outside the physical range")
        if forces.normal_force_n < cfg.min_total_force_n:
            self.reset()
            return self._invalid(polygon, grid, flags | _NO_CONTACT, src,
                                 "normal force below the contact threshold")
        n_units = len(psecr.force_n)
        if not (len(psecr.status) == len(psecr.unit_x_m) == len(psecr.unit_y_m)
                == len(psecr.section_index) == n_units):
            # the kernel indexes the arrays by unit without bounds checks
            return self._invalid(polygon, grid, flags | _BAD_INPUT, src,
                                 "PSECR arrays of different lengths")
        if cfg.use_numba:
            return self._estimate_nb(polygon, forces, psecr, flags, src, grid)
        if len(polygon.x_m) and not (np.all(np.isfinite(polygon.x_m))
                                     and np.all(np.isfinite(polygon.y_m))):
            return self._invalid(polygon, grid, flags | PressureFlags.BAD_INPUT, src,
                                 "non-finite contour")
        if not polygon.valid:
            return self._invalid(polygon, grid, flags | PressureFlags.NO_CONTACT, src,
                                 "no contact contour")
        frame = ContactFrame.from_polygon(polygon)
        if grid is None:
            grid = default_grid(polygon, cfg.cell_size_m)
        fz = float(forces.normal_force_n)
        mcx, mcy = frame.shoe_to_contact(-forces.moment_y_nm / fz, forces.moment_x_nm / fz)
        cop_meas_x, cop_meas_y = float(mcx), float(mcy)

        try:
            return self._fit(polygon, frame, grid, forces, psecr, flags, src, cop_meas_x, cop_meas_y)
        except (np.linalg.LinAlgError, FloatingPointError, ZeroDivisionError, OverflowError) as exc:
            # a frame the fit cannot take (e.g. an absurd PSECR reading): flagged, never a number
            self.reset()
            return self._invalid(polygon, grid, flags | PressureFlags.BAD_INPUT, src,
                                 f"fit failed: {exc}")

    def _estimate_nb(self, polygon: ContactPolygon, forces: ForceInput,
                     psecr: CalibratedPsecrFrame,
                     flags: int, src: int, grid: GridSpec | None) -> PressureEstimate:
        """The numba path (:func:`.estimate_numba.estimate_frame_nb`) for a checked wrench."""
        cfg = self.cfg
        px = np.ascontiguousarray(polygon.x_m, np.float64)
        py = np.ascontiguousarray(polygon.y_m, np.float64)
        st, x0, x1, y0, y1 = polygon_check_nb(px, py)
        if st:
            if st == POLYGON_NON_FINITE:
                return self._invalid(polygon, grid, flags | _BAD_INPUT, src,
                                     "non-finite contour")
            return self._invalid(polygon, grid, flags | _NO_CONTACT, src, "no contact contour")
        if grid is None:
            grid = GridSpec.covering(x0, x1, y0, y1, cfg.cell_size_m)
        free, prior, warm = self._lm_start()
        info = self._info
        a_p, z_basis, coeffs0, reg, refinements, max_force, interp = self._kernel_cfg
        (max_it, step_tol, restart, cop_tol, prior_w, sig_lo, sig_hi, tie,
         margin) = self._lm_cfg
        try:
            p, mask, sec_x, coeffs, theta = enb.estimate_frame_nb(
                px, py, float(polygon.origin_in_shoe_x_m), float(polygon.origin_in_shoe_y_m),
                float(polygon.heading_in_shoe_rad), float(forces.normal_force_n),
                float(forces.moment_x_nm), float(forces.moment_y_nm), float(forces.heel_force_n),
                float(forces.toe_force_n), np.ascontiguousarray(psecr.unit_x_m, np.float64),
                np.ascontiguousarray(psecr.unit_y_m, np.float64),
                np.ascontiguousarray(psecr.force_n, np.float64),
                np.ascontiguousarray(psecr.status, np.int64),
                np.ascontiguousarray(psecr.section_index, np.int64),
                grid.origin_x_m, grid.origin_y_m, grid.cell_size_m, grid.nx, grid.ny,
                a_p, z_basis, coeffs0, reg, refinements, max_force, interp, free, prior,
                self._default_theta, warm, max_it, step_tol, restart, cop_tol, prior_w, sig_lo,
                sig_hi, tie, margin, info)
        except (np.linalg.LinAlgError, FloatingPointError, ZeroDivisionError,
                OverflowError) as exc:
            self.reset()
            return self._invalid(polygon, grid, flags | _BAD_INPUT, src, f"fit failed: {exc}")
        v = info.tolist()
        status = int(v[enb.INFO_STATUS])
        if status == enb.STATUS_SINGULAR:
            self.reset()
            return self._invalid(polygon, grid, flags | _BAD_INPUT, src,
                                 "fit failed: singular lateral system")
        if v[enb.INFO_UNDER] > 0:
            flags |= _UNDERDETERMINED
        notes = ["no heel/toe split: s_H = s_T = F_z / 2"] if v[enb.INFO_NO_SPLIT] else []
        if free.size:
            self._record_sigma(theta)
        self._theta_prev = theta
        if status == enb.STATUS_NON_FINITE_FIELD:
            return self._invalid(polygon, grid, flags | _BAD_INPUT, src, "non-finite field")
        if v[enb.INFO_FORCED]:
            notes.append("patch smaller than one cell: nearest cell carries the load")
        if v[enb.INFO_UNIFORM]:
            notes.append("model integrates to 0 over the patch: uniform load")
        sig = v[enb.INFO_SIGMA]
        params = PressureModelParams(v[enb.INFO_S_H], v[enb.INFO_S_T], v[enb.INFO_MU_H], sig,
                                     v[enb.INFO_MU_T], sig, int(cfg.legendre_order), sec_x,
                                     coeffs, cfg.section_interpolation)
        return PressureEstimate(
            True, flags, GridField(grid, p, mask), v[enb.INFO_TOTAL], v[enb.INFO_COP_X],
            v[enb.INFO_COP_Y], v[enb.INFO_LENGTH], params, src, v[enb.INFO_COP_MEAS_X],
            v[enb.INFO_COP_MEAS_Y], int(v[enb.INFO_USED]), int(v[enb.INFO_DROPPED]),
            int(v[enb.INFO_UNDER]), v[enb.INFO_CLAMPED], int(v[enb.INFO_ITERATIONS]), notes)

    def _fit(self, polygon: ContactPolygon, frame: ContactFrame, grid: GridSpec,
             forces: ForceInput, psecr: CalibratedPsecrFrame, flags: int, src: int, cop_meas_x: float,
             cop_meas_y: float) -> PressureEstimate:
        """Lateral (Eq. 2) and longitudinal (Eq. 1) fit and the field, for validated input:
        the NumPy reference of :meth:`_estimate_nb` (``use_numba = False``)."""
        cfg = self.cfg
        order = int(cfg.legendre_order)
        fz = float(forces.normal_force_n)
        # ---- lateral (Eq. 2) per section
        sec_x, coeffs, q, q_ok, under, used, dropped = self._lateral(frame, psecr, order)
        if under.any():
            flags |= PressureFlags.UNDERDETERMINED

        # ---- longitudinal (Eq. 1)
        s_h = max(float(forces.heel_force_n), 0.0)
        s_t = max(float(forces.toe_force_n), 0.0)
        notes: list[str] = []
        if s_h + s_t <= 0.0:
            s_h = s_t = 0.5 * fz
            notes.append("no heel/toe split: s_H = s_T = F_z / 2")
        mask_u = contact_mask(frame, grid)
        mask, _, forced = mask_u
        xc = grid_axes(grid)[0] - frame.x_rear_m
        col_w = mask.sum(axis=0).astype(float)
        col_w = np.where(col_w > 0, 1.0, 0.0) if not forced else col_w
        theta, iters = self._fit_longitudinal(frame.length_m, s_h, s_t, sec_x[q_ok] - frame.x_rear_m,
                                              q[q_ok], np.clip(xc, 0, None), col_w,
                                              cop_meas_x - frame.x_rear_m)
        self._theta_prev = theta
        params = self._params(theta, frame.length_m, s_h, s_t, order, sec_x, coeffs)
        p, mask, info = evaluate_on_frame(params, frame, grid, total_force_n=fz, mask_u=mask_u,
                                          use_numba=False)
        fieldv = GridField(grid, p, mask)
        tot = float(p.sum()) * grid.cell_area_m2
        if not (np.all(np.isfinite(p)) and math.isfinite(tot)):
            return self._invalid(polygon, grid, flags | PressureFlags.BAD_INPUT, src,
                                 "non-finite field")
        gx, gy = grid_axes(grid)
        psum = float(p.sum())
        cop_x = float(p.sum(axis=0) @ gx) / psum if tot > 0 else 0.0
        cop_y = float(p.sum(axis=1) @ gy) / psum if tot > 0 else 0.0
        if info.forced_cell:
            notes.append("patch smaller than one cell: nearest cell carries the load")
        if info.uniform_fallback:
            notes.append("model integrates to 0 over the patch: uniform load")
        return PressureEstimate(
            True, int(flags), fieldv, tot, cop_x, cop_y, frame.length_m, params, src,
            cop_meas_x, cop_meas_y, used, dropped, int(under.sum()), info.clamped_fraction,
            iters, notes)

    # ---------------------------------------------------------------- pieces
    def _invalid(self, polygon: ContactPolygon, grid: GridSpec | None, flags: int, src: int,
                 note: str) -> PressureEstimate:
        x = np.ascontiguousarray(polygon.x_m, np.float64)
        y = np.ascontiguousarray(polygon.y_m, np.float64)
        st, x0, x1, y0, y1 = polygon_check_nb(x, y) if x.size == y.size else (-1, 0, 0, 0, 0)
        if st == POLYGON_OK:        # the bounding box of a valid polygon, as default_grid
            if grid is None:
                grid = GridSpec.covering(x0, x1, y0, y1, self.cfg.cell_size_m)
            length = x1 - x0
        else:
            if grid is None:
                ok = (len(polygon.x_m) >= 3 and np.all(np.isfinite(polygon.x_m))
                      and np.all(np.isfinite(polygon.y_m)) and polygon.area_m2 > 0)
                grid = (default_grid(polygon, self.cfg.cell_size_m) if ok
                        else GridSpec(0.0, 0.0, self.cfg.cell_size_m, 0, 0))
            length = polygon.length_m if np.all(np.isfinite(polygon.x_m)) else 0.0
        z = np.zeros(grid.shape)
        return PressureEstimate(False, int(flags), GridField(grid, z, z.astype(bool)), 0.0, 0.0,
                                0.0, float(length), _zero_params(int(self.cfg.legendre_order)),
                                src, notes=[note])

    def _lateral(self, frame: ContactFrame, psecr: CalibratedPsecrFrame, order: int,
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, int, int]:
        cfg = self.cfg
        n = len(psecr.force_n)
        if n == 0:
            e = np.zeros(0)
            return (e, np.zeros((0, order + 1)), e, e.astype(bool), e.astype(bool), 0, 0)
        ux, uy = frame.shoe_to_contact(psecr.unit_x_m, psecr.unit_y_m)
        force = np.asarray(psecr.force_n, float)
        status = np.asarray(psecr.status)
        geom_ok = np.isfinite(ux) & np.isfinite(uy)
        good = (geom_ok & np.isfinite(force) & (status == STATUS_OK) & (force >= 0)
                & (force <= self.cfg.max_abs_force_n))
        dropped = int((~good).sum())
        slot, slot_ok = self._grouping(np.asarray(psecr.section_index), geom_ok)
        n_sec = slot.shape[0]
        take = np.where(slot_ok, slot, 0)
        Y = np.where(slot_ok, uy[take], 0.0)
        F = np.where(slot_ok, np.where(good, force, 0.0)[take], 0.0)
        V = slot_ok & good[take]
        cnt = slot_ok.sum(axis=1)
        sec_x = np.where(cnt > 0, np.where(slot_ok, ux[take], 0.0).sum(axis=1)
                         / np.maximum(cnt, 1), 0.0)
        y_minus, y_plus = frame.branches(sec_x)
        width = y_plus - y_minus
        in_x = (sec_x >= frame.x_rear_m) & (sec_x <= frame.x_rear_m + frame.length_m) & (width > 0)
        safe_w = np.where(width > 0, width, 1.0)
        U = -1.0 + 2.0 * (Y - y_minus[:, None]) / safe_w[:, None]
        V &= in_x[:, None] & (np.abs(U) <= 1.0 + 1e-12)
        U = np.clip(U, -1.0, 1.0)
        used = int(V.sum())
        # S_Cx: area under the piecewise-linear profile C- E_1..E_nx C+ (Fig. 4b); unused rows
        # are moved onto C+ with zero force, where they add no area
        ys = np.where(V, Y, y_plus[:, None])
        fs = np.where(V, F, 0.0)
        o = np.argsort(ys, axis=1, kind="stable")   # ties: array order (as the numba twin)
        ys = np.take_along_axis(ys, o, axis=1)
        fs = np.take_along_axis(fs, o, axis=1)
        ys = np.concatenate([y_minus[:, None], ys, y_plus[:, None]], axis=1)
        fs = np.concatenate([np.zeros((n_sec, 1)), fs, np.zeros((n_sec, 1))], axis=1)
        s_cx = np.sum(0.5 * (fs[:, 1:] + fs[:, :-1]) * np.diff(ys, axis=1), axis=1)
        has = V.any(axis=1) & (s_cx > 0)
        mean_f = np.where(has, s_cx / safe_w, 1.0)            # S_Cx K
        Vfit = V & has[:, None]
        Fv = np.where(Vfit, F, 0.0)
        vander = npleg.legvander(U, order)                    # (S, J, N+1)
        coeffs, under = fit_sections(U, Fv / mean_f[:, None], Vfit, order,
                                     cfg.legendre_regularisation, vander)
        for _ in range(int(cfg.lateral_refinements)):
            g = np.where(Vfit, np.einsum("sji,si->sj", vander, coeffs), 0.0)
            num = (Fv * g).sum(axis=1)
            den = (g * g).sum(axis=1)
            upd = has & (num > 0) & (den > 0)
            mean_f = np.where(upd, num / np.where(den > 0, den, 1.0), mean_f)
            coeffs, under = fit_sections(U, Fv / mean_f[:, None], Vfit, order,
                                         cfg.legendre_regularisation, vander)
        q = np.where(has, mean_f * width, 0.0)                # ~ A_unit * f_nx(x_k)
        # an all-zero section inside the patch is a real "no load here" sample
        q_ok = in_x & (V.any(axis=1))
        under = under & V.any(axis=1)
        return sec_x, coeffs, q, q_ok, under, used, dropped

    def _grouping(self, sec_idx: np.ndarray, geom_ok: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(slot (S, J) unit indices, slot_ok (S, J)) grouping units by section; cached."""
        key = (sec_idx.tobytes(), geom_ok.tobytes())
        if self._group_key == key and self._group is not None:
            return self._group
        ids = np.unique(sec_idx[geom_ok])
        members = [np.flatnonzero((sec_idx == s) & geom_ok) for s in ids]
        maxj = max((len(m) for m in members), default=0)
        slot = np.zeros((len(ids), maxj), int)
        ok = np.zeros((len(ids), maxj), bool)
        for k, m in enumerate(members):
            slot[k, :len(m)] = m
            ok[k, :len(m)] = True
        self._group_key, self._group = key, (slot, ok)
        return slot, ok

    def _theta_default(self) -> np.ndarray:
        c = self.cfg
        m = c.peak_margin_fraction

        def inv(f: float) -> float:
            return _logit((f - m) / (1.0 - 2.0 * m))

        sig = (c.sigma_default - c.sigma_min) / max(c.sigma_max - c.sigma_min, 1e-12)
        return np.array([inv(c.heel_peak_fraction_default), inv(c.toe_peak_fraction_default),
                         _logit(sig)])

    def _free_indices(self, sigma_free: bool) -> list[int]:
        """Indices of theta the fit moves (sigma only if ``sigma_free`` and fitted at all)."""
        free = [0, 1, 2]
        if self.cfg.tie_peaks:
            free.remove(1)
        if not (sigma_free and self.cfg.fit_sigma):
            free.remove(2)
        return free

    def _lm_start(self) -> tuple[np.ndarray, np.ndarray, bool]:
        """(free parameter indices, prior = start, warm) of this frame's longitudinal fit."""
        cfg = self.cfg
        default = self._default_theta
        warm = self._theta_prev is not None
        prior = self._theta_prev if self._theta_prev is not None else default
        if not cfg.fit_sigma:
            prior = prior.copy()
            prior[2] = default[2]
            return self._free_held, prior, warm
        if cfg.sigma_mode == "stance" and self._sigma_held is not None:
            prior = prior.copy()
            prior[2] = self._sigma_held
            return self._free_held, prior, warm
        return self._free_all, prior, warm

    def _record_sigma(self, theta: np.ndarray) -> None:
        """sigma_mode stance: collect this stance's sigma fits, hold their median."""
        cfg = self.cfg
        if cfg.fit_sigma and cfg.sigma_mode == "stance" and self._sigma_held is None:
            self._sigma_fits.append(float(theta[2]))
            if len(self._sigma_fits) >= int(cfg.sigma_stance_frames):
                self._sigma_held = float(np.median(self._sigma_fits))

    def _fit_longitudinal(self, length: float, s_h: float, s_t: float, xk: np.ndarray,
                          qk: np.ndarray, xcol: np.ndarray, wcol: np.ndarray,
                          cop_meas: float) -> tuple[np.ndarray, int]:
        """Fit theta; warm start from the previous frame, and a cold restart from the defaults
        when the warm fit stays poor (cost > ``restart_cost``, e.g. stuck after a phase change)."""
        cfg = self.cfg
        fr, prior, warm = self._lm_start()
        free = [int(i) for i in fr]
        if not free:
            return prior.copy(), 0
        qmax = float(np.max(qk)) if qk.size and np.max(qk) > 0 else 0.0
        args = (fr, prior, float(length), float(s_h), float(s_t),
                np.ascontiguousarray(xk, float), np.ascontiguousarray(qk, float), qmax,
                np.ascontiguousarray(xcol, float), np.ascontiguousarray(wcol, float),
                float(cop_meas), float(cfg.cop_tolerance_m), float(cfg.prior_weight),
                float(cfg.sigma_min), float(cfg.sigma_max), bool(cfg.tie_peaks),
                float(cfg.peak_margin_fraction))
        theta, cost, it = lm_numpy(longitudinal_residuals, args, prior.copy(), free,
                                   cfg.max_iterations, cfg.step_tolerance)
        if warm and cost > cfg.restart_cost:
            t2, c2, i2 = lm_numpy(longitudinal_residuals, args, self._default_theta.copy(), free,
                                  cfg.max_iterations, cfg.step_tolerance)
            it += i2
            if c2 < cost:
                theta, cost = t2, c2
        self._record_sigma(theta)
        return theta, it

    def _params(self, theta: np.ndarray, length: float, s_h: float, s_t: float, order: int,
                sec_x: np.ndarray, coeffs: np.ndarray) -> PressureModelParams:
        c = self.cfg
        mu_h, mu_t, sig = decode_theta(float(theta[0]), float(theta[1]), float(theta[2]), length,
                                      c.sigma_min, c.sigma_max, c.tie_peaks,
                                      c.peak_margin_fraction)
        return PressureModelParams(s_h, s_t, float(mu_h), float(sig), float(mu_t), float(sig),
                                   order, sec_x, coeffs, self.cfg.section_interpolation)


__all__ = ["PressureEstimate", "PressureEstimator", "PressureEstimatorConfig", "PressureFlags",
           "longitudinal_profile"]
