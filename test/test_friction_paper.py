"""SFI Sec. 4 qualitative results reproduced on synthetic gaits (MODELS Sec. 3).
Every test here is a consistency check: the synthetic gaits are built to have the paper's
features (validation against independent truth: test/test_truth_*.py, docs/validation.md).

Inputs: :mod:`shoe_floor_ros.core.friction.synthetic` (GRF profiles with the paper's features and a
log-normal x Legendre-like footprint). The tests check what the *model* predicts from them.
"""

from __future__ import annotations

import numpy as np
import pytest

from shoe_floor_ros.core.friction.material import HARD_SOLE, SOFT_SOLE
from shoe_floor_ros.core.friction.network import build_network
from shoe_floor_ros.core.friction.predictor import SlipPredictorConfig
from shoe_floor_ros.core.friction.solver import solve_ramp_frame
from shoe_floor_ros.core.friction.synthetic import footprint_field, gait_profiles, run_stance

T0 = 1_000_000_000


def _cfg(mu_s, mu_d, **kw):
    return SlipPredictorConfig(mu_static=mu_s, mu_dynamic=mu_d, **kw)


def _t(alert):
    return (alert.stamp_ns - T0) / 1e9


#: dry floor, SFI Table 1; soap: the paper compares RCOF with mu_SoapDyn = 0.1 at the slip
#: (Sec. 4.2), so the soap scenes use 0.1 as the available COF (docs/friction.md).
DRY = (1.05, 0.75)
SOAP = (0.1, 0.1)


def test_consistency_dry_normal_walking_no_slip():
    run = run_stance("normal", _cfg(*DRY))
    _t_s, rcof, _fz = gait_profiles("normal")
    assert rcof.max() < DRY[0]
    assert run.alerts == []
    solved = [r for r in run.results if r is not None]
    assert len(solved) > 50
    assert not any(r.global_slip for r in solved)
    assert all(r.converged for r in solved)
    # only the unloaded rim slips: a small share of the load (paper: no local slip)
    assert max(r.slip_load_fraction for r in solved) < 0.15


def test_consistency_soap_delayed_slip():
    run = run_stance("delayed_slip", _cfg(*SOAP))
    partial, onset, term = (run.first(k) for k in ("partial_slip", "onset", "termination"))
    assert partial is not None and onset is not None and term is not None
    assert 0.03 <= _t(partial) < _t(onset)                        # paper: from S ~ 8 % (52 ms)
    assert 0.055 <= _t(onset) <= 0.085                           # paper: ~70 ms after HS
    assert onset.rcof == pytest.approx(0.1, abs=0.015)           # RCOF ~ mu_SoapDyn
    assert onset.source_name == "model" and onset.evidence_mask & 2   # RCOF agreed
    assert 0.25 <= _t(term) <= 0.35                               # paper: slip ends ~45 % stance
    # partial slip begins at the low-load front edge of the heel-strike contact
    first = next(r for r in run.results if r is not None and r.slip_fraction > 0.02)
    net, slip = first.network, ~first.stick
    assert net.x_m[slip].mean() > net.x_m[first.stick].mean()
    assert net.fz_n[slip].mean() < net.fz_n[first.stick].mean()
    # high-load areas slip last: the stick region just before the onset carries the load peak
    k_on = next(i for i, r in enumerate(run.results) if r is not None and r.global_slip)
    last = run.results[k_on - 1]
    assert 0.0 < last.stick_fraction < 0.5
    assert last.network.fz_n[last.stick].mean() > 1.5 * last.network.fz_n.mean()


def test_consistency_slip_and_stop_termination_earlier_with_normal_force_profile():
    slip = run_stance("slip_and_stop", _cfg(*SOAP))
    normal = run_stance("slip_and_stop_normal_fz", _cfg(*SOAP))
    for run in (slip, normal):
        assert run.first("onset") is not None and _t(run.first("onset")) <= 0.03
    t_slip, t_norm = _t(slip.first("termination")), _t(normal.first("termination"))
    assert 0.09 <= t_slip <= 0.16                                 # paper: stops after 130 ms
    assert t_slip - t_norm >= 0.05                                # paper: 90 ms earlier
    # the model predicts termination when the stick region re-forms, after RCOF < ACOF
    t, rcof, _fz = gait_profiles("slip_and_stop")
    t_rcof = t[np.argmax(rcof < SOAP[1])]
    assert t_slip >= t_rcof


def test_consistency_soft_sole_deforms_ten_times_more_than_hard_sole():
    f = footprint_field(0.20, 0.09, 0.005, 600.0, heel_fraction=0.5)
    fx = -0.2 * 600.0
    hard = solve_ramp_frame(build_network(f, HARD_SOLE), fx, 0.0, 1.05)
    soft = solve_ramp_frame(build_network(f, SOFT_SOLE), fx, 0.0, 1.05)
    assert soft.max_deflection_m() > 10.0 * hard.max_deflection_m()
    assert np.mean(np.hypot(soft.deflection_x_m, soft.deflection_y_m)) > 10.0 * np.mean(
        np.hypot(hard.deflection_x_m, hard.deflection_y_m))
    # same load, same friction distribution shape (stiffness scales out)
    assert np.allclose(soft.friction_x_n, hard.friction_x_n, atol=1e-3)
