"""Beam network over the contact patch (SFI Sec. 3.2, Fig. 5).

One virtual cantilever beam per grid cell inside the contact (``GridField.mask``), of square
cross-section c x c and height h (sole thickness). Normal load per beam f_z^i = f_n(x_i, y_i) c^2
(pressure in Pa times cell area). Neighbouring beams (4-neighbourhood) are joined by linear
springs of stiffness k_e = ``spring_scale`` * k_b (a reading: the paper gives no value; the
ratio k_e / k_b, not c, then sets the shape of the slip front, see docs/friction.md).
Beams are identified by a key of their cell in the contact frame, so a stateful solver can carry
their state between frames whose grids differ in origin or size.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from shoe_floor_ros.core.friction.frame_numba import build_beams
from shoe_floor_ros.core.friction.material import SoleMaterial
from shoe_floor_ros.core.interfaces import BadInputError, GridField, GridSpec

_KEY_OFFSET = 1 << 20


@dataclass
class BeamNetwork:
    """Beams of one frame. Arrays have one entry per beam (``ix``, ``iy`` index ``grid``)."""

    grid: GridSpec
    ix: np.ndarray              # int64 (N,)
    iy: np.ndarray              # int64 (N,)
    x_m: np.ndarray             # beam centre in the contact frame (N,)
    y_m: np.ndarray
    fz_n: np.ndarray            # normal load per beam f_z^i >= 0 (N,)
    nb_indptr: np.ndarray       # CSR neighbour lists: neighbours of i are nb_index[indptr[i]:indptr[i+1]]
    nb_index: np.ndarray
    kb_n_per_m: float           # bending stiffness k_b
    ke_n_per_m: float           # neighbour spring stiffness k_e

    @property
    def n_beams(self) -> int:
        return int(self.fz_n.shape[0])

    @cached_property
    def total_normal_n(self) -> float:
        """sum f_z^i [N] (taken once: a network's arrays are not changed after it is built)."""
        return float(self.fz_n.sum())

    def keys(self) -> np.ndarray:
        """Cell keys in the contact frame (same cell -> same key across frames of equal c);
        y-major, so the row-major beams of :func:`build_network` come in increasing key order."""
        c = self.grid.cell_size_m
        kx = np.floor(self.x_m / c).astype(np.int64) + _KEY_OFFSET
        ky = np.floor(self.y_m / c).astype(np.int64) + _KEY_OFFSET
        return ky * (2 * _KEY_OFFSET) + kx

    def to_grid(self, values: np.ndarray, fill: float = 0.0) -> np.ndarray:
        """Scatter per-beam ``values`` into a ``(ny, nx)`` array of the beam grid."""
        out = np.full(self.grid.shape, fill, dtype=np.asarray(values).dtype)
        out[self.iy, self.ix] = values
        return out

    def mask(self) -> np.ndarray:
        m = np.zeros(self.grid.shape, dtype=bool)
        m[self.iy, self.ix] = True
        return m


def resample_field(field: GridField, cell_size_m: float) -> GridField:
    """The pressure field on a grid of ``cell_size_m`` cells over the same box.

    Each new cell takes the value and mask of the source cell containing its centre; the total
    force sum(p c^2) is rescaled to the source's so the load is conserved.
    """
    g = field.grid
    if abs(cell_size_m - g.cell_size_m) <= 1e-12 * g.cell_size_m:
        return field
    x1 = g.origin_x_m + g.nx * g.cell_size_m
    y1 = g.origin_y_m + g.ny * g.cell_size_m
    ng = GridSpec.covering(g.origin_x_m, x1, g.origin_y_m, y1, cell_size_m)
    xc, yc = ng.centres()
    sx = np.floor((xc - g.origin_x_m) / g.cell_size_m).astype(np.int64)
    sy = np.floor((yc - g.origin_y_m) / g.cell_size_m).astype(np.int64)
    inside = (sx >= 0) & (sx < g.nx) & (sy >= 0) & (sy < g.ny)
    sxc, syc = np.clip(sx, 0, max(g.nx - 1, 0)), np.clip(sy, 0, max(g.ny - 1, 0))
    mask = inside & field.mask[syc, sxc]
    vals = np.where(mask, field.values[syc, sxc], 0.0)
    src_total = float(np.sum(np.where(field.mask, field.values, 0.0))) * g.cell_area_m2
    new_total = float(vals.sum()) * ng.cell_area_m2
    if new_total > 0.0 and src_total > 0.0:
        vals = vals * (src_total / new_total)
    return GridField(ng, vals, mask)


def build_network(field: GridField, material: SoleMaterial, spring_scale: float = 1.0,
                  cell_size_m: float | None = None, backend: str = "numpy") -> BeamNetwork:
    """Beams from a pressure field [Pa] (SFI Sec. 3.2: f_z^i = f_n c^2).

    Raises :class:`BadInputError` for NaN/Inf pressure inside the contact. Negative pressure
    (possible from a fitted polynomial) is clamped to 0: such beams carry no friction.
    ``backend="numba"``: the same beams from the compiled
    :func:`~shoe_floor_ros.core.friction.frame_numba.build_beams` (this NumPy code is its
    reference).
    """
    if cell_size_m is not None and cell_size_m > 0:
        field = resample_field(field, cell_size_m)
    g = field.grid
    if not (np.isfinite(spring_scale) and spring_scale >= 0):
        raise BadInputError(f"spring_scale must be >= 0, got {spring_scale}")
    mask = np.asarray(field.mask, dtype=bool)
    vals = np.asarray(field.values, dtype=np.float64)
    c = g.cell_size_m
    kb = material.bending_stiffness_n_per_m(c)
    if backend == "numba":
        ix, iy, x, y, fz, indptr, nb_index, finite = build_beams(
            vals, mask, float(g.origin_x_m), float(g.origin_y_m), float(c))
        if not finite:
            raise BadInputError("pressure field has NaN/Inf inside the contact")
        return BeamNetwork(g, ix, iy, x, y, fz, indptr, nb_index, kb, spring_scale * kb)
    if not np.all(np.isfinite(vals[mask])):
        raise BadInputError("pressure field has NaN/Inf inside the contact")
    iy, ix = np.nonzero(mask)
    ix = ix.astype(np.int64)
    iy = iy.astype(np.int64)
    fz = np.maximum(vals[iy, ix], 0.0) * c * c
    x = g.origin_x_m + (ix + 0.5) * c
    y = g.origin_y_m + (iy + 0.5) * c
    index = np.full(g.shape, -1, dtype=np.int64)
    index[iy, ix] = np.arange(ix.size, dtype=np.int64)
    counts = np.zeros(ix.size, dtype=np.int64)
    nbs: list[np.ndarray] = []
    for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        jx, jy = ix + dx, iy + dy
        ok = (jx >= 0) & (jx < g.nx) & (jy >= 0) & (jy < g.ny)
        j = np.full(ix.size, -1, dtype=np.int64)
        j[ok] = index[jy[ok], jx[ok]]
        nbs.append(j)
        counts += j >= 0
    nb_mat = np.stack(nbs, axis=1)                       # (N, 4), -1 = none
    indptr = np.zeros(ix.size + 1, dtype=np.int64)
    np.cumsum(counts, out=indptr[1:])
    nb_index = nb_mat[nb_mat >= 0].astype(np.int64)      # row-major: keeps per-beam order
    return BeamNetwork(g, ix, iy, x, y, fz, indptr, nb_index, kb, spring_scale * kb)
