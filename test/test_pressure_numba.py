"""The numba per-frame pressure estimate against its NumPy reference (``use_numba = False``):
the same field, parameters, COP, flags and notes on stance sweeps under every estimator option
and on the hard cases (tiny patch, under-determined sections, dead units, edge of stance,
bad units, ties, a posed contour).

Tolerances: the lateral fit, the contact mask and the field for given parameters agree to
rounding (1e-12); the longitudinal fit's result to 1e-8 relative when its solve converged (worst
seen 1.6e-9). A fit
that used a whole solve's iteration budget stopped wherever the budget ran out, and 1e-13
differences in its inputs move that point by up to ~1e-5 relative (as between the numba and
NumPy LM alone): there the parameters are compared at 1e-4 and the field is checked against the
NumPy forward model of the numba path's own parameters (1e-12)."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator

import numpy as np
import pytest

from shoe_floor_ros.core.interfaces import (
    CalibratedPsecrFrame,
    ContactPolygon,
    ContourSource,
    ForceInput,
    GridSpec,
)
from shoe_floor_ros.core.pressure.contact_frame import ContactFrame
from shoe_floor_ros.core.pressure.estimator import (
    PressureEstimate,
    PressureEstimator,
    PressureEstimatorConfig,
)
from shoe_floor_ros.core.pressure.lateral_numba import solve_small_nb
from shoe_floor_ros.core.pressure.model import contact_mask, evaluate_on_frame, grid_axes
from shoe_floor_ros.core.pressure.synthetic import synthetic_case

REL = 1e-8             # the fit's result, converged solves (measured worst 1.6e-9)
REL_EXACT = 1e-12      # lateral fit, mask, field for given parameters
REL_CAPPED = 1e-4      # the fit's result when a solve ended on its iteration cap
STATUS_SATURATED, STATUS_DEAD = 1, 2
Frame = tuple[ContactPolygon, ForceInput, CalibratedPsecrFrame, float | None, GridSpec | None]


def close(a: float, b: float, scale: float = 1.0, rel: float = REL) -> bool:
    return abs(a - b) <= rel * max(scale, abs(b))


def assert_own_field(a: PressureEstimate, poly: ContactPolygon, fz: float) -> None:
    """The numba field, total and COP are the NumPy forward model of its own parameters."""
    p, mask, _ = evaluate_on_frame(a.params, ContactFrame.from_polygon(poly), a.field.grid,
                                   total_force_n=fz, use_numba=False)
    assert np.array_equal(mask, a.field.mask)
    assert np.abs(p - a.field.values).max() <= REL_EXACT * float(p.max())
    gx, gy = grid_axes(a.field.grid)
    assert close(a.cop_x_m, float(p.sum(axis=0) @ gx) / p.sum(), a.contact_length_m, REL_EXACT)
    assert close(a.cop_y_m, float(p.sum(axis=1) @ gy) / p.sum(), a.contact_length_m, REL_EXACT)
    assert close(a.total_force_n, fz, rel=REL_EXACT)


def edge_cell_count(a: PressureEstimate, poly: ContactPolygon) -> int:
    """In-contact cells whose centre is on the contour (u = +-1)."""
    if not a.valid:
        return 0
    mask, u, _ = contact_mask(ContactFrame.from_polygon(poly), a.field.grid)
    return int((mask & (np.abs(u) == 1.0)).sum())


def assert_agree(a: PressureEstimate, b: PressureEstimate, max_iterations: int = 12,
                 edge_cells: int = 0) -> None:
    """``a`` (numba) equals ``b`` (NumPy reference); tolerances in the module docstring."""
    rel = REL if a.iterations < max_iterations else REL_CAPPED
    assert (a.valid, a.flags, a.notes, a.contour_source) == (b.valid, b.flags, b.notes,
                                                             b.contour_source)
    assert (a.used_units, a.dropped_units, a.underdetermined_sections, a.iterations) == (
        b.used_units, b.dropped_units, b.underdetermined_sections, b.iterations)
    assert a.field.grid == b.field.grid
    assert np.array_equal(a.field.mask, b.field.mask)
    assert np.all(np.isfinite(a.field.values)) and np.all(a.field.values >= 0)
    pmax = float(np.abs(b.field.values).max()) if b.field.values.size else 0.0
    assert np.abs(a.field.values - b.field.values).max(initial=0.0) <= rel * pmax
    length = max(b.contact_length_m, 1e-3)
    for name in ("measured_cop_x_m", "measured_cop_y_m", "contact_length_m"):
        assert close(getattr(a, name), getattr(b, name), length, REL_EXACT), name
    for name in ("cop_x_m", "cop_y_m"):
        assert close(getattr(a, name), getattr(b, name), length, rel), name
    assert close(a.total_force_n, b.total_force_n, rel=REL_EXACT)
    # cells on the contour edge (|u| = 1) have g = 0 up to rounding: their sign may differ
    n_in = max(int(b.field.mask.sum()), 1)
    assert abs(a.clamped_fraction - b.clamped_fraction) * n_in <= edge_cells + 1e-9
    pa, pb = a.params, b.params
    for name in ("heel_scale_n", "toe_scale_n"):
        assert close(getattr(pa, name), getattr(pb, name), rel=REL_EXACT), name
    for name in ("heel_mu", "toe_mu", "heel_sigma", "toe_sigma"):
        assert close(getattr(pa, name), getattr(pb, name), rel=rel), name
    assert (pa.legendre_order, pa.section_interpolation) == (pb.legendre_order,
                                                             pb.section_interpolation)
    assert pa.section_x_m.shape == pb.section_x_m.shape
    assert np.allclose(pa.section_x_m, pb.section_x_m, rtol=REL_EXACT, atol=REL_EXACT * length)
    assert pa.legendre_coefficients.shape == pb.legendre_coefficients.shape
    assert np.allclose(pa.legendre_coefficients, pb.legendre_coefficients, rtol=REL_EXACT,
                       atol=REL_EXACT)


def run_both(cfg: PressureEstimatorConfig, frames: list[Frame]) -> list[PressureEstimate]:
    """Each frame through a numba and a reference estimator (warm-started alike); both agree."""
    fast = PressureEstimator(dataclasses.replace(cfg, use_numba=True))
    ref = PressureEstimator(dataclasses.replace(cfg, use_numba=False))
    out = []
    for poly, forces, ps, s, grid in frames:
        a = fast.estimate(poly, forces, ps, s, grid=grid)
        b = ref.estimate(poly, forces, ps, s, grid=grid)
        assert_agree(a, b, cfg.max_iterations, edge_cell_count(a, poly))
        if a.valid:
            assert_own_field(a, poly, forces.normal_force_n)
        out.append(a)
    return out


def stance(n: int, seed: int, noise: float = 0.05, grid: bool = False) -> list[Frame]:
    rng = np.random.default_rng(seed)
    frames: list[Frame] = []
    for s in np.linspace(0.02, 0.98, n):
        c = synthetic_case(float(s), noise_rel=noise, rng=rng)
        frames.append((c.polygon, c.forces, c.psecr, float(s), c.truth.grid if grid else None))
    return frames


def test_stance_sweep_default() -> None:
    res = run_both(PressureEstimatorConfig(), stance(30, 1) + stance(10, 2, noise=0.2, grid=True))
    assert all(r.valid for r in res)
    assert any(r.flags for r in res)                 # the edge-of-stance frames are in


@pytest.mark.parametrize("change", [
    {"legendre_order": 1}, {"legendre_order": 2}, {"legendre_order": 3}, {"legendre_order": 4},
    {"section_interpolation": "nearest"}, {"lateral_refinements": 0},
    {"lateral_refinements": 4}, {"tie_peaks": True}, {"fit_sigma": False},
    {"sigma_mode": "stance", "sigma_stance_frames": 3}, {"cell_size_m": 0.002},
    {"cell_size_m": 0.01}, {"restart_cost": 0.0}, {"max_iterations": 1}])
def test_stance_sweep_options(change: dict[str, object]) -> None:
    run_both(dataclasses.replace(PressureEstimatorConfig(), **change), stance(9, 3))


def hard_frames() -> Iterator[tuple[str, Frame]]:
    case = synthetic_case(0.46)
    ps, poly, forces, grid = case.psecr, case.polygon, case.forces, case.truth.grid

    def with_ps(**kw: object) -> CalibratedPsecrFrame:
        return dataclasses.replace(ps, **{k: np.asarray(v).copy() for k, v in kw.items()})

    keep = np.zeros(len(ps.force_n), bool)
    for s in np.unique(ps.section_index):
        keep[np.flatnonzero(ps.section_index == s)[0]] = True
    yield "one unit per section", (poly, forces, CalibratedPsecrFrame(
        ps.force_n[keep], ps.status[keep], ps.unit_x_m[keep], ps.unit_y_m[keep],
        ps.section_index[keep]), 0.46, grid)
    fr = ContactFrame.from_polygon(poly)
    i = int(np.flatnonzero(ps.section_index == 5)[-1])
    y, f = ps.unit_y_m.copy(), ps.force_n.copy()
    y[i] = float(fr.branches(np.array([ps.unit_x_m[ps.section_index == 5].mean()]))[1][0])
    f[i] = 0.8
    yield "unit on the contour edge", (poly, forces, with_ps(unit_y_m=y, force_n=f), 0.46, grid)
    y, f = ps.unit_y_m.copy(), ps.force_n.copy()
    j0, j1 = np.flatnonzero(ps.section_index == 0)[:2]   # two units at one y, different loads
    y[j1], f[j1] = y[j0], 2.0 * f[j0] + 0.1
    yield "tied unit positions", (poly, forces, with_ps(unit_y_m=y, force_n=f), 0.46, grid)
    yield "all-zero PSECR", (poly, forces, with_ps(force_n=np.zeros_like(ps.force_n)), 0.46, grid)
    st, f = ps.status.copy(), ps.force_n.copy()
    st[3], f[3], st[17], f[17] = STATUS_DEAD, 0.0, STATUS_SATURATED, 1e6
    yield "dead and saturated units", (poly, forces, with_ps(status=st, force_n=f), 0.46, grid)
    f = ps.force_n.copy()
    f[5], f[6] = np.nan, -3.0
    yield "NaN and negative unit", (poly, forces, with_ps(force_n=f), 0.46, grid)
    x = ps.unit_x_m.copy()
    x[7] = np.nan
    yield "NaN unit position", (poly, forces, with_ps(unit_x_m=x), 0.46, grid)
    perm = np.random.default_rng(4).permutation(len(ps.force_n))
    yield "units in shuffled order", (poly, forces, CalibratedPsecrFrame(
        ps.force_n[perm], ps.status[perm], ps.unit_x_m[perm], ps.unit_y_m[perm],
        ps.section_index[perm]), 0.46, grid)
    yield "empty PSECR, no split", (poly, dataclasses.replace(forces, heel_force_n=0.0,
                                                              toe_force_n=0.0),
                                    CalibratedPsecrFrame.empty(), 0.46, grid)
    tiny = ContactPolygon(np.array([0.0, 0.002, 0.002, 0.0]),
                          np.array([-0.001, -0.001, 0.001, 0.001]), ContourSource.VISION)
    yield "one-cell patch at heel strike", (tiny, ForceInput(60.0, 0.0, -0.06, 60.0, 0.0),
                                            ps, 0.0, None)
    for l_s in (1e-3, 1e-6, 1e-9):
        sliver = ContactPolygon(np.array([0.0, l_s, l_s, 0.0]),
                                np.array([-0.03, -0.03, 0.03, 0.03]))
        yield f"sliver {l_s:g} m", (sliver, forces, ps, 0.05, None)
    yield "zero-area contour", (ContactPolygon(np.zeros(3), np.array([-0.03, 0.0, 0.03])),
                                forces, ps, 0.05, None)
    x = poly.x_m.copy()
    x[3] = np.inf
    yield "non-finite contour", (dataclasses.replace(poly, x_m=x), forces, ps, 0.46, None)
    yield "below the contact threshold", (poly, ForceInput(5.0, 0.0, 0.0, 3.0, 2.0), ps, None,
                                          None)
    yield "non-finite wrench", (poly, dataclasses.replace(forces, moment_x_nm=np.nan), ps, 0.5,
                                None)
    posed = dataclasses.replace(poly, origin_in_shoe_x_m=0.012, origin_in_shoe_y_m=-0.004,
                                heading_in_shoe_rad=0.09)
    yield "posed contour", (posed, forces, ps, 0.46, None)
    late = synthetic_case(0.97)
    yield "edge of stance, toe only", (late.polygon, late.forces, late.psecr, 0.97, None)
    early = synthetic_case(0.03)
    yield "edge of stance, heel only", (early.polygon, early.forces, early.psecr, 0.03, None)


HARD = list(hard_frames())


@pytest.mark.parametrize("name", [n for n, _ in HARD])
def test_hard_case(name: str) -> None:
    frame = dict(HARD)[name]
    run_both(PressureEstimatorConfig(), [frame])          # cold
    run_both(PressureEstimatorConfig(), [*stance(3, 5)[1:2], frame])   # warm-started


@pytest.mark.parametrize("refinements", [0, 2])
def test_hard_cases_in_one_sequence(refinements: int) -> None:
    # without refinements the rows keep the S_Cx normalisation (and its sort of ties)
    cfg = PressureEstimatorConfig(lateral_refinements=refinements)
    res = run_both(cfg, [f for _, f in HARD] * 2)
    assert any(not r.valid for r in res) and any(r.underdetermined_sections for r in res)
    assert any("nearest cell" in " ".join(r.notes) for r in res)


def test_small_solver_matches_lapack() -> None:
    rng = np.random.default_rng(8)
    for n in (1, 2, 3, 4):
        a = rng.normal(size=(n, n)) + n * np.eye(n)
        b = rng.normal(size=n)
        x = b.copy()
        assert solve_small_nb(a.copy(), x)
        assert np.allclose(x, np.linalg.solve(a, b), rtol=1e-12, atol=1e-12)
    assert not solve_small_nb(np.zeros((2, 2)), np.ones(2))


PRESSURE_KERNEL_MODULES = ("estimate_numba", "lateral_numba", "field_numba", "frame_numba",
                           "longitudinal_fit", "outline_numba", "model")


def test_pressure_kernels_release_the_gil_and_load_from_the_cache() -> None:
    """Every pressure numba kernel is compiled ``nogil`` (a threaded pipeline runs it beside
    the friction stage) and cached; a fresh process loads the per-frame kernels from the cache
    instead of compiling them."""
    import importlib
    import subprocess
    import sys

    from numba.core.dispatcher import Dispatcher

    kernels = []
    for name in PRESSURE_KERNEL_MODULES:
        mod = importlib.import_module(f"shoe_floor_ros.core.pressure.{name}")
        kernels += [(f"{name}.{k}", f) for k, f in vars(mod).items()
                    if isinstance(f, Dispatcher) and f.py_func.__module__ == mod.__name__]
    assert len(kernels) >= 20
    for name, f in kernels:
        assert f.targetoptions.get("nogil") is True, name
        assert type(f._cache).__name__ == "FunctionCache", name
    from shoe_floor_ros.core.pressure.synthetic import warm_up_estimator

    warm_up_estimator(PressureEstimator())          # compiled (and cached) here if not yet
    code = ("from shoe_floor_ros.core.pressure.estimator import PressureEstimator\n"
            "from shoe_floor_ros.core.pressure.synthetic import warm_up_estimator\n"
            "from shoe_floor_ros.core.pressure import estimate_numba as e, outline_numba as o\n"
            "warm_up_estimator(PressureEstimator())\n"
            "for f in (e.estimate_frame_nb, o.outline_between_nb):\n"
            "    print(len(f.stats.cache_hits), len(f.stats.cache_misses))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=300).stdout.split()
    assert out == ["1", "0", "1", "0"], out
