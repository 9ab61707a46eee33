"""Simulator physics: GRF / slip gaits (SFI Sec. 4), contact patch, sensor split, MOS
contact law stability and heel-slip trends, WEAR Archard wear with its cap."""

from __future__ import annotations

import numpy as np
import pytest

from shoe_floor_ros.sim.heel_contact import (
    HEEL,
    TOE,
    ContactLaw,
    HeelSlipParams,
    heel_displacement_400ms_m,
    simulate_heel_slip,
    slip_boundary_cof,
)
from shoe_floor_ros.sim.pipeline import run_scene
from shoe_floor_ros.sim.scene import parse_scene
from shoe_floor_ros.sim.wear import WearParams, simulate_wear


def _run(**kw):  # type: ignore[no-untyped-def]
    d = {"name": "t", "steps": 1, "sensors": {"ft": {}}, "effects": ["pressure"]}
    d.update(kw)
    return run_scene(parse_scene(d, "test.yaml"))


def _rcof(k):  # type: ignore[no-untyped-def]
    return np.hypot(k.grf_n[:, 0], k.grf_n[:, 1]) / np.maximum(k.grf_n[:, 2], 1e-9)


def test_normal_walking_rcof_below_dry_static_cof() -> None:
    k = _run().products["left"]["kinematics"]
    gate = k.grf_n[:, 2] > 50
    rc = _rcof(k)[gate]
    assert 0.15 < rc[k.stance_fraction[gate] < 0.3].max() < 0.3      # MOS: 0.246 +- 0.014
    assert rc.max() < 1.05 and not k.global_slip.any()
    bw = 80 * 9.81
    fz = k.grf_n[:, 2]
    assert 1.05 * bw < fz.max() < 1.25 * bw                            # double hump


def test_consistency_delayed_slip_reference_behaviour() -> None:
    k = _run(gait={"kind": "delayed_slip"}, floor={"contaminant": "soap"}).products["left"][
        "kinematics"]
    n = _run().products["left"]["kinematics"]
    hs = k.heel_strike_s[0]
    idx = np.flatnonzero(k.global_slip)
    assert abs(k.t_s[idx[0]] - hs - 0.070) <= 0.011                  # onset 70 ms after HS
    assert abs(k.stance_fraction[idx[-1]] - 0.45) <= 0.02             # ends at 45 % of stance
    r = _rcof(k)
    # sliding: RCOF = mu_soap_dyn at the onset, up to 0.13 at the peak slide speed (SFI Sec. 4)
    assert r[idx[0]] == pytest.approx(0.1, rel=1e-9) and 0.125 < r[idx].max() <= 0.13 + 1e-9
    assert (r[idx] >= 0.1 - 1e-9).all()
    # outside the slip the demand stays inside the floor's COF: the slip is where the truth says
    loaded = k.in_contact & ~k.global_slip & (k.grf_n[:, 2] > 50.0)
    assert r[loaded].max() < 0.1
    pre = loaded & (k.t_s < k.t_s[idx[0]])
    assert r[pre].max() > 0.08                          # ... but only just, 10 ms before the onset
    assert (k.grf_n[idx, 2] <= n.grf_n[idx, 2] + 1e-9).all()          # normal force drops
    assert (k.grf_n[idx, 2] < 0.9 * n.grf_n[idx, 2]).any()
    partial = (k.stance_fraction > 0.08) & (k.t_s - hs < 0.07) & k.in_contact
    assert (k.slip_fraction[partial] > 0).all() and (k.slip_fraction[partial] < 1).all()
    assert k.heel_displacement_m.max() > 0.02


def test_consistency_slip_and_stop_reference_behaviour() -> None:
    k = _run(gait={"kind": "slip_and_stop"}, floor={"contaminant": "soap"}).products["left"][
        "kinematics"]
    hs = k.heel_strike_s[0]
    idx = np.flatnonzero(k.global_slip)
    assert k.t_s[idx[0]] - hs <= 0.011                                # slips from heel strike
    assert abs(k.t_s[idx[-1]] - hs - 0.130) <= 0.011                  # stops after 130 ms
    assert not k.global_slip[k.t_s - hs > 0.15].any()


