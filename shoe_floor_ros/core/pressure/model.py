"""Forward normal-load model: parameters -> pressure on a grid (SFI Sec. 3.1, Eq. 1-3).

f_n(x, y) = f_nx(x) * w(x, y),  f_nx(x) = s_H L(x; mu_H, sigma_H) + s_T L(l_s - x; mu_T, sigma_T),
w(x, y) = g+(u(x, y)) / integral over the section of g+,  g = sum_i a_i P_i(u),  g+ = max(g, 0).

Reading (docs/pressure.md): Eq. 3 makes the lateral factor integrate to a_0 / K = width, not to 1 as
the text says; we divide by the section integral (K = 1/width in the continuum), so every section
carries exactly f_nx(x) [N/m] and f_n is a pressure [Pa]. The integral is taken on the grid (sum
over the section's in-contact cells), which also renormalises after the clamp of negative lobes,
and makes the discrete field integrate to sum_x f_nx(x) c exactly. x is measured from C1.
Coefficients a(x) are interpolated between sections (linear, held beyond the end sections; or
nearest).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from shoe_floor_ros.core.interfaces import ContactPolygon, GridField, GridSpec
from shoe_floor_ros.core.pressure.contact_frame import ContactFrame
from shoe_floor_ros.core.pressure.legendre import default_coefficients, evaluate_shape
from shoe_floor_ros.core.pressure.lognormal import longitudinal_profile, mu_for_peak

INTERPOLATIONS = ("linear", "nearest")


@dataclass
class PressureModelParams:
    """Parameters of Eq. 1-2. mu in ln(m) (peak at exp(mu - sigma^2) from C1 resp. from C2)."""

    heel_scale_n: float
    toe_scale_n: float
    heel_mu: float
    heel_sigma: float
    toe_mu: float
    toe_sigma: float
    legendre_order: int = 5
    section_x_m: np.ndarray = field(default_factory=lambda: np.zeros(0))   # in B
    legendre_coefficients: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))
    section_interpolation: str = "linear"

    @staticmethod
    def from_peaks(heel_scale_n: float, toe_scale_n: float, heel_peak_x_m: float,
                   toe_peak_x_m: float, length_m: float, sigma: float,
                   toe_sigma: float | None = None, legendre_order: int = 5,
                   section_x_m: np.ndarray | None = None,
                   legendre_coefficients: np.ndarray | None = None,
                   section_interpolation: str = "linear") -> PressureModelParams:
        """Parameters from peak x-coordinates in B (heel peak from C1, toe peak also in B)."""
        ts = sigma if toe_sigma is None else toe_sigma
        return PressureModelParams(
            heel_scale_n, toe_scale_n, mu_for_peak(heel_peak_x_m, sigma), sigma,
            mu_for_peak(length_m - toe_peak_x_m, ts), ts, legendre_order,
            np.zeros(0) if section_x_m is None else np.asarray(section_x_m, float),
            (np.zeros((0, legendre_order + 1)) if legendre_coefficients is None
             else np.asarray(legendre_coefficients, float)), section_interpolation)

    def coefficients_at(self, x_m: np.ndarray) -> np.ndarray:
        """a_0..a_N at each x (shape (len(x), N+1)), interpolated between sections."""
        xq = np.asarray(x_m, float)
        n = self.legendre_order + 1
        sx = np.asarray(self.section_x_m, float)
        c = np.asarray(self.legendre_coefficients, float).reshape(-1, n) if sx.size else None
        if c is None or c.shape[0] != sx.size:
            return np.tile(default_coefficients(self.legendre_order), (xq.size, 1))
        if sx.size == 1:
            return np.tile(c[0], (xq.size, 1))
        order = np.argsort(sx, kind="stable")
        sx, c = sx[order], c[order]
        if self.section_interpolation == "nearest":
            idx = np.clip(np.searchsorted(sx, xq), 1, sx.size - 1)
            left_closer = (xq - sx[idx - 1]) <= (sx[idx] - xq)
            return c[np.where(left_closer, idx - 1, idx)]
        if self.section_interpolation != "linear":
            raise ValueError(f"section_interpolation must be one of {INTERPOLATIONS}")
        return np.stack([np.interp(xq, sx, c[:, i]) for i in range(n)], axis=1)


def default_grid(polygon: ContactPolygon, cell_size_m: float) -> GridSpec:
    """Grid of ``cell_size_m`` cells in B covering the polygon's bounding box."""
    return GridSpec.covering(float(np.min(polygon.x_m)), float(np.max(polygon.x_m)),
                             float(np.min(polygon.y_m)), float(np.max(polygon.y_m)), cell_size_m)


@dataclass
class EvalInfo:
    clamped_fraction: float = 0.0   # in-contact cells whose polynomial went negative
    forced_cell: bool = False       # patch smaller than a cell: the nearest cell carries it
    uniform_fallback: bool = False  # model integrates to 0 over the patch: spread uniformly


