"""Independent truth model (shoe_floor_ros.sim.truth; docs/validation.md): kernels agree with
their NumPy references, hard cases stay finite, slip behaviours emerge, the population splits."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from shoe_floor_ros.sim.truth.events import slip_events
from shoe_floor_ros.sim.truth.foundation import SoleShape, elements_for, solve_depth
from shoe_floor_ros.sim.truth.population import draw_trial, population, split_of
from shoe_floor_ros.sim.truth.stance import StanceParams, simulate_stance

FAST = dict(speed_m_s=1.7)            # shortest stance (0.55 s) keeps the NumPy reference quick
SOAP = dict(mu_static=0.15, mu_kinetic=0.09, mu_speed_gain=0.2)


def test_depth_solver_numba_matches_numpy_and_carries_fz() -> None:
    rng = np.random.default_rng(1)
    el = elements_for(SoleShape())
    z = el.height_m[None, :] + el.x_m[None, :] * np.tan(rng.uniform(-0.6, 0.4, 40))[:, None]
    fz = rng.uniform(0.0, 1500.0, 40)
    fz[:3] = 0.0
    for alpha in (1.0, 1.3, 1.6):
        a = solve_depth(z, fz, 3e9, alpha, el.area_m2, "numba")
        b = solve_depth(z, fz, 3e9, alpha, el.area_m2, "numpy")
        assert np.array_equal(np.isinf(a), fz <= 0) and np.array_equal(np.isinf(b), fz <= 0)
        ok = fz > 0
        np.testing.assert_allclose(a[ok], b[ok], rtol=0, atol=1e-12)
        carried = 3e9 * el.area_m2 * np.sum(np.maximum(a[ok, None] - z[ok], 0) ** alpha, axis=1)
        np.testing.assert_allclose(carried, fz[ok], rtol=1e-9)
    with pytest.raises(ValueError, match="alpha"):
        solve_depth(z, fz, 3e9, 0.8, el.area_m2)


@pytest.mark.parametrize("kw", [{}, SOAP], ids=["dry", "soap"])
def test_brush_kernel_numba_matches_numpy_reference(kw) -> None:
    p = StanceParams(**FAST, **kw)
    a = simulate_stance(p, backend="numba")
    b = simulate_stance(p, backend="numpy")
    np.testing.assert_allclose(a.grf_n, b.grf_n, rtol=0, atol=1e-6)
    np.testing.assert_allclose(a.foot_disp_m, b.foot_disp_m, rtol=0, atol=1e-9)
    np.testing.assert_allclose(a.element_shear_n, b.element_shear_n, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(a.sliding, b.sliding)


def _finite(tr) -> None:
    for name in ("grf_n", "element_normal_n", "element_shear_n", "foot_disp_m", "foot_vel_m_s",
                 "slide_fraction", "slide_load_fraction", "speed_ms"):
        assert np.all(np.isfinite(getattr(tr, name))), name


@pytest.mark.parametrize("kw", [
    dict(shore_a=95.0, sole_thickness_m=0.002),               # very stiff sole: many sub-steps
    dict(shore_a=10.0, sole_thickness_m=0.02),                # very soft sole
    dict(mu_static=0.02, mu_kinetic=0.01),                    # ice-like: slides all stance
    dict(braking_rcof=0.0, push_rcof=0.0, lateral_rcof=0.0),  # no shear demand
    dict(body_mass_kg=160.0, heel_velocity_m_s=0.6),          # heavy, fast heel landing
    dict(body_mass_kg=30.0, speed_m_s=0.5),                   # light, slow
    dict(mu_static=0.3, mu_kinetic=0.3, mu_speed_gain=-0.5),  # mu_s = mu_k, speed weakening
], ids=["stiff_sole", "soft_sole", "ice", "no_demand", "heavy_fast_landing", "light_slow",
        "equal_cof_weakening"])
def test_hard_cases_stay_finite(kw) -> None:
    tr = simulate_stance(StanceParams(**kw))
    _finite(tr)
    np.testing.assert_allclose(tr.element_normal_n.sum(axis=1), tr.grf_n[:, 2], rtol=1e-9)
    shear = np.hypot(tr.element_shear_n[..., 0], tr.element_shear_n[..., 1])
    cap = max(tr.params.mu_static, tr.params.mu_kinetic * (1 + abs(tr.params.mu_speed_gain)))
    # elastic part on the cone; stuck bristles add their damping force only
    assert np.all(shear <= cap * tr.element_normal_n + 50.0)


def test_bad_params_are_clear_errors() -> None:
    with pytest.raises(ValueError, match="mu_kinetic"):
        StanceParams(mu_static=0.2, mu_kinetic=0.3)
    with pytest.raises(ValueError, match="body_mass_kg"):
        StanceParams(body_mass_kg=float("nan"))
    with pytest.raises(ValueError, match="rate_hz"):
        simulate_stance(StanceParams(), rate_hz=300.0)
    with pytest.raises(ValueError, match="backend"):
        simulate_stance(StanceParams(), backend="fortran")


def test_dry_floor_holds_soap_slips_at_heel_strike_and_recovers() -> None:
    dry = slip_events(simulate_stance(StanceParams()))
    assert dry.events == ()
    tr = simulate_stance(StanceParams(**SOAP))
    ev = slip_events(tr).events
    assert ev and ev[0].phase == "heel_strike"
    assert ev[0].end_s < tr.params.stance_s - 0.05      # re-sticks before toe-off (recovery)
    # while it slides the measured shear sits on the kinetic cone, by itself
    k = int(np.argmax(tr.sliding))
    r = np.hypot(tr.grf_n[k + 1, 0], tr.grf_n[k + 1, 1]) / tr.grf_n[k + 1, 2]
    assert 0.09 * 0.95 <= r <= 0.09 * 1.25


def test_partial_slip_without_global_slip_emerges_at_the_edges() -> None:
    """Named case: demand just below the static COF: low-pressure elements slide, the foot
    holds."""
    p = StanceParams(mu_static=0.24, mu_kinetic=0.2, braking_rcof=0.2, push_rcof=0.18)
    tr = simulate_stance(p)
    te = slip_events(tr)
    assert te.events == () and te.max_partial_load >= 0.2
    k = int(np.argmax(tr.slide_load_fraction * ~tr.sliding))
    sliding_loads = tr.element_normal_n[k][tr.element_normal_n[k] > 0]
    assert tr.slide_fraction[k] > tr.slide_load_fraction[k]   # the sliding ones carry less load
    assert sliding_loads.size


def test_push_off_slip_emerges() -> None:
    p = StanceParams(mu_static=0.2, mu_kinetic=0.15, braking_rcof=0.15, push_rcof=0.24)
    ev = slip_events(simulate_stance(p)).events
    assert any(e.phase == "push_off" for e in ev)


def test_population_is_large_split_by_seed_and_deterministic() -> None:
    pop = population(50)
    assert sum(len(t.stances) for t in pop) >= 200
    assert {t.split for t in pop} == {"tune", "test"}
    assert all(t.split == split_of(t.seed) for t in pop)
    assert draw_trial(7) == draw_trial(7)
    errs = np.array([t.cof_error for t in pop])
    assert errs.min() >= -0.25 - 1e-12 and errs.max() <= 0.25 + 1e-12 and errs.std() > 0.1
    assert {t.floor for t in pop} == {"dry", "wet", "soap", "oil"}
    tr = draw_trial(3)
    assert dataclasses.replace(tr.stances[0]).mu_static == tr.mu_static
