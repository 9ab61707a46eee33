"""Pressure model pieces (SFI Sec. 3.1): contact frame branches, log-normal, Legendre fit,
forward model, and the numba fit residuals against their NumPy reference."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.polynomial import legendre as npleg

from shoe_floor_ros.core.interfaces import ContactPolygon
from shoe_floor_ros.core.pressure import (
    PressureModelParams,
    default_grid,
    evaluate_pressure,
    field_cop,
    field_total_force_n,
)
from shoe_floor_ros.core.pressure.contact_frame import ContactFrame
from shoe_floor_ros.core.pressure.legendre import (
    default_coefficients,
    edge_constraints,
    fit_section_lstsq,
    fit_sections,
)
from shoe_floor_ros.core.pressure.lognormal import lognormal_pdf, mu_for_peak, peak_of
from shoe_floor_ros.core.pressure.longitudinal_fit import (
    decode_theta,
    longitudinal_residuals,
    residuals_nb,
    residuals_terms_nb,
)
from shoe_floor_ros.core.pressure.model import evaluate_points
from shoe_floor_ros.core.pressure.stance_contour import (
    SoleOutlineConfig,
    outline_between,
    stance_contour,
)


def ellipse(length: float = 0.26, half_width: float = 0.045, n: int = 80) -> ContactPolygon:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return ContactPolygon(0.5 * length * (1 + np.cos(t + np.pi)), half_width * np.sin(t + np.pi))


def test_branches_of_an_ellipse_and_a_rectangle() -> None:
    fr = ContactFrame.from_polygon(ellipse())
    assert fr.x_rear_m == pytest.approx(0.0) and fr.length_m == pytest.approx(0.26)
    x = np.array([0.13, 0.05, -0.01, 0.3])
    lo, hi = fr.branches(x)
    assert hi[0] == pytest.approx(0.045, rel=1e-3) and lo[0] == pytest.approx(-0.045, rel=1e-3)
    expect = 0.045 * np.sqrt(1 - ((0.05 - 0.13) / 0.13) ** 2)
    assert hi[1] == pytest.approx(expect, rel=2e-2)
    assert hi[2] == lo[2] == 0.0 and hi[3] == lo[3] == 0.0          # outside the patch
    rect = ContactFrame.from_polygon(ContactPolygon(np.array([0, .1, .1, 0.]),
                                                    np.array([-.02, -.02, .03, .03])))
    lo, hi = rect.branches(np.array([0.0, 0.05, 0.1]))
    assert np.allclose(lo, -0.02) and np.allclose(hi, 0.03)          # vertical edges included
    u, w = rect.lateral_u(np.array([0.05, 0.05]), np.array([-0.02, 0.03]))
    assert np.allclose(u, [-1, 1]) and np.allclose(w, 0.05)


def test_shoe_contact_transform_round_trip() -> None:
    p = ellipse()
    p.origin_in_shoe_x_m, p.origin_in_shoe_y_m, p.heading_in_shoe_rad = 0.03, -0.01, 0.2
    fr = ContactFrame.from_polygon(p)
    xs, ys = np.array([0.1, 0.2]), np.array([0.01, -0.02])
    bx, by = fr.shoe_to_contact(xs, ys)
    rx, ry = fr.contact_to_shoe(bx, by)
    assert np.allclose(rx, xs) and np.allclose(ry, ys)


def test_lognormal_peak_and_mass() -> None:
    mu = mu_for_peak(0.05, 0.3)
    assert peak_of(mu, 0.3) == pytest.approx(0.05)
    x = np.linspace(1e-6, 2.0, 400001)
    f = lognormal_pdf(x, mu, 0.3)
    assert x[np.argmax(f)] == pytest.approx(0.05, abs=1e-5)
    assert np.trapezoid(f, x) == pytest.approx(1.0, abs=1e-4)


@pytest.mark.parametrize("order", [2, 3, 4, 5])
def test_legendre_fit_meets_edge_constraints_and_matches_lstsq(order: int) -> None:
    rng = np.random.default_rng(order)
    u = np.sort(rng.uniform(-0.8, 0.8, (6, 4)), axis=1)
    f = 1.0 + 0.3 * rng.standard_normal((6, 4))
    valid = np.ones_like(u, bool)
    valid[0, 1:] = False                                    # n_x = 1
    valid[1, 2:] = False                                    # n_x = 2
    c, under = fit_sections(u, f, valid, order)
    assert np.allclose(c[:, 0], 1.0)
    assert np.allclose(npleg.legval(1.0, c.T), 0.0, atol=1e-12)
    assert np.allclose(npleg.legval(-1.0, c.T), 0.0, atol=1e-12)
    k = edge_constraints(order).null_basis.shape[1]
    assert list(under) == [1 < k, 2 < k, *([4 < k] * 4)]
    for s in range(6):
        ref = fit_section_lstsq(u[s][valid[s]], f[s][valid[s]], order)
        assert np.allclose(c[s], ref, atol=1e-9)


def test_legendre_order5_recovers_a_shape_from_four_units() -> None:
    true = np.array([1.0, 0.15, -1.0, -0.15, 0.0, 0.0])
    u = np.array([[-0.6, -0.2, 0.2, 0.6]])
    f = npleg.legval(u, true)
    c, under = fit_sections(u, f, np.ones_like(u, bool), 5, regularisation=1e-10)
    assert not under[0]
    assert np.allclose(npleg.legval(u[0], c[0]), f[0], atol=1e-6)


def test_default_shape_is_the_zero_edge_parabola() -> None:
    c = default_coefficients(5)
    uu = np.linspace(-1, 1, 11)
    assert np.allclose(npleg.legval(uu, c), 1.5 * (1 - uu ** 2))


def test_forward_model_total_cop_and_normalisation() -> None:
    poly = ellipse()
    params = PressureModelParams.from_peaks(400.0, 300.0, 0.045, 0.2, 0.26, 0.25)
    grid = default_grid(poly, 0.004)
    f = evaluate_pressure(params, poly, grid)
    assert np.all(np.isfinite(f.values)) and np.all(f.values >= 0)
    assert not np.any(f.values[~f.mask])
    assert field_total_force_n(f) == pytest.approx(700.0, rel=2e-2)
    g = evaluate_pressure(params, poly, grid, total_force_n=812.5)
    assert abs(field_total_force_n(g) - 812.5) <= 1e-9 * 812.5
    cx, cy = field_cop(g)
    assert 0.05 < cx < 0.2 and abs(cy) < 1e-3
    # columns carry the longitudinal profile; heel peak column within a cell of 0.045
    col = g.values.sum(axis=0)
    xs = grid.centres()[0][0]
    heel = xs[np.argmax(np.where(xs < 0.13, col, 0))]
    assert abs(heel - 0.045) <= grid.cell_size_m


def test_point_evaluation_agrees_with_grid() -> None:
    poly = stance_contour(SoleOutlineConfig(), 0.4)
    params = PressureModelParams.from_peaks(350.0, 300.0, 0.05, 0.2, poly.length_m, 0.3)
    grid = default_grid(poly, 0.002)
    f = evaluate_pressure(params, poly, grid)
    fr = ContactFrame.from_polygon(poly)
    xs, ys = grid.centres()
    inner = f.mask.copy()
    inner[:, [0, -1]] = False
    pts = evaluate_points(params, fr, xs[inner], ys[inner])
    rel = np.abs(pts - f.values[inner]) / f.values.max()
    assert np.percentile(rel, 90) < 0.05


def test_numba_residuals_match_numpy_reference() -> None:
    rng = np.random.default_rng(3)
    th = rng.normal(0, 1, (5, 3))
    xk = np.linspace(0.01, 0.25, 10)
    qk = rng.uniform(0, 5, 10)
    xcol = np.linspace(0.0025, 0.2575, 52)
    wcol = (rng.uniform(size=52) > 0.1).astype(float)
    for tie in (False, True):
        for free in (np.array([0, 1, 2]), np.array([0, 2])):
            args = (free, np.zeros(3), 0.26, 400.0, 300.0, xk, qk, float(qk.max()), xcol, wcol,
                    0.12, 0.002, 0.05, 0.05, 1.2, tie, 0.04)
            a = longitudinal_residuals(th, *args)
            b = residuals_nb(th, *args)
            assert np.allclose(a, b, rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("qmax", [3.0, 0.0])
def test_lm_residuals_with_reused_terms_are_bit_identical(qmax: float) -> None:
    """The LM's residuals (logs once per frame, a perturbed theta reusing the current one's heel
    or toe term) equal :func:`residuals_nb` bit for bit: the perturbation pattern of the
    Jacobian, a theta that changes everything, points at and beyond both tips."""
    rng = np.random.default_rng(11)
    xk = np.array([-0.01, 0.0, 0.01, 0.05, 0.12, 0.2, 0.26, 0.27])
    qk = rng.uniform(0, 5, xk.size)
    xcol = np.concatenate([[0.0], np.linspace(0.0025, 0.2575, 52), [0.26, 0.3]])
    wcol = (rng.uniform(size=xcol.size) > 0.1) * rng.integers(1, 4, xcol.size).astype(float)
    reused = 0
    for tie in (False, True):
        for free in (np.array([0, 1, 2]), np.array([0, 2]), np.array([1])):
            for _ in range(5):
                base = rng.normal(0, 1, 3)
                th = np.array([base, *(base + 1e-6 * np.eye(3)[j] for j in free),
                               rng.normal(0, 1, 3), base])
                args = (free, rng.normal(0, 1, 3), 0.26, 400.0, 300.0, xk, qk, qmax, xcol, wcol,
                        0.12, 0.002, 0.05, 0.05, 1.2, tie, 0.04)
                a = residuals_terms_nb(th, *args)
                b = residuals_nb(th, *args)
                assert a.tobytes() == b.tobytes()
                mu = [decode_theta(*t, 0.26, 0.05, 1.2, tie, 0.04) for t in th]
                reused += sum(m[2] == mu[0][2] and (m[0] == mu[0][0]) != (m[1] == mu[0][1])
                              for m in mu[1:])
    assert reused >= 20     # thetas that take one term from the first were among them


def test_stance_contour_follows_the_stance_phase() -> None:
    cfg = SoleOutlineConfig()
    lengths = [stance_contour(cfg, s).length_m for s in (0.0, 0.12, 0.25, 0.5, 0.8, 1.0)]
    origins = [stance_contour(cfg, s).origin_in_shoe_x_m for s in (0.0, 0.5, 0.8, 1.0)]
    assert lengths[0] < lengths[1] < lengths[2] == pytest.approx(cfg.length_m)
    assert lengths[3] == pytest.approx(cfg.length_m) and lengths[4] < lengths[3]
    assert lengths[5] == pytest.approx(cfg.final_contact_fraction * cfg.length_m)
    assert origins[0] == origins[1] == 0.0 < origins[2] < origins[3]
    for s in np.linspace(0, 1, 21):
        p = stance_contour(cfg, s)
        assert p.valid and np.min(p.x_m) == pytest.approx(0.0)


@pytest.mark.parametrize("cfg", [SoleOutlineConfig(), SoleOutlineConfig(points_per_side=3),
                                 SoleOutlineConfig(length_m=0.31, heel_round_m=0.2,
                                                   toe_round_m=0.3, points_per_side=57)])
def test_stance_contour_numba_is_bit_identical_to_numpy(cfg: SoleOutlineConfig) -> None:
    """The numba outline (the per-frame default) equals its NumPy reference exactly, over the
    stance, at the phase edges, outside [0, 1], NaN, and clipped ranges past the sole's tips."""
    s_values = [*np.linspace(-0.2, 1.2, 141), cfg.flat_foot_from, cfg.heel_off_from,
                np.nextafter(cfg.heel_off_from, 1.0), float("nan"), float("inf")]
    polys = [(stance_contour(cfg, s), stance_contour(cfg, s, use_numba=False)) for s in s_values]
    L = cfg.length_m
    polys += [(outline_between(cfg, a, b), outline_between(cfg, a, b, use_numba=False))
              for a, b in ((0.0, 0.0), (-0.01, L + 0.01), (0.1, 0.1 + 1e-300), (L, 0.0))]
    for a, b in polys:
        assert a.x_m.dtype == b.x_m.dtype == np.float64
        assert a.x_m.tobytes() == b.x_m.tobytes() and a.y_m.tobytes() == b.y_m.tobytes()
        assert (a.source, a.origin_in_shoe_x_m, a.origin_in_shoe_y_m, a.heading_in_shoe_rad) == (
            b.source, b.origin_in_shoe_x_m, b.origin_in_shoe_y_m, b.heading_in_shoe_rad)


