"""Slip alert state machine: hysteresis, debounce, trigger stamps, fused evidence."""

from __future__ import annotations

from shoe_floor_ros.core.friction.alerts import (
    SOURCE_MODEL,
    SOURCE_RCOF,
    SOURCE_VISION,
    AlertConfig,
    Evidence,
    SlipAlertMachine,
)


def _feed(m: SlipAlertMachine, rows: list[tuple]) -> list:
    out = []
    for k, (gs, sf, rcof, vis) in enumerate(rows):
        out += m.update(Evidence(1000 + k, gs, sf, rcof, rcof is not None and rcof > 0, vis))
    return out


def test_partial_slip_hysteresis_and_debounce():
    m = SlipAlertMachine("left", AlertConfig(debounce_samples=2), 0.5, 0.3)
    # defaults: on at 0.3, re-armed below 0.15
    rows = [(False, 0.1, 0.1, None), (False, 0.4, 0.2, None),      # one sample: debounced away
            (False, 0.1, 0.2, None), (False, 0.35, 0.2, None), (False, 0.4, 0.2, None),
            (False, 0.2, 0.2, None), (False, 0.5, 0.2, None),      # no re-arm above 0.15
            (False, 0.1, 0.2, None), (False, 0.1, 0.2, None),      # re-armed
            (False, 0.8, 0.2, None), (False, 0.8, 0.2, None)]
    alerts = _feed(m, rows)
    assert [a.type for a in alerts] == ["partial_slip", "partial_slip"]
    assert [a.stamp_ns for a in alerts] == [1003, 1009]           # first sample of the run
    assert alerts[0].sequence == 1 and alerts[1].sequence == 2


def test_onset_uses_static_mu_termination_dynamic_mu():
    m = SlipAlertMachine("right", AlertConfig(debounce_samples=1), 0.5, 0.3)
    assert m.mu == 0.5
    a = _feed(m, [(True, 1.0, 0.55, 0.95)])
    assert a[0].type == "onset" and a[0].available_cof == 0.5
    assert a[0].source == SOURCE_MODEL
    assert a[0].evidence_mask == SOURCE_MODEL | SOURCE_RCOF | SOURCE_VISION
    assert a[0].confidence == 1.0
    assert m.sliding and m.mu == 0.3
    # stick fraction 0.1 < 0.25: still sliding; then the stick region re-forms
    assert _feed(m, [(False, 0.9, 0.25, 0.9)]) == []
    t = _feed(m, [(False, 0.6, 0.25, 0.8)])
    assert t[0].type == "termination" and t[0].available_cof == 0.3
    assert t[0].evidence_mask == SOURCE_MODEL | SOURCE_RCOF      # vision still says slip
    assert not m.sliding


def test_without_model_result_rcof_and_vision_decide():
    m = SlipAlertMachine("left", AlertConfig(debounce_samples=1), 0.5, 0.3)
    a = _feed(m, [(None, None, 0.6, None)])
    assert a[0].type == "onset" and a[0].source == SOURCE_RCOF and a[0].rcof == 0.6
    m2 = SlipAlertMachine("left", AlertConfig(debounce_samples=1, decision="majority"), 0.5, 0.3)
    assert _feed(m2, [(True, 1.0, 0.2, 0.1)]) == []              # model alone is no majority
    assert _feed(m2, [(True, 1.0, 0.6, 0.1)])[0].type == "onset"


def test_nan_evidence_never_leaks():
    m = SlipAlertMachine("left", AlertConfig(debounce_samples=1), 0.5, 0.3)
    a = m.update(Evidence(5, True, float("nan"), float("nan"), True, float("nan")))
    assert a[0].type == "onset"
    assert a[0].rcof == 0.0 and not a[0].rcof_valid and a[0].slip_fraction == 0.0


def test_unloaded_evidence_raises_no_new_alert_but_a_slip_still_terminates():
    m = SlipAlertMachine("left", AlertConfig(debounce_samples=1), 0.1, 0.1)
    unloaded = Evidence(1000, True, 1.0, 0.2, True, 0.95, loaded=False)
    assert m.update(unloaded) == []                               # no source may raise an onset
    assert m.update(Evidence(1001, False, 0.5, 0.09, True, 0.5, loaded=False)) == []  # nor a warning
    assert m.update(Evidence(1002, True, 1.0, 0.2, True, 0.95))[0].type == "onset"
    end = m.update(Evidence(1003, False, 0.2, 0.05, True, 0.1, loaded=False))
    assert [a.type for a in end] == ["termination"]
