"""Hard cases of the pressure estimator, one named test each. The field never
holds NaN/Inf; bad frames are flagged and carry zeros, and the built message carries no NaN."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest
from numpy.polynomial import legendre as npleg

from shoe_floor_ros.core.interfaces import CalibratedPsecrFrame, ContactPolygon, ContourSource, ForceInput
from shoe_floor_ros.core.pressure import (
    PressureModelParams,
    default_grid,
    evaluate_pressure,
    field_cop,
    field_total_force_n,
)
from shoe_floor_ros.core.pressure.estimator import PressureEstimate, PressureEstimator, PressureFlags
from shoe_floor_ros.core.pressure.legendre import edge_constraints, fit_sections
from shoe_floor_ros.core.pressure.lognormal import lognormal_pdf, longitudinal_profile
from shoe_floor_ros.core.pressure.synthetic import synthetic_case
from shoe_floor_ros.msgconv.pressure import build_pressure_field, rosbags_pressure_types

STATUS_SATURATED, STATUS_DEAD = 1, 2


def finite_field(r: PressureEstimate) -> None:
    assert np.all(np.isfinite(r.field.values))
    assert np.all(r.field.values >= 0)
    for v in (r.total_force_n, r.cop_x_m, r.cop_y_m, r.contact_length_m, r.params.heel_mu,
              r.params.toe_mu, r.params.heel_sigma):
        assert np.isfinite(v)
    msg = build_pressure_field(rosbags_pressure_types(), r, 1_000_000_000, "left_contact")
    assert np.all(np.isfinite(msg.pressure_pa)) and np.isfinite(msg.total_force_n)
    assert np.all(np.isfinite(msg.legendre_coefficients))
    assert msg.valid == r.valid
    if not r.valid:
        assert not np.any(msg.pressure_pa) and msg.total_force_n == 0.0


def exact_total(r: PressureEstimate, fz: float) -> None:
    assert r.valid
    assert abs(r.total_force_n - fz) <= 1e-9 * fz
    assert abs(field_total_force_n(r.field) - fz) <= 1e-9 * fz


def test_nx1_underdetermined_section_gets_min_norm_solution() -> None:
    # fit level: one row and 3 free unknowns -> the minimum-norm deviation from 1 - P2
    u, f = np.array([[0.3]]), np.array([[1.7]])
    c, under = fit_sections(u, f, np.ones((1, 1), bool), 5, regularisation=1e-9)
    assert under[0]
    ec = edge_constraints(5)
    row = npleg.legvander(u[0], 5)[:, 1:] @ ec.null_basis
    rhs = f[0] - 1.0 - npleg.legvander(u[0], 5)[:, 1:] @ ec.particular
    z_min_norm = np.linalg.pinv(row) @ rhs
    assert np.allclose(c[0, 1:], ec.particular + ec.null_basis @ z_min_norm, atol=1e-6)
    assert npleg.legval(0.3, c[0]) == pytest.approx(1.7, abs=1e-6)
    assert abs(npleg.legval(1.0, c[0])) < 1e-12 and abs(npleg.legval(-1.0, c[0])) < 1e-12
    # estimator level: every section with one unit
    case = synthetic_case(0.46)
    ps = case.psecr
    keep = np.zeros(len(ps.force_n), bool)
    for s in np.unique(ps.section_index):
        keep[np.flatnonzero(ps.section_index == s)[0]] = True
    one = CalibratedPsecrFrame(ps.force_n[keep], ps.status[keep], ps.unit_x_m[keep], ps.unit_y_m[keep],
                     ps.section_index[keep])
    r = PressureEstimator().estimate(case.polygon, case.forces, one, 0.46, grid=case.truth.grid)
    finite_field(r)
    exact_total(r, case.forces.normal_force_n)
    assert r.flags & PressureFlags.UNDERDETERMINED
    assert r.underdetermined_sections == len(np.unique(ps.section_index))


def test_unit_exactly_on_the_contour_edge() -> None:
    case = synthetic_case(0.46)
    est = PressureEstimator()
    from shoe_floor_ros.core.pressure.contact_frame import ContactFrame
    fr = ContactFrame.from_polygon(case.polygon)
    ps = dataclasses.replace(case.psecr)
    ps.unit_y_m = ps.unit_y_m.copy()
    ps.force_n = ps.force_n.copy()
    i = int(np.flatnonzero(ps.section_index == 5)[-1])
    secx = ps.unit_x_m[ps.section_index == 5].mean()
    ps.unit_y_m[i] = float(fr.branches(np.array([secx]))[1][0])     # on y+(x): u = +1
    ps.force_n[i] = 0.8                                             # a reading where f must be 0
    r = est.estimate(case.polygon, case.forces, ps, 0.46, grid=case.truth.grid)
    finite_field(r)
    exact_total(r, case.forces.normal_force_n)
    assert r.used_units == len(ps.force_n)            # the edge unit is inside (|u| = 1) and used
    c = r.params.legendre_coefficients
    assert np.allclose(npleg.legval(1.0, c.T), 0.0, atol=1e-12)   # the constraint still holds


def test_all_zero_psecr() -> None:
    case = synthetic_case(0.46)
    ps = dataclasses.replace(case.psecr, force_n=np.zeros_like(case.psecr.force_n))
    r = PressureEstimator().estimate(case.polygon, case.forces, ps, 0.46, grid=case.truth.grid)
    finite_field(r)
    exact_total(r, case.forces.normal_force_n)
    tx, _ = field_cop(case.truth)
    assert abs(r.cop_x_m - tx) < 0.003               # the COP still comes from the wrench


def test_one_dead_and_one_saturated_unit() -> None:
    case = synthetic_case(0.46)
    ps = dataclasses.replace(case.psecr, status=case.psecr.status.copy(),
                             force_n=case.psecr.force_n.copy())
    ps.status[3], ps.force_n[3] = STATUS_DEAD, 0.0
    ps.status[17] = STATUS_SATURATED
    ps.force_n[17] = 1e6                             # a saturated reading must not be used
    r = PressureEstimator().estimate(case.polygon, case.forces, ps, 0.46, grid=case.truth.grid)
    finite_field(r)
    exact_total(r, case.forces.normal_force_n)
    assert r.dropped_units == 2 and r.used_units == len(ps.force_n) - 2
    tx, ty = field_cop(case.truth)
    assert np.hypot(r.cop_x_m - tx, r.cop_y_m - ty) < 0.003


def test_one_cell_contact_at_heel_strike() -> None:
    tiny = ContactPolygon(np.array([0.0, 0.002, 0.002, 0.0]), np.array([-0.001, -0.001, 0.001, 0.001]),
                          ContourSource.VISION)
    case = synthetic_case(0.02)
    forces = ForceInput(60.0, 0.0, -0.001 * 60.0, 60.0, 0.0)
    r = PressureEstimator().estimate(tiny, forces, case.psecr, 0.0)
    finite_field(r)
    exact_total(r, 60.0)
    assert r.field.mask.sum() == 1
    assert r.flags & PressureFlags.EDGE_OF_STANCE


def test_contact_length_to_zero() -> None:
    case = synthetic_case(0.05)
    est = PressureEstimator()
    for l_s in (1e-3, 1e-6, 1e-9):
        sliver = ContactPolygon(np.array([0.0, l_s, l_s, 0.0]), np.array([-0.03, -0.03, 0.03, 0.03]))
        r = est.estimate(sliver, case.forces, case.psecr, 0.05)
        finite_field(r)
        exact_total(r, case.forces.normal_force_n)
    degenerate = ContactPolygon(np.array([0.0, 0.0, 0.0]), np.array([-0.03, 0.0, 0.03]))
    r = est.estimate(degenerate, case.forces, case.psecr, 0.05)
    finite_field(r)
    assert not r.valid and r.flags & PressureFlags.NO_CONTACT


def test_sigma_to_zero() -> None:
    poly = synthetic_case(0.46).polygon
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for sigma in (1e-3, 1e-9, 0.0, float("nan")):
            params = PressureModelParams(400.0, 300.0, np.log(0.05), sigma, np.log(0.07), sigma)
            f = evaluate_pressure(params, poly, default_grid(poly, 0.005), total_force_n=700.0)
            assert np.all(np.isfinite(f.values))
            assert field_total_force_n(f) == pytest.approx(700.0, rel=1e-9)
            assert np.all(np.isfinite(lognormal_pdf(np.linspace(-1, 1, 101), -3.0, sigma)))


def test_x_nonpositive_in_the_lognormal() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")                # no log(0) / divide warnings
        x = np.array([-1.0, -1e-300, 0.0, np.nan, -np.inf, np.inf, 1e-300, 0.05])
        v = lognormal_pdf(x, np.log(0.05), 0.3)
        assert np.all(v[:6] == 0.0) and np.all(np.isfinite(v)) and v[-1] > 0
        # heel term at x <= 0 and toe term at x >= l_s vanish
        prof = longitudinal_profile(np.array([0.0, 0.26]), 0.26, 400, np.log(0.05), 0.3, 300,
                                    np.log(0.05), 0.3)
        toe_at_rear = 300 * lognormal_pdf(np.array([0.26]), np.log(0.05), 0.3)[0]
        heel_at_front = 400 * lognormal_pdf(np.array([0.26]), np.log(0.05), 0.3)[0]
        assert prof[0] == toe_at_rear and prof[1] == heel_at_front    # the other term is 0
        heel_only = longitudinal_profile(np.array([-0.01, 0.0]), 0.26, 400, -3, 0.3, 0, -3, 0.3)
        assert np.all(heel_only == 0.0)


@pytest.mark.parametrize("where", ["wrench", "moment", "split", "contour", "psecr_unit",
                                   "psecr_layout"])
def test_nan_input(where: str) -> None:
    case = synthetic_case(0.46)
    forces, poly, ps = dataclasses.replace(case.forces), case.polygon, case.psecr
    if where == "wrench":
        forces.normal_force_n = float("nan")
    elif where == "moment":
        forces.moment_y_nm = float("inf")
    elif where == "split":
        forces.toe_force_n = float("nan")
    elif where == "contour":
        x = poly.x_m.copy()
        x[3] = np.nan
        poly = dataclasses.replace(poly, x_m=x)
    elif where == "psecr_unit":
        f = ps.force_n.copy()
        f[5] = np.nan
        ps = dataclasses.replace(ps, force_n=f)
    else:
        ux = ps.unit_x_m.copy()
        ux[7] = np.nan
        ps = dataclasses.replace(ps, unit_x_m=ux)
    r = PressureEstimator().estimate(poly, forces, ps, 0.46, grid=case.truth.grid)
    finite_field(r)
    if where in ("psecr_unit", "psecr_layout"):
        exact_total(r, case.forces.normal_force_n)     # the unit is dropped, the frame is fine
        assert r.dropped_units == 1
    else:
        assert not r.valid and r.flags & PressureFlags.BAD_INPUT
        assert not np.any(r.field.values)


def test_no_contact_below_threshold_is_flagged_not_estimated() -> None:
    case = synthetic_case(0.46)
    forces = ForceInput(5.0, 0.0, 0.0, 3.0, 2.0)
    r = PressureEstimator().estimate(case.polygon, forces, case.psecr, None, grid=case.truth.grid)
    finite_field(r)
    assert not r.valid and r.flags & PressureFlags.NO_CONTACT


def test_empty_psecr_frame_and_no_split() -> None:
    case = synthetic_case(0.46)
    forces = dataclasses.replace(case.forces, heel_force_n=0.0, toe_force_n=0.0)
    r = PressureEstimator().estimate(case.polygon, forces, CalibratedPsecrFrame.empty(), 0.46,
                                     grid=case.truth.grid)
    finite_field(r)
    exact_total(r, case.forces.normal_force_n)
    assert r.used_units == 0 and r.notes


@pytest.mark.parametrize("use_numba", [True, False])
@pytest.mark.parametrize("short", ["status", "unit_x_m", "section_index"])
def test_psecr_arrays_of_different_lengths(short: str, use_numba: bool) -> None:
    """A caller's frame whose per-unit arrays disagree in length (the message decoders check
    it; the estimator API must too: the numba kernel indexes them without bounds checks)."""
    case = synthetic_case(0.46)
    ps = dataclasses.replace(case.psecr, **{short: getattr(case.psecr, short)[:-3]})
    est = PressureEstimator(dataclasses.replace(PressureEstimator().cfg, use_numba=use_numba))
    r = est.estimate(case.polygon, case.forces, ps, 0.46, grid=case.truth.grid)
    finite_field(r)
    assert not r.valid and r.flags & PressureFlags.BAD_INPUT
    assert "different lengths" in r.notes[0]
