"""Beam-spring friction core (SFI Sec. 3.2, Algorithm 1): guarantees and hard cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shoe_floor_ros.core.friction.material import (
    HARD_SOLE,
    SOFT_SOLE,
    SoleMaterial,
    beam_bending_stiffness_n_per_m,
    shore_a_to_youngs_pa,
)
from shoe_floor_ros.core.friction.network import build_network, resample_field
from shoe_floor_ros.core.friction.predictor import SlipPredictor, SlipPredictorConfig
from shoe_floor_ros.core.friction.solver import (
    FrictionSolverConfig,
    StatefulFrictionSolver,
    solve_ramp_frame,
)
from shoe_floor_ros.core.friction.synthetic import footprint_field
from shoe_floor_ros.core.interfaces import BadInputError, GridField, GridSpec

MU = 0.5


def _net(length=0.10, width=0.07, c=0.008, fz=300.0, heel=0.9, material=HARD_SOLE, k=1.0):
    return build_network(footprint_field(length, width, c, fz, heel), material, k)


def _check_guarantees(res, tol_rel=1e-4):
    """MODELS Sec. 3: balance, friction cone, slipping beams on the cone, finite."""
    cap = res.mu * res.network.fz_n
    fn = np.hypot(res.friction_x_n, res.friction_y_n)
    for a in (res.friction_x_n, res.friction_y_n, res.deflection_x_m, res.deflection_y_m):
        assert np.all(np.isfinite(a))
    assert np.all(fn <= cap + 1e-9)
    slip = ~res.stick
    assert np.allclose(fn[slip], cap[slip], rtol=1e-3, atol=1e-4)
    if not res.global_slip:
        sx, sy = res.friction_x_n.sum(), res.friction_y_n.sum()
        err = math.hypot(sx - res.applied_x_n, sy - res.applied_y_n)
        # balance to round-off, or (no stick margin left to absorb it) the solver's residual
        assert err <= 1e-9 * max(1.0, res.demand_n) or err == pytest.approx(res.residual_n), err
        assert res.residual_n <= tol_rel * max(1.0, res.demand_n)   # solver residual small


def test_gent_shore_a_and_bending_stiffness():
    # MODELS Sec. 5: E[MPa] = 0.0981 (56 + 7.62 S) / (0.138 (254 - 2.54 S))
    assert shore_a_to_youngs_pa(70) == pytest.approx(0.0981 * (56 + 533.4) / (0.138 * 76.2) * 1e6)
    assert 5.0e6 < HARD_SOLE.youngs_pa < 6.0e6
    assert 1.0e6 < SOFT_SOLE.youngs_pa < 1.3e6
    c, h, e = 0.005, 0.005, 5e6
    assert beam_bending_stiffness_n_per_m(e, c, h) == pytest.approx(3 * e * (c**4 / 12) / h**3)
    with pytest.raises(ValueError):
        shore_a_to_youngs_pa(float("nan"))
    with pytest.raises(ValueError):
        SoleMaterial(-1.0, 0.005)


def test_network_from_pressure_field():
    f = footprint_field(0.10, 0.07, 0.008, 300.0)
    net = build_network(f, HARD_SOLE)
    assert net.n_beams == int(f.mask.sum())
    assert net.total_normal_n == pytest.approx(300.0)          # f_z = p c^2
    # neighbours are symmetric 4-neighbours
    pairs = {(i, int(j)) for i in range(net.n_beams)
             for j in net.nb_index[net.nb_indptr[i]:net.nb_indptr[i + 1]]}
    assert all((j, i) in pairs for i, j in pairs)
    assert max(np.diff(net.nb_indptr)) <= 4
    coarse = resample_field(f, 0.016)
    assert coarse.grid.cell_size_m == 0.016
    assert (coarse.values.sum() * coarse.grid.cell_area_m2) == pytest.approx(300.0)


def test_numba_matches_pure_python_reference():
    net = _net()
    for fx, fy in ((-60.0, -10.0), (-140.0, 20.0)):
        a = solve_ramp_frame(net, fx, fy, MU, FrictionSolverConfig(backend="numba"))
        b = solve_ramp_frame(net, fx, fy, MU, FrictionSolverConfig(backend="python"))
        assert 0.0 < a.slip_fraction < 1.0
        assert a.iterations == b.iterations
        for x, y in ((a.friction_x_n, b.friction_x_n), (a.friction_y_n, b.friction_y_n),
                     (a.deflection_x_m, b.deflection_x_m), (a.deflection_y_m, b.deflection_y_m)):
            assert np.max(np.abs(x - y)) <= 1e-9
        assert np.array_equal(a.stick, b.stick)
    # stateful mode too, over a few frames
    sa = StatefulFrictionSolver(FrictionSolverConfig(backend="numba"))
    sb = StatefulFrictionSolver(FrictionSolverConfig(backend="python"))
    for k in range(4):
        f = -40.0 * (k + 1)
        ra, rb = sa.step(net, f, 5.0, MU), sb.step(net, f, 5.0, MU)
        assert np.max(np.abs(ra.deflection_x_m - rb.deflection_x_m)) <= 1e-9
        assert np.max(np.abs(ra.friction_x_n - rb.friction_x_n)) <= 1e-9


def test_collective_step_lowers_the_energy_and_survives_tiny_slips() -> None:
    """Consistency check of the collective step's closed form (its smooth energy terms exactly
    quadratic in the common move t, the Coulomb terms summed over the moving beams): a step
    it takes lowers the reference's full energy E(p); a step it refuses moves nothing; the
    numba kernel takes the same decisions, bit for bit; a beam that only just slipped (huge
    Coulomb curvature) gives no division by zero and no NaN."""
    from shoe_floor_ros.core.friction import solver_numba, solver_python

    net = _net()
    n = net.n_beams
    rng = np.random.default_rng(5)
    taken = refused = 0
    for trial in range(200):
        prx, pry = rng.normal(0, 1e-4, n), rng.normal(0, 1e-4, n)
        slip = rng.random(n) < rng.uniform(0.5, 1.0)
        scale = 10.0 ** rng.uniform(-7, -4)
        px = prx + np.where(slip, rng.normal(0, scale, n), 0.0)
        py = pry + np.where(slip, rng.normal(0, scale, n), 0.0)
        cap = MU * net.fz_n * rng.uniform(0.2, 2.0)
        fx, fy = rng.normal(0, 50.0, 2)
        args = (prx, pry, cap, net.nb_indptr, net.nb_index, net.kb_n_per_m, net.ke_n_per_m, fx, fy)
        e0 = solver_python.energy(px, py, *args)
        qx, qy = px.copy(), py.copy()
        rx, ry = px.copy(), py.copy()
        moved = solver_python.collective_step(qx, qy, *args, np.zeros(n, np.int64))
        moved_nb = solver_numba.collective_step(rx, ry, *args, np.zeros(n, np.int64))
        assert moved == moved_nb and np.array_equal(qx, rx) and np.array_equal(qy, ry), trial
        if moved:
            taken += 1
            assert solver_python.energy(qx, qy, *args) < e0 + 1e-12 * abs(e0), trial
        else:
            refused += 1
            assert np.array_equal(qx, px) and np.array_equal(qy, py), trial
    assert taken > 20, (taken, refused)
    # a beam that only just slipped (1e-300 m .. 1e-20 m): its Coulomb curvature cap / |d| is
    # huge (or inf); the step stays finite or is refused, never a division by zero or a NaN
    for tiny in (1e-20, 1e-160, 1e-300, 5e-324):
        prx, pry = np.zeros(n), np.zeros(n)
        px, py = rng.normal(0, 1e-5, n), rng.normal(0, 1e-5, n)
        px[0], py[0] = tiny, 0.0
        args = (prx, pry, MU * net.fz_n, net.nb_indptr, net.nb_index, net.kb_n_per_m,
                net.ke_n_per_m, 30.0, -10.0)
        for mod in (solver_python, solver_numba):
            qx, qy = px.copy(), py.copy()
            mod.collective_step(qx, qy, *args, np.zeros(n, np.int64))
            assert np.all(np.isfinite(qx)) and np.all(np.isfinite(qy)), (tiny, mod.__name__)


@pytest.mark.parametrize("ratio", [0.1, 0.5, 0.9, 0.99])
def test_force_balance_and_friction_cone(ratio):
    net = _net(c=0.006)
    cap = MU * net.total_normal_n
    res = solve_ramp_frame(net, -ratio * cap * 0.8, ratio * cap * 0.6, MU)
    assert not res.global_slip
    assert res.converged
    _check_guarantees(res)


def test_slip_starts_at_low_load_beams():
    net = _net(c=0.006)
    res = solve_ramp_frame(net, -0.4 * MU * net.total_normal_n, 0.0, MU)
    slip = ~res.stick
    assert 0 < slip.sum() < net.n_beams
    assert net.fz_n[slip].mean() < 0.5 * net.fz_n[res.stick].mean()


def test_global_slip_exactly_at_capacity():
    net = _net()
    cap = MU * net.total_normal_n
    below = solve_ramp_frame(net, -cap * (1 - 1e-6), 0.0, MU)
    assert not below.global_slip
    _check_guarantees(below, tol_rel=1e-3)
    at = solve_ramp_frame(net, -cap, 0.0, MU)
    assert at.global_slip and at.slip_fraction == 1.0
    # equal up to the rounding of the field's normalisation: still global slip, in both modes
    assert solve_ramp_frame(net, -cap * (1 - 1e-12), 0.0, MU).global_slip
    assert StatefulFrictionSolver().step(net, -cap * (1 - 1e-12), 0.0, MU).global_slip
    assert at.friction_x_n.sum() == pytest.approx(-cap)
    assert np.allclose(np.hypot(at.friction_x_n, at.friction_y_n), MU * net.fz_n)
    above = StatefulFrictionSolver().step(net, 0.0, cap * 1.5, MU)
    assert above.global_slip and above.friction_y_n.sum() == pytest.approx(cap)
    _check_guarantees(above)


def test_friction_exactly_mu_times_normal_force():
    """Hard case: F_f exactly mu F_n is global slip (|F_f| >= mu sum f_z), no NaN."""
    for mu in (0.05, 0.3, 1.05):
        net = _net()
        fn = float(net.fz_n.sum())
        res = StatefulFrictionSolver().step(net, mu * fn, 0.0, mu)
        assert res.global_slip
        assert np.all(np.isfinite(res.deflection_x_m))


def test_beams_with_zero_normal_force():
    f = footprint_field(0.10, 0.07, 0.008, 300.0)
    vals = f.values.copy()
    vals[:, : f.grid.nx // 3] = 0.0                      # rear third unloaded
    vals[f.mask & (vals < 0)] = 0.0
    net = build_network(GridField(f.grid, vals, f.mask), HARD_SOLE)
    assert np.any(net.fz_n == 0.0)
    res = solve_ramp_frame(net, -0.3 * MU * net.total_normal_n, 0.0, MU)
    _check_guarantees(res)
    zero = net.fz_n == 0.0
    assert np.all(res.friction_x_n[zero] == 0.0) and not res.stick[zero].any()


def test_zero_resultant_force():
    net = _net()
    for solve in (lambda: solve_ramp_frame(net, 0.0, 0.0, MU),
                  lambda: StatefulFrictionSolver().step(net, 0.0, 0.0, MU)):
        res = solve()
        assert not res.global_slip
        assert res.stick.all()
        assert np.all(res.friction_x_n == 0.0) and np.all(res.deflection_x_m == 0.0)
    # all load gone from the patch and no demand: still no NaN
    zero = build_network(GridField(GridSpec(0, 0, 0.01, 3, 3), np.zeros((3, 3)),
                                   np.ones((3, 3), bool)), HARD_SOLE)
    res = solve_ramp_frame(zero, 0.0, 0.0, MU)
    assert np.all(np.isfinite(res.friction_x_n))


@pytest.mark.parametrize("mu", [0.05, 1.05, 1e-6])
def test_small_and_large_mu(mu):
    net = _net()
    cap = mu * net.total_normal_n
    res = solve_ramp_frame(net, -0.7 * cap, 0.1 * cap, mu)
    assert not res.global_slip
    _check_guarantees(res, tol_rel=1e-3)
    assert solve_ramp_frame(net, -1.01 * cap, 0.0, mu).global_slip


def test_one_beam_patch():
    g = GridSpec(0.0, -0.004, 0.008, 1, 1)
    net = build_network(GridField(g, np.full((1, 1), 40.0 / 0.008**2), np.ones((1, 1), bool)),
                        HARD_SOLE)
    assert net.n_beams == 1 and net.total_normal_n == pytest.approx(40.0)
    res = solve_ramp_frame(net, -10.0, 3.0, MU)
    assert not res.global_slip and res.stick.all()
    assert res.friction_x_n[0] == pytest.approx(-10.0) and res.friction_y_n[0] == pytest.approx(3.0)
    st = StatefulFrictionSolver()
    assert st.step(net, -10.0, 0.0, MU).stick.all()
    assert st.step(net, -20.0, 0.0, MU).global_slip          # 20 N = mu * 40 N


def test_patch_jumps_in_size_between_frames():
    st = StatefulFrictionSolver()
    sizes = [(0.02, 0.02), (0.24, 0.09), (0.01, 0.01), (0.15, 0.08)]
    for k, (length, width) in enumerate(sizes * 2):
        f = footprint_field(length, width, 0.004, 200.0 + 50 * k)
        net = build_network(f, HARD_SOLE)
        res = st.step(net, -0.3 * MU * net.total_normal_n, 0.05 * net.total_normal_n, MU)
        assert res.beam_count == net.n_beams
        _check_guarantees(res, tol_rel=1e-3)


def test_beams_entering_start_undeformed_and_leaving_are_dropped():
    st = StatefulFrictionSolver()
    small = build_network(footprint_field(0.05, 0.05, 0.005, 200.0), HARD_SOLE)
    res = st.step(small, -40.0, 0.0, MU)
    big = build_network(footprint_field(0.10, 0.05, 0.005, 200.0), HARD_SOLE)
    dx, _dy = st._carried(big)
    old = np.isin(big.keys(), small.keys())
    assert old.any() and (~old).any()
    assert np.all(dx[~old] == 0.0)                              # entering: undeformed
    lut = dict(zip(small.keys().tolist(), res.deflection_x_m.tolist(), strict=True))
    assert np.allclose(dx[old], [lut[k] for k in big.keys()[old].tolist()])
    st.step(big, -40.0, 0.0, MU)
    assert st._keys.size == big.n_beams                         # state follows the patch


def test_bounded_iterations():
    net = _net(c=0.005)
    cfg = FrictionSolverConfig(max_iterations=3, ramp_step_n=1000.0, tolerance_n=1e-12)
    res = solve_ramp_frame(net, -0.95 * MU * net.total_normal_n, 0.0, MU, cfg)
    assert res.iterations <= 3 and not res.converged
    assert np.all(np.isfinite(res.friction_x_n))
    assert np.all(np.hypot(res.friction_x_n, res.friction_y_n) <= MU * net.fz_n + 1e-12)


def test_stateful_substeps_equal_per_frame_ramp():
    """Path consistency: from rest, stateful with n sub-steps == the paper's ramp of n steps."""
    net = _net()
    cfg = FrictionSolverConfig(ramp_step_n=20.0, substeps=math.ceil(100.0 / 20.0))
    a = solve_ramp_frame(net, -100.0, 0.0, MU, cfg)
    b = StatefulFrictionSolver(cfg).step(net, -100.0, 0.0, MU)
    assert np.allclose(a.friction_x_n, b.friction_x_n, atol=1e-9)