def grid_axes(grid: GridSpec) -> tuple[np.ndarray, np.ndarray]:
    """Cell-centre x (nx,) and y (ny,) of a grid."""
    xc = grid.origin_x_m + (np.arange(grid.nx) + 0.5) * grid.cell_size_m
    yc = grid.origin_y_m + (np.arange(grid.ny) + 0.5) * grid.cell_size_m
    return xc, yc


def contact_mask(frame: ContactFrame, grid: GridSpec) -> tuple[np.ndarray, np.ndarray, bool]:
    """(mask (ny, nx), u (ny, nx), forced): cell centres inside the patch; at least one cell."""
    xc, yc = grid_axes(grid)
    y_minus, y_plus = frame.branches(xc)
    width = y_plus - y_minus
    inside_x = (xc >= frame.x_rear_m) & (xc <= frame.x_rear_m + frame.length_m) & (width > 0)
    mask = inside_x[None, :] & (yc[:, None] >= y_minus[None, :]) & (yc[:, None] <= y_plus[None, :])
    safe = np.where(width > 0, width, 1.0)
    u = np.clip(-1.0 + 2.0 * (yc[:, None] - y_minus[None, :]) / safe[None, :], -1.0, 1.0)
    forced = False
    if not mask.any() and grid.nx * grid.ny > 0:
        # one-cell contact (heel strike): the cell nearest the patch centroid carries the load
        cx, cy = float(np.mean(frame.x_m)), float(np.mean(frame.y_m))
        ix = int(np.clip((cx - grid.origin_x_m) // grid.cell_size_m, 0, grid.nx - 1))
        iy = int(np.clip((cy - grid.origin_y_m) // grid.cell_size_m, 0, grid.ny - 1))
        mask[iy, ix] = True
        u[iy, ix] = 0.0
        forced = True
    return mask, u, forced


def evaluate_on_frame(params: PressureModelParams, frame: ContactFrame, grid: GridSpec,
                      total_force_n: float | None = None, clamp_negative: bool = True,
                      mask_u: tuple[np.ndarray, np.ndarray, bool] | None = None,
                      use_numba: bool = True) -> tuple[np.ndarray, np.ndarray, EvalInfo]:
    """Pressure [Pa] (ny, nx) and mask; scaled to ``total_force_n`` when given (and > 0).

    ``mask_u``: a precomputed :func:`contact_mask` of the same frame and grid. ``use_numba``:
    the lateral shape and section normalisation by the numba kernel (False: NumPy reference).
    """
    info = EvalInfo()
    mask, u, info.forced_cell = mask_u if mask_u is not None else contact_mask(frame, grid)
    xc = grid_axes(grid)[0]
    xl = np.clip(xc - frame.x_rear_m, 0.0, None)
    if info.forced_cell:
        xl = np.full_like(xl, max(frame.length_m, 0.0) * 0.5)
    f_nx = longitudinal_profile(xl, frame.length_m, params.heel_scale_n, params.heel_mu,
                                params.heel_sigma, params.toe_scale_n, params.toe_mu,
                                params.toe_sigma)
    f_nx = np.where(np.isfinite(f_nx) & (f_nx > 0), f_nx, 0.0)
    n_in = int(mask.sum())
    coeffs = np.ascontiguousarray(params.coefficients_at(xc), dtype=float)
    if use_numba:
        p, n_neg = _section_field_nb(u, mask, coeffs, f_nx, float(grid.cell_size_m),
                                     bool(clamp_negative))
    else:
        p, n_neg = section_field(u, mask, coeffs, f_nx, grid.cell_size_m, clamp_negative)
    info.clamped_fraction = n_neg / max(n_in, 1)
    if total_force_n is not None and total_force_n > 0:
        s = float(p.sum()) * grid.cell_area_m2
        if s > 0 and np.isfinite(s):
            p = p * (total_force_n / s)
        else:
            info.uniform_fallback = True
            p = np.where(mask, total_force_n / (max(n_in, 1) * grid.cell_area_m2), 0.0)
    return p, mask, info


def section_field(u: np.ndarray, mask: np.ndarray, coeffs: np.ndarray, f_nx: np.ndarray,
                  cell_size_m: float, clamp_negative: bool = True) -> tuple[np.ndarray, int]:
    """p = f_nx(x) g+(u) / (sum over the section's cells of g+ c) [Pa]; NumPy reference.

    A section whose clamped shape vanishes everywhere is loaded uniformly across its cells.
    Returns the field and the number of in-contact cells whose polynomial was negative.
    """
    g = evaluate_shape(u, coeffs)
    g = np.where(mask & np.isfinite(g), g, 0.0)
    n_neg = 0
    if clamp_negative:
        neg = g < 0
        n_neg = int(neg.sum())
        g = np.where(neg, 0.0, g)
    col = g.sum(axis=0)
    ncol = mask.sum(axis=0)
    g = np.where((col <= 0)[None, :] & mask, 1.0, g)
    col = np.where(col > 0, col, ncol.astype(float))
    weight = np.where(mask, g / (np.where(col > 0, col, 1.0) * cell_size_m)[None, :], 0.0)
    return f_nx[None, :] * weight, n_neg


@njit(cache=True, nogil=True)
def _section_field_nb(u: np.ndarray, mask: np.ndarray, coeffs: np.ndarray, f_nx: np.ndarray,
                      cell_size_m: float, clamp_negative: bool) -> tuple[np.ndarray, int]:
    """numba twin of :func:`section_field` (Legendre by the Bonnet recurrence)."""
    ny, nx = u.shape
    order = coeffs.shape[1] - 1
    p = np.zeros((ny, nx))
    n_neg = 0
    for ix in range(nx):
        tot = 0.0
        cnt = 0
        for iy in range(ny):
            if not mask[iy, ix]:
                continue
            cnt += 1
            x = u[iy, ix]
            p0, p1 = 1.0, x
            g = coeffs[ix, 0]
            if order >= 1:
                g += coeffs[ix, 1] * x
            for n in range(2, order + 1):
                p2 = ((2 * n - 1) * x * p1 - (n - 1) * p0) / n
                g += coeffs[ix, n] * p2
                p0, p1 = p1, p2
            if not np.isfinite(g):
                g = 0.0
            if g < 0 and clamp_negative:
                n_neg += 1
                g = 0.0
            p[iy, ix] = g
            tot += g
        if cnt == 0:
            continue
        if tot <= 0:
            for iy in range(ny):
                p[iy, ix] = 1.0 if mask[iy, ix] else 0.0
            tot = float(cnt)
        scale = f_nx[ix] / (tot * cell_size_m)
        for iy in range(ny):
            p[iy, ix] *= scale
    return p, n_neg


def evaluate_pressure(params: PressureModelParams, polygon: ContactPolygon, grid: GridSpec,
                      total_force_n: float | None = None,
                      clamp_negative: bool = True) -> GridField:
    """The forward model on ``grid`` (in B) as a GridField of pressure [Pa] with the contact mask.

    Without ``total_force_n`` the field integrates to sum_x f_nx(x) c (about s_H + s_T when the
    log-normal mass lies inside [0, l_s]); with it, to exactly ``total_force_n``.
    """
    frame = ContactFrame.from_polygon(polygon)
    p, mask, _ = evaluate_on_frame(params, frame, grid, total_force_n, clamp_negative)
    return GridField(grid, p, mask)


def field_total_force_n(f: GridField) -> float:
    """Integral of the pressure over the in-contact cells [N]."""
    return float(np.sum(np.where(f.mask, f.values, 0.0))) * f.grid.cell_area_m2


def field_cop(f: GridField) -> tuple[float, float]:
    """Centre of pressure (x, y) [m] in the grid's frame; (0, 0) for an unloaded field."""
    v = np.where(f.mask, f.values, 0.0)
    tot = float(v.sum())
    if tot <= 0:
        return 0.0, 0.0
    xs, ys = f.grid.centres()
    return float((v * xs).sum() / tot), float((v * ys).sum() / tot)


_GAUSS_U, _GAUSS_W = np.polynomial.legendre.leggauss(48)


def evaluate_points(params: PressureModelParams, frame: ContactFrame, x_m: np.ndarray,
                    y_m: np.ndarray, clamp_negative: bool = True) -> np.ndarray:
    """The continuum model at points in B [Pa] (no grid): f_nx(x) g+(u) / integral_section g+.

    The section integral is done by 48-point Gauss-Legendre in u; 0 outside the patch. Used to
    sample synthetic PSECR readings from a known field.
    """
    x = np.asarray(x_m, float).ravel()
    y = np.asarray(y_m, float).ravel()
    u, width = frame.lateral_u(x, y)
    inside = ((width > 0) & (np.abs(u) <= 1.0) & (x >= frame.x_rear_m)
              & (x <= frame.x_rear_m + frame.length_m))
    c = params.coefficients_at(x)                                     # (n, N+1)
    V = np.polynomial.legendre.legvander(u, params.legendre_order)    # (n, N+1)
    g = np.einsum("ni,ni->n", V, c)
    Vq = np.polynomial.legendre.legvander(_GAUSS_U, params.legendre_order)
    gq = Vq @ c.T                                                     # (48, n)
    if clamp_negative:
        g, gq = np.maximum(g, 0.0), np.maximum(gq, 0.0)
    integ = 0.5 * (_GAUSS_W[:, None] * gq).sum(axis=0) * width       # integral over y of g+
    f_nx = longitudinal_profile(x - frame.x_rear_m, frame.length_m, params.heel_scale_n,
                                params.heel_mu, params.heel_sigma, params.toe_scale_n,
                                params.toe_mu, params.toe_sigma)
    ok = inside & (integ > 0)
    return np.where(ok, f_nx * g / np.where(ok, integ, 1.0), 0.0).reshape(np.shape(x_m))
