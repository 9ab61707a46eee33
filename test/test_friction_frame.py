"""The compiled per-frame friction step (core/friction/frame_numba.py) agrees with its references:
the beams of a field exactly with the NumPy network builder, the stateful solver's frames over a
stance (carried deflections, patches that grow, shrink and jump) bit for bit with the
pure-Python solver (``backend="python"``), and the predictor's alerts."""

from __future__ import annotations

import numpy as np
import pytest

from shoe_floor_ros.core.friction.material import HARD_SOLE
from shoe_floor_ros.core.friction.network import build_network
from shoe_floor_ros.core.friction.predictor import SlipPredictor, SlipPredictorConfig
from shoe_floor_ros.core.friction.solver import FrictionSolverConfig, StatefulFrictionSolver
from shoe_floor_ros.core.friction.synthetic import footprint_field, gait_profiles, stance
from shoe_floor_ros.core.interfaces import BadInputError, GridField, GridSpec

MU = 0.5
FIELDS = [footprint_field(0.10, 0.07, 0.008, 300.0), footprint_field(0.24, 0.09, 0.005, 700.0, 0.4),
          GridField(GridSpec(0.01, -0.02, 0.008, 1, 1), np.full((1, 1), 5e5), np.ones((1, 1), bool)),
          GridField(GridSpec(0.0, 0.0, 0.01, 3, 2), np.zeros((2, 3)), np.zeros((2, 3), bool))]


def _ragged() -> GridField:
    """A patch with holes, negative values (clamped) and an isolated cell."""
    f = footprint_field(0.12, 0.08, 0.006, 400.0)
    vals, mask = f.values.copy(), f.mask.copy()
    mask[::3, ::4] = False
    vals[mask & (np.arange(vals.size).reshape(vals.shape) % 7 == 0)] = -1e3
    return GridField(f.grid, vals, mask)