def test_contact_patch_evolution_and_sensor_split() -> None:
    res = _run(sensors={"ft": {}, "psecr": {}}, effects=["pressure", "friction"])
    p = res.products["left"]
    k, pres, ft = p["kinematics"], p["pressure"], p["ft"]
    ls = {round(float(k.stance_fraction[i]), 2): pres.polygons[i].length_m
          for i in range(k.n) if pres.polygons[i] is not None}
    s = np.array(sorted(ls))
    L = np.array([ls[x] for x in s])
    full = L.max()
    assert L[s < 0.1].max() < 0.6 * full                               # heel contact
    assert np.allclose(L[(s > 0.26) & (s < 0.59)], full)               # flat foot from 25 %
    assert L[s > 0.9].max() < 0.5 * full                               # toe
    # total wrench = ground reaction; hindfoot + forefoot carry it; COP from the field
    np.testing.assert_allclose(ft.total[:, :3], k.grf_n, atol=2e-3)   # solver tolerance
    early = (k.stance_fraction > 0.05) & (k.stance_fraction < 0.15)
    late = (k.stance_fraction > 0.85) & (k.stance_fraction < 0.95)
    assert (ft.hindfoot[early, 2] > ft.forefoot[early, 2]).all()
    assert (ft.forefoot[late, 2] > ft.hindfoot[late, 2]).all()
    loaded = k.grf_n[:, 2] > 100
    cop_x = -ft.total[loaded, 4] / ft.total[loaded, 2]
    assert np.all(np.diff(cop_x[::5]) > -0.01)                         # COP heel -> toe
    assert np.isfinite(p["psecr"].force_n).all() and (p["psecr"].force_n >= 0).all()


def test_consistency_soft_sole_deforms_more_than_hard() -> None:
    d = {}
    for name, sole in (("hard", {"thickness_m": 0.005, "shore_a": 70}),
                       ("soft", {"thickness_m": 0.010, "shore_a": 30})):
        fr = _run(sole=sole, effects=["pressure", "friction"]).products["left"]["friction"]
        d[name] = max(r.max_deflection_m() for r in fr.results if r is not None)
    assert d["soft"] > 10 * d["hard"]                                  # SFI Sec. 4


# ---------------------------------------------------------------- MOS contact law
def test_contact_law_is_unilateral_never_pulls() -> None:
    y = np.linspace(-0.01, 0.01, 201)
    for law in (HEEL, TOE):
        for ydot in (-50.0, -1.0, 0.0, 1.0):
            f = law.force_n(y, np.full_like(y, ydot))
            assert (f >= 0).all() and (f[y <= 0] == 0).all()
    assert HEEL.force_n(0.005, 0.0) == pytest.approx(3.8e8 * 0.005**2.45 + 50, rel=1e-12)


@pytest.mark.parametrize("k_scale, dt", [(1.0, 1e-4), (1e3, 1e-4), (1e4, 1e-3), (1.0, 1e-6),
                                        (1.0, 5e-3), (1e3, 1e-2)])
def test_heel_integration_stable(k_scale: float, dt: float) -> None:
    """Large stiffness, tiny and large steps: bounded, no NaN, no pulling, near-static load."""
    law = ContactLaw(k=HEEL.k * k_scale, c=HEEL.c * k_scale)
    dur = 0.01 if dt < 1e-5 else 0.4
    r = simulate_heel_slip(HeelSlipParams(cof_a=0.3, dt_s=dt, duration_s=dur, law=law,
                                          heel_strike_velocity_m_s=1.0))
    for a in (r.normal_force_n, r.penetration_m, r.heel_displacement_m):
        assert np.isfinite(a).all()
    assert (r.normal_force_n >= 0).all()
    assert r.penetration_m.max() < 0.02
    # no blow-up: never more than stopping the heel's momentum in one step plus the leg load
    assert r.normal_force_n.max() < 1.01 * (4.8 * 1.0 / dt + 1.15 * 80 * 9.81 + 4.8 * 9.81 + 50)
    if dur >= 0.4:
        # after the impact transient the contact carries the leg load (0.8 BW plateau)
        assert r.normal_force_n[-1] == pytest.approx(0.8 * 80 * 9.81 + 4.8 * 9.81, rel=0.05)