def test_nan_inputs_are_counted_and_dropped():
    f = footprint_field(0.10, 0.07, 0.008, 300.0)
    bad = f.values.copy()
    bad[f.mask] = np.where(np.arange(f.mask.sum()) == 3, np.nan, bad[f.mask])
    with pytest.raises(BadInputError):
        build_network(GridField(f.grid, bad, f.mask), HARD_SOLE)
    pred = SlipPredictor(SlipPredictorConfig())
    assert pred.update(1, GridField(f.grid, bad, f.mask), -50.0, 0.0, 300.0) == (None, [])
    assert pred.update(2, f, float("nan"), 0.0, 300.0) == (None, [])
    assert pred.counters.bad_input == 2
    with pytest.raises(ValueError):
        solve_ramp_frame(build_network(f, HARD_SOLE), float("inf"), 0.0, MU)
    res, _ = pred.update(3, f, -50.0, 0.0, 300.0, vision_slip_fraction=float("nan"))
    assert res is not None and np.all(np.isfinite(res.friction_x_n))


def test_predictor_gives_no_onset_at_toe_off_unloading() -> None:
    """Named hard case: toe-off on soap. RCOF 0.09 (< mu 0.1) through the stance, then, with the
    foot unloading to 60 N, a few newtons of shear noise push it to 0.12: no onset; with the gate
    off the same samples give one (the test can fail)."""
    from shoe_floor_ros.core.friction.synthetic import footprint_field

    def run(fraction: float) -> list:
        pred = SlipPredictor(SlipPredictorConfig(mu_static=0.1, mu_dynamic=0.1,
                                                 unloading_fraction=fraction))
        alerts = []
        loads = [200.0, 500.0, 800.0, 700.0, 400.0, 150.0, 80.0, 60.0, 60.0]
        for k, fz in enumerate(loads):
            ratio = 0.09 if fz > 100.0 else 0.12
            fld = footprint_field(0.2, 0.09, 0.006, fz, 0.5)
            alerts += pred.update(1_000_000_000 + k * 10_000_000, fld, ratio * fz, 0.0, fz)[1]
        return [a.type for a in alerts]

    assert "onset" not in run(0.3)
    assert run(0.0).count("onset") == 1
    with pytest.raises(ValueError, match="unloading_fraction"):
        SlipPredictorConfig(unloading_fraction=-0.1)


