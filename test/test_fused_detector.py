"""Fused slip detector (core.friction.fused) on hand-made wrench series, and the scoring rules
(sim.truth.scoring). The population figures are in ``shoe-floor bench detection``."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shoe_floor_ros.core.friction.alerts import ONSET, PARTIAL_SLIP, TERMINATION
from shoe_floor_ros.core.friction.fused import FusedConfig, FusedSlipDetector
from shoe_floor_ros.sim.truth.scoring import Emitted, TrueEvent, score

DT = 10_000_000


def _feed(det: FusedSlipDetector, rcof: np.ndarray, fz: np.ndarray, t0: int = 0) -> list:
    out = []
    for k, (r, f) in enumerate(zip(rcof, fz)):
        out += det.update(t0 + k * DT, -r * f, 0.0, f)
    return out


def _stance(n: int = 60) -> np.ndarray:
    return np.concatenate([[0.0], np.linspace(100.0, 800.0, n // 2),
                           np.linspace(800.0, 300.0, n // 2), [0.0]])


def test_a_coulomb_slide_gives_onset_and_termination() -> None:
    fz = _stance()
    r = np.concatenate([[0.0], np.full(20, 0.09), np.linspace(0.06, 0.02, fz.size - 21)])
    det = FusedSlipDetector(cfg=FusedConfig(mu_static=0.15, mu_kinetic=0.1, margin=0.2))
    al = _feed(det, r, fz)
    kinds = [a.type for a in al]
    assert ONSET in kinds and TERMINATION in kinds
    on = next(a for a in al if a.type == ONSET)
    assert on.decided_ns <= 4 * DT
    assert all(math.isfinite(a.rcof) and math.isfinite(a.available_cof) for a in al)


def test_a_held_foot_with_falling_rcof_gives_no_onset_but_without_coulomb_it_does() -> None:
    """Heel strike on a marginal floor: the RCOF peaks near the (configured) COF then falls as
    the body passes over the foot. The Coulomb evidence rejects it; without it (RCOF + margin
    only) the same samples give an onset: the test can fail."""
    fz = _stance()
    r = np.concatenate([[0.0], 0.1 * (1.0 - 0.04 * np.arange(fz.size - 1))]).clip(0.0)
    cfg = FusedConfig(mu_static=0.12, mu_kinetic=0.1, margin=0.2, use_drop=False)
    assert not [a for a in _feed(FusedSlipDetector(cfg=cfg), r, fz) if a.type == ONSET]
    cfg_nc = FusedConfig(mu_static=0.12, mu_kinetic=0.1, margin=0.2, use_coulomb=False,
                         use_drop=False)
    assert [a for a in _feed(FusedSlipDetector(cfg=cfg_nc), r, fz) if a.type == ONSET]


def test_margin_catches_a_floor_below_its_configured_cof() -> None:
    fz = _stance()
    r = np.concatenate([[0.0], np.full(fz.size - 1, 0.08)])     # slides at 0.08, told 0.1
    with_m = FusedSlipDetector(cfg=FusedConfig(mu_static=0.12, mu_kinetic=0.1, margin=0.25))
    no_m = FusedSlipDetector(cfg=FusedConfig(mu_static=0.12, mu_kinetic=0.1, margin=0.0))
    assert any(a.type == ONSET for a in _feed(with_m, r, fz))
    assert not any(a.type == ONSET for a in _feed(no_m, r, fz))


def test_online_cof_learns_from_a_confirmed_slide() -> None:
    fz = _stance()
    r = np.concatenate([[0.0], np.full(20, 0.08), np.linspace(0.05, 0.02, fz.size - 21)])
    det = FusedSlipDetector(cfg=FusedConfig(mu_static=0.15, mu_kinetic=0.1, margin=0.25,
                                            learn_rate=1.0))
    _feed(det, r, fz)
    assert det.counters.learned == 1 and det.mu_hat == pytest.approx(0.08, abs=2e-3)
    off = FusedSlipDetector(cfg=FusedConfig(mu_static=0.15, mu_kinetic=0.1, margin=0.25,
                                            learn=False))
    _feed(off, r, fz)
    assert off.mu_hat == 0.1


def test_partial_warning_before_the_rcof_reaches_the_cof() -> None:
    fz = _stance()
    r = np.concatenate([[0.0], np.linspace(0.0, 0.095, fz.size - 1)])
    al = _feed(FusedSlipDetector(cfg=FusedConfig(mu_static=0.12, mu_kinetic=0.1,
                                                 partial_ratio=0.6)), r, fz)
    assert [a.type for a in al][:1] == [PARTIAL_SLIP]


def test_bad_input_is_counted_and_dropped() -> None:
    det = FusedSlipDetector()
    assert det.update(1, float("nan"), 0.0, 500.0) == []
    assert det.update(2, 0.0, 0.0, 500.0) == []
    assert det.update(2, 0.0, 0.0, 500.0) == []       # stamp not increasing
    assert det.counters.bad_input == 2 and det.counters.samples == 1


@pytest.mark.parametrize("kw", [dict(margin=1.0), dict(window=0), dict(mu_kinetic=0.0),
                                dict(debounce=1.5), dict(unloading_fraction=2.0)])
def test_bad_config_is_a_clear_error(kw) -> None:
    with pytest.raises(ValueError):
        FusedConfig(**kw)


def test_scoring_rules() -> None:
    ms = 1_000_000
    ev = [TrueEvent(100 * ms, 200 * ms, 600 * ms), TrueEvent(1100 * ms, 1150 * ms, 1600 * ms)]
    alerts = [Emitted("partial_slip", 80 * ms), Emitted("onset", 120 * ms),
              Emitted("onset", 150 * ms),                 # second onset of one event: false
              Emitted("termination", 230 * ms),
              Emitted("onset", 1250 * ms),                # 150 ms late: a miss and a false onset
              Emitted("onset", 700 * ms)]                 # no slip at all: false
    s = score(ev, alerts, [0, 1000 * ms])
    assert (s.events, s.hits, s.false_onsets, s.stances) == (2, 1, 3, 2)
    assert s.onset_delay_ms == [20.0] and s.term_delay_ms == [30.0]
    assert s.partial_lead_ms == [20.0]
    assert s.recall == 0.5 and s.false_per_100 == 150.0
    early = score(ev[:1], [Emitted("onset", 75 * ms)], [0])
    assert early.hits == 1 and early.onset_delay_ms == [-25.0]
    assert score(ev[:1], [Emitted("onset", 65 * ms)], [0]).hits == 0


def _slip_processor(**kw):
    from shoe_floor_ros.core.friction.predictor import SlipPredictorConfig
    from shoe_floor_ros.processors.slip import SlipProcessor
    return SlipProcessor(SlipPredictorConfig(mu_static=0.15, mu_dynamic=0.1, **kw), "left",
                         live=False)


def _feed_processor(proc, rcof: np.ndarray, fz: np.ndarray) -> list:
    from shoe_floor_ros.core.interfaces import StampedWrench
    out = []
    for k, (r, f) in enumerate(zip(rcof, fz)):
        out += proc.step("ft/total_wrench", StampedWrench(k * DT, -r * f, 0.0, f, 0.0, 0.0, 0.0),
                         None)
    return out


def test_slip_processor_publishes_the_fused_alerts_on_slip_alerts_as_their_own_source() -> None:
    from shoe_floor_ros.core.friction.alerts import SOURCE_FUSED
    from shoe_floor_ros.processors.slip import ALERTS
    fz = _stance()
    r = np.concatenate([[0.0], np.full(20, 0.09), np.linspace(0.06, 0.02, fz.size - 21)])
    proc = _slip_processor()
    out = _feed_processor(proc, r, fz)       # wrench only: no pressure field, no model frame
    assert out and all(t == ALERTS and a.source == SOURCE_FUSED for t, a in out)
    assert ONSET in [a.type for _, a in out] and proc.health().values["fused_alerts"] == len(out)
    msg = proc.encode(ALERTS, out[0][1], None)
    assert msg.source == SOURCE_FUSED and msg.evidence_mask == SOURCE_FUSED
    assert _feed_processor(_slip_processor(fused=False), r, fz) == []


def test_a_live_cof_change_reaches_the_fused_detector_and_restarts_its_estimate() -> None:
    fz = _stance()
    r = np.concatenate([[0.0], np.full(20, 0.09), np.linspace(0.06, 0.02, fz.size - 21)])
    proc = _slip_processor()
    _feed_processor(proc, r, fz)
    assert proc.fused.counters.learned == 1 and proc.fused.mu_hat != 0.1
    proc.cfg.mu_static, proc.cfg.mu_dynamic = 1.05, 0.75          # the dry floor, set live
    proc.reconfigure({"mu_dynamic": (0.1, 0.75)})
    assert proc.fused.mu_hat == 0.75 and proc.fused.cfg.mu_static == 1.05
    assert proc.fused.counters.learned == 0
    # on the dry floor the same forces are far below the cone: no onset
    assert not [a for _, a in _feed_processor(proc, r, fz) if a.type == ONSET]


def test_logistic_gate_rejects_what_its_weights_score_low_and_keeps_the_rest() -> None:
    from shoe_floor_ros.core.friction.fused import FEATURES
    fz = _stance()
    r = np.concatenate([[0.0], np.full(20, 0.09), np.linspace(0.06, 0.02, fz.size - 21)])
    base = FusedConfig(mu_static=0.15, mu_kinetic=0.1, margin=0.2, gate=())
    seen: list[list[float]] = []
    det = FusedSlipDetector(cfg=base)
    det.on_candidate = lambda ns, x: seen.append(x)
    assert any(a.type == ONSET for a in _feed(det, r, fz)) and seen
    assert all(len(x) == len(FEATURES) and all(math.isfinite(v) for v in x) for x in seen)
    n = len(FEATURES) + 1
    reject = FusedConfig(mu_static=0.15, mu_kinetic=0.1, margin=0.2, gate=(-10.0,) + (0.0,) * (n - 1))
    accept = FusedConfig(mu_static=0.15, mu_kinetic=0.1, margin=0.2, gate=(10.0,) + (0.0,) * (n - 1))
    assert not any(a.type == ONSET for a in _feed(FusedSlipDetector(cfg=reject), r, fz))
    assert any(a.type == ONSET for a in _feed(FusedSlipDetector(cfg=accept), r, fz))
    with pytest.raises(ValueError, match="gate"):
        FusedConfig(gate=(1.0, 2.0))
    with pytest.raises(ValueError, match="gate_threshold"):
        FusedConfig(gate_threshold=1.0)


def test_fit_logistic_separates_a_separable_sample() -> None:
    from shoe_floor_ros.bench.detection import fit_logistic
    rng = np.random.default_rng(0)
    x = rng.normal(size=(400, 3)) * [1.0, 5.0, 0.1] + [0.0, 10.0, 1.0]
    y = (x[:, 0] + 0.2 * (x[:, 1] - 10.0) > 0).astype(float)
    w = fit_logistic(x, y, l2=0.01)
    pred = (w[0] + x @ w[1:]) > 0
    assert np.mean(pred == y.astype(bool)) > 0.97