def test_numba_estimator_agrees_with_numpy_reference() -> None:
    """Section field kernel and the LM fit: numba twins vs the NumPy/Python reference."""
    from shoe_floor_ros.core.pressure.estimator import PressureEstimator, PressureEstimatorConfig
    from shoe_floor_ros.core.pressure.model import _section_field_nb, section_field
    from shoe_floor_ros.core.pressure.synthetic import synthetic_case

    rng = np.random.default_rng(5)
    u = rng.uniform(-1, 1, (9, 7))
    mask = rng.uniform(size=(9, 7)) > 0.3
    mask[:, 3] = False
    coeffs = rng.normal(0, 0.6, (7, 6))
    coeffs[:, 0] = 1.0
    coeffs[5] = [-1.0, 0, 0, 0, 0, 0]                 # all negative: uniform fallback
    f_nx = rng.uniform(0, 1000, 7)
    for clamp in (True, False):
        a, na = section_field(u, mask, coeffs, f_nx, 0.005, clamp)
        b, nb = _section_field_nb(u, mask, coeffs, f_nx, 0.005, clamp)
        assert na == nb and np.allclose(a, b, rtol=1e-12, atol=1e-9)
    ests = [PressureEstimator(PressureEstimatorConfig(use_numba=k)) for k in (True, False)]
    for s in np.linspace(0.05, 0.95, 7):
        case = synthetic_case(float(s), noise_rel=0.05, rng=rng)
        r = [e.estimate(case.polygon, case.forces, case.psecr, float(s), grid=case.truth.grid)
             for e in ests]
        assert r[0].iterations == r[1].iterations
        assert np.allclose(r[0].field.values, r[1].field.values, rtol=1e-7, atol=1e-6)
        assert r[0].params.heel_mu == pytest.approx(r[1].params.heel_mu, abs=1e-9)


@pytest.mark.parametrize("field", ["heel_round_m", "toe_round_m", "length_m"])
@pytest.mark.parametrize("bad", [0.0, -0.01, float("nan")])
def test_sole_outline_config_refuses_what_the_outline_divides_by(field: str, bad: float) -> None:
    """Hard case: a rounding length of 0 divided by zero in every stance-model frame."""
    from shoe_floor_ros.core.pressure.stance_contour import SoleOutlineConfig

    with pytest.raises(ValueError, match=f"outline.{field}"):
        SoleOutlineConfig(**{field: bad})