@pytest.mark.parametrize("field", [*FIELDS, _ragged()])
def test_compiled_beams_equal_numpy_beams(field: GridField) -> None:
    a = build_network(field, HARD_SOLE, 0.7, backend="numpy")
    b = build_network(field, HARD_SOLE, 0.7, backend="numba")
    for name in ("ix", "iy", "x_m", "y_m", "fz_n", "nb_indptr", "nb_index"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and np.array_equal(x, y), name
    assert (a.kb_n_per_m, a.ke_n_per_m, a.grid) == (b.kb_n_per_m, b.ke_n_per_m, b.grid)


def test_compiled_beams_reject_nan_like_numpy() -> None:
    f = FIELDS[0]
    bad = f.values.copy()
    bad[np.nonzero(f.mask)[0][5], np.nonzero(f.mask)[1][5]] = np.inf
    for backend in ("numpy", "numba"):
        with pytest.raises(BadInputError, match="NaN/Inf"):
            build_network(GridField(f.grid, bad, f.mask), HARD_SOLE, backend=backend)
    outside = f.values.copy()
    outside[~f.mask] = np.nan                      # outside the contact: ignored by both
    assert build_network(GridField(f.grid, outside, f.mask), HARD_SOLE,
                         backend="numba").n_beams == int(f.mask.sum())


def _frames() -> list[tuple[GridField, float, float]]:
    """A stance of fields and demands, the patch growing then shrinking, with a jump in cell
    size (nothing carried) and a demand to global slip and back."""
    out = []
    for k, length in enumerate(np.r_[np.linspace(0.04, 0.24, 8), np.linspace(0.24, 0.06, 6)]):
        fz = 150.0 + 40.0 * k
        f = footprint_field(float(length), 0.09, 0.005, fz, 0.7 - 0.03 * k)
        ratio = [0.2, 0.5, 0.8, 0.95, 1.2, 0.9, 0.3][k % 7]
        out.append((f, -ratio * MU * fz * 0.9, ratio * MU * fz * 0.3))
    out.insert(5, (footprint_field(0.2, 0.09, 0.006, 400.0), -90.0, 10.0))
    return out


def test_pairwise_sum_is_numpys() -> None:
    from shoe_floor_ros.core.friction.frame_numba import pairwise_sum

    rng = np.random.default_rng(3)
    for n in (0, 1, 7, 8, 9, 127, 128, 129, 300, 1649, 5000):
        a = rng.standard_normal(n) * 10.0 ** rng.uniform(-6, 6, n)
        assert pairwise_sum(a, 0, n) == a.sum()


def test_compiled_stateful_frames_equal_pure_python_reference() -> None:
    sa = StatefulFrictionSolver(FrictionSolverConfig(backend="numba"))
    sb = StatefulFrictionSolver(FrictionSolverConfig(backend="python"))
    kinds = set()
    for f, fx, fy in _frames():
        na = build_network(f, HARD_SOLE, backend="numba")
        nb = build_network(f, HARD_SOLE, backend="numpy")
        ra, rb = sa.step(na, fx, fy, MU), sb.step(nb, fx, fy, MU)
        kinds.add("global" if ra.global_slip else
                  "partial" if 0 < ra.slip_fraction < 1 else "other")
        assert (ra.global_slip, ra.iterations, ra.converged) == (rb.global_slip, rb.iterations,
                                                                 rb.converged)
        # bit for bit: the kernel sums in NumPy's (pairwise) order, frame_numba.pairwise_sum
        for name in ("stick", "friction_x_n", "friction_y_n", "deflection_x_m", "deflection_y_m"):
            assert np.array_equal(getattr(ra, name), getattr(rb, name)), name
        assert (ra.capacity_n, ra.residual_n) == (rb.capacity_n, rb.residual_n)
        # the summaries the compiled step takes with the state == the arrays' (NumPy path)
        assert ra.global_slip or None not in (ra.stick_count, ra.slip_normal_n, ra.max_deflection)
        assert (ra.slip_fraction, ra.slip_load_fraction, ra.max_deflection_m()) == (
            rb.slip_fraction, rb.slip_load_fraction, rb.max_deflection_m())
        for name in ("_keys", "_dx", "_dy"):
            assert np.array_equal(getattr(sa, name), getattr(sb, name)), name
    assert {"global", "partial"} <= kinds          # the sequence exercises both regimes


def test_compiled_predictor_alerts_equal_reference() -> None:
    """The predictor over a slipping stance: the same alerts with either backend."""
    _t, rcof, fz = gait_profiles("delayed_slip")
    alerts = {}
    for backend in ("numba", "python"):
        cfg = SlipPredictorConfig(mu_static=0.11, mu_dynamic=0.09,
                                  solver=FrictionSolverConfig(backend=backend))
        pred = SlipPredictor(cfg)
        got = []
        for k, s in enumerate(stance(rcof, fz)):
            f = footprint_field(s.contact_length_m, 0.09, 0.006, s.fz_n, s.heel_fraction)
            _res, al = pred.update(k, f, s.fx_n, s.fy_n, s.fz_n)
            got += [(a.type, a.stamp_ns, a.source, a.sequence) for a in al]
        alerts[backend] = got
    assert alerts["numba"] and alerts["numba"] == alerts["python"]


@pytest.mark.parametrize("relaxation,collective", [(1.3, True), (1.9, True), (0.6, False),
                                                   (1.0, False)])
def test_compiled_stuck_skipping_changes_no_value(relaxation: float, collective: bool) -> None:
    """The compiled sweep skips beams that provably stay stuck (solver_numba.solve_increment);
    over a stance and over the paper's ramp the iterates are the reference's bit for bit, at
    relaxations that move a beam's own last step into its bound (|1 - omega|) both ways."""
    from shoe_floor_ros.core.friction import solver_numba, solver_python

    cfg = FrictionSolverConfig(relaxation=relaxation, collective=collective)
    skipped = 0
    for f, fx, fy in _frames()[:9]:
        net = build_network(f, HARD_SOLE)
        if net.n_beams < 2 or abs(complex(fx, fy)) >= MU * net.total_normal_n:
            continue
        out = []
        for kern in (solver_numba, solver_python):
            px = np.zeros(net.n_beams)
            py = np.zeros(net.n_beams)
            r = kern.solve_ramp(px, py, net.fz_n, net.nb_indptr, net.nb_index, net.kb_n_per_m,
                                net.ke_n_per_m, 0.0, 0.0, fx, fy, 4, MU, relaxation,
                                cfg.tolerance_for(abs(complex(fx, fy)),
                                                  MU * net.total_normal_n, net.n_beams),
                                cfg.max_iterations, collective)
            out.append((r, px, py))
        (ra, pxa, pya), (rb, pxb, pyb) = out
        assert ra[:3] == rb[:3] and np.array_equal(pxa, pxb) and np.array_equal(pya, pyb)
        assert rb[3] == 0
        skipped += ra[3]
    assert skipped > 0, "no beam update was skipped: the test would not see a wrong skip"
    sa = StatefulFrictionSolver(FrictionSolverConfig(relaxation=relaxation, collective=collective))
    sb = StatefulFrictionSolver(FrictionSolverConfig(relaxation=relaxation, collective=collective,
                                                     backend="python"))
    for f, fx, fy in _frames():
        net = build_network(f, HARD_SOLE)
        ra, rb = sa.step(net, fx, fy, MU), sb.step(net, fx, fy, MU)
        assert ra.iterations == rb.iterations
        assert np.array_equal(ra.friction_x_n, rb.friction_x_n)
        assert np.array_equal(ra.deflection_y_m, rb.deflection_y_m)


def test_compiled_carry_of_beams_out_of_key_order_equals_pure_python_reference() -> None:
    """A network built by hand with its beams not in key order (build_network's always are):
    the compiled step's searched carry and sorted store agree with the reference bit for bit."""
    from dataclasses import replace as dc_replace

    rng = np.random.default_rng(7)

    def shuffled(net):  # the same beams in another order, neighbour lists renumbered
        perm = rng.permutation(net.n_beams)
        inv = np.empty_like(perm)
        inv[perm] = np.arange(perm.size)
        counts = np.diff(net.nb_indptr)[perm]
        indptr = np.zeros(perm.size + 1, dtype=np.int64)
        np.cumsum(counts, out=indptr[1:])
        nbr = np.concatenate([inv[net.nb_index[net.nb_indptr[i]:net.nb_indptr[i + 1]]]
                              for i in perm]).astype(np.int64)
        return dc_replace(net, ix=net.ix[perm], iy=net.iy[perm], x_m=net.x_m[perm],
                          y_m=net.y_m[perm], fz_n=net.fz_n[perm], nb_indptr=indptr, nb_index=nbr)

    sa = StatefulFrictionSolver(FrictionSolverConfig(backend="numba"))
    sb = StatefulFrictionSolver(FrictionSolverConfig(backend="python"))
    for f, fx, fy in _frames()[:8]:
        net = build_network(f, HARD_SOLE)
        if net.n_beams > 1:
            net = shuffled(net)
            assert np.any(np.diff(net.keys()) < 0)
        ra, rb = sa.step(net, fx, fy, MU), sb.step(net, fx, fy, MU)
        assert ra.iterations == rb.iterations
        assert np.array_equal(ra.friction_x_n, rb.friction_x_n)
        for name in ("_keys", "_dx", "_dy"):
            assert np.array_equal(getattr(sa, name), getattr(sb, name)), name