def test_heel_numba_matches_python_reference() -> None:
    p = HeelSlipParams(cof_a=0.12, cm_velocity_m_s=1.7, dt_s=5e-4, duration_s=0.2)
    a, b = simulate_heel_slip(p, use_numba=True), simulate_heel_slip(p, use_numba=False)
    np.testing.assert_allclose(a.heel_displacement_m, b.heel_displacement_m, atol=1e-12)
    np.testing.assert_allclose(a.normal_force_n, b.normal_force_n, rtol=1e-9, atol=1e-9)


def test_seed001_calibration_points() -> None:
    """Calibrated to MOS (docs/simulator.md): tolerance 5 % / 0.005 COF."""
    assert heel_displacement_400ms_m(0.1, 1.81) == pytest.approx(0.08, rel=0.05)
    assert slip_boundary_cof(1.61) == pytest.approx(0.1625, abs=0.005)


def test_seed001_trends() -> None:
    """Faster CM -> larger heel slide and more friction needed; more friction -> less slide."""
    v = [1.3, 1.61, 1.81, 1.9]
    for mu in (0.1, 0.15, 0.2):
        d = [heel_displacement_400ms_m(mu, x) for x in v]
        assert np.all(np.diff(d) > 0), (mu, d)
    for x in v:
        d = [heel_displacement_400ms_m(mu, x) for mu in (0.08, 0.1, 0.15, 0.2, 0.3)]
        assert np.all(np.diff(d) < 0), (x, d)
    assert slip_boundary_cof(1.3) < slip_boundary_cof(1.61) < slip_boundary_cof(1.81)


# ---------------------------------------------------------------- WEAR wear
def test_archard_volume_and_cap() -> None:
    p = WearParams(sliding_distance_m=5000.0)
    r = simulate_wear(p)
    assert r.volume_m3 == pytest.approx(p.wear_coefficient_m3_per_n_m * p.normal_load_n * 5000.0,
                                        rel=1e-9)                      # Archard: V = k F s
    assert r.max_step_wear_m <= p.max_wear_per_iteration_m * (1 + 1e-9)
    assert r.distance_m == pytest.approx(5000.0)


def test_worn_region_grows_mostly_posterior_heel() -> None:
    r = simulate_wear(WearParams(sliding_distance_m=10000.0))
    area = np.array(r.history_worn_area_m2)
    assert np.all(np.diff(area) >= 0) and area[-1] > area[0]
    assert r.worn_centroid_x_m(0.1e-3) < 0.25 * 0.27                   # posterior quarter


def test_wear_cap_stability() -> None:
    """The 0.2 mm cap converges to the small-cap reference; an uncapped-like 5 mm step does not,
    and its pressure history shows it (one iteration digs a pit at the first contact)."""
    ref = simulate_wear(WearParams(sliding_distance_m=10000.0, max_wear_per_iteration_m=0.025e-3))
    err = {}
    for cap in (0.2e-3, 5e-3):
        r = simulate_wear(WearParams(sliding_distance_m=10000.0, max_wear_per_iteration_m=cap))
        err[cap] = float(np.abs(r.wear_m - ref.wear_m).max())
        assert np.isfinite(r.wear_m).all() and (r.wear_m >= 0).all()
    assert err[0.2e-3] < 0.15e-3
    assert err[5e-3] > 5 * err[0.2e-3]