@pytest.mark.parametrize(("field", "value", "needle"), [
    ("max_iterations", 0, "max_iterations"),
    ("max_iterations", -3, "max_iterations"),
    ("max_iterations", 2.5, "max_iterations"),
    ("max_ramp_steps", 0, "max_ramp_steps"),
    ("substeps", 0, "substeps"),
    ("ramp_step_n", 0.0, "ramp_step_n"),
    ("ramp_step_n", float("nan"), "ramp_step_n"),
    ("ramp_step_n", -1.0, "ramp_step_n"),
    ("backend", "fortran", "backend"),
])
def test_solver_config_rejects_bad_options_at_construction(field, value, needle) -> None:
    """These checks once sat after a ``return`` and never ran
    (``max_iterations=0`` reported "converged" after no sweep, ``ramp_step_n=0`` divided by zero
    in the ramp)."""
    with pytest.raises(ValueError, match=needle):
        FrictionSolverConfig(**{field: value})


def test_solver_config_accepts_numpy_integers() -> None:
    cfg = FrictionSolverConfig(max_iterations=np.int64(5), substeps=np.int32(2))
    assert cfg.max_iterations == 5 and cfg.substeps == 2


def test_old_backend_name_says_it_was_renamed() -> None:
    with pytest.raises(ValueError, match="'numpy' was renamed 'python'"):
        FrictionSolverConfig(backend="numpy")
