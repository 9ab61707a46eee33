"""RCOF monitor core: gated RCOF, gait events with hysteresis, stance %, step summaries, slip
probability, filters -- and the named hard cases. The streaming monitor and the vectorised offline
analysis are checked against each other on every case."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shoe_floor_ros.core.rcof.filters import CausalLowpass, causal_lowpass, design_lowpass, zero_lag_lowpass
from shoe_floor_ros.core.rcof.gait_events import HEEL_STRIKE, TOE_OFF, GaitEventConfig
from shoe_floor_ros.core.rcof.monitor import RcofMonitor, RcofMonitorConfig
from shoe_floor_ros.core.rcof.offline import analyze_record
from shoe_floor_ros.core.rcof.rcof import UnloadingGate, gate_from_config, rcof_gated, rcof_gated_array
from shoe_floor_ros.core.rcof.stance import StanceEstimator, exact_stance_percent
from shoe_floor_ros.core.rcof.steps import SLIP_LOGISTIC_SLOPE, slip_probability
from shoe_floor_ros.core.timebase import s_to_ns_array as ns

FS = 1000.0


def gait(n_steps: int = 3, stance_s: float = 0.6, swing_s: float = 0.4, peak_n: float = 800.0,
         shear_ratio: float = 0.2, lead_s: float = 0.2, fs: float = FS) -> tuple[np.ndarray, ...]:
    """Synthetic walking: half-sine F_z stances, shear = ratio * F_z with a braking/propulsion sign."""
    period = stance_s + swing_s
    t = np.arange(0.0, lead_s + n_steps * period, 1.0 / fs)
    fz = np.zeros_like(t)
    fx = np.zeros_like(t)
    for k in range(n_steps):
        ph = (t - lead_s - k * period) / stance_s
        m = (ph >= 0) & (ph <= 1)
        fz[m] = peak_n * np.sin(np.pi * ph[m])
        fx[m] = shear_ratio * fz[m] * np.where(ph[m] < 0.5, -1.0, 1.0)
    return t, fx, 0.1 * fx, fz


def run_stream(cfg: RcofMonitorConfig, t, fx, fy, fz):  # type: ignore[no-untyped-def]
    """The streaming monitor over a record of ``t`` [s] (fed as stamps [ns])."""
    m = RcofMonitor(cfg)
    samples, events, steps, alerts = [], [], [], []
    for stamp, *f in zip(ns(t), fx, fy, fz):
        o = m.update(int(stamp), *map(float, f))
        if o.sample is not None:
            samples.append(o.sample)
        events += o.events
        steps += [o.step] if o.step else []
        alerts += [o.alert] if o.alert else []
    o = m.finish()
    events += o.events
    steps += [o.step] if o.step else []
    return m, samples, events, steps, alerts


def assert_stream_matches_offline(cfg, t, fx, fy, fz):  # type: ignore[no-untyped-def]
    m, samples, _, steps, _ = run_stream(cfg, t, fx, fy, fz)
    rec = analyze_record(ns(t), fx, fy, fz, cfg, "none")
    assert len(samples) == len(rec.stamp_ns)
    np.testing.assert_array_equal([s.valid for s in samples], rec.valid)
    np.testing.assert_allclose([s.rcof for s in samples], rec.rcof, atol=1e-12)
    assert len(steps) == len(rec.steps)
    for a, b in zip(steps, rec.steps):
        assert a.heel_strike_ns == b.heel_strike_ns
        assert a.toe_off_ns == b.toe_off_ns
        assert a.peak_rcof_stance == pytest.approx(b.peak_rcof_stance, abs=1e-12)
        assert a.peak_rcof_weight_acceptance == pytest.approx(b.peak_rcof_weight_acceptance, abs=1e-12)
        assert a.partial == b.partial
    return m, samples, steps, rec


def finite_everywhere(samples, steps) -> None:  # type: ignore[no-untyped-def]
    for s in samples:
        assert all(math.isfinite(v) for v in (s.rcof, s.normal_force_n, s.shear_force_n, s.stance_percent))
    for st in steps:
        assert all(math.isfinite(getattr(st, k)) for k in st.__dataclass_fields__ if k != "partial")


# --------------------------------------------------------------------------------------------- RCOF
def test_rcof_gated_definition_and_gate() -> None:
    assert rcof_gated(30.0, 40.0, 100.0, 50.0) == (pytest.approx(0.5), True)
    assert rcof_gated(30.0, 40.0, 49.9, 50.0) == (0.0, False)
    assert gate_from_config(50.0, 0.1, 700.0) == pytest.approx(70.0)
    assert gate_from_config(50.0, 0.1, 0.0) == 50.0


def test_zero_and_negative_fz_never_valid_never_nan() -> None:
    for fz in (0.0, -0.0, -30.0, -1e9, 1e-300):
        for gate in (50.0, 0.0, -5.0, float("nan")):
            r, v = rcof_gated(10.0, -5.0, fz, gate)
            assert (r, v) == (0.0, False)
    r, v = rcof_gated_array([1.0, 1.0, 1.0], [0.0, 0.0, 0.0], [0.0, -10.0, 100.0], 0.0)
    assert list(v) == [False, False, True] and np.all(np.isfinite(r))
    # a stance whose F_z goes negative (sensor drift) and zero: no events, no NaN
    t = np.arange(0, 1, 1 / FS)
    fz = np.where(t < 0.5, 0.0, -25.0)
    _, samples, events, steps, alerts = run_stream(RcofMonitorConfig(), t, np.ones_like(t), t * 0, fz)
    assert not events and not steps and not alerts
    assert not any(s.valid for s in samples) and all(s.rcof == 0.0 for s in samples)


def test_nan_and_inf_components_dropped_and_counted() -> None:
    t, fx, fy, fz = gait(2)
    fx, fz = fx.copy(), fz.copy()
    i = np.searchsorted(t, 0.5)
    fx[i], fz[i + 3], fz[i + 7] = np.nan, np.inf, -np.inf
    m, samples, steps, _ = assert_stream_matches_offline(RcofMonitorConfig(), t, fx, fy, fz)
    assert m.counts["dropped_nonfinite"] == 3
    assert len(samples) == len(t) - 3
    assert [s.partial for s in steps] == [True, False]   # the stance with dropped samples is partial
    finite_everywhere(samples, steps)
    r, v = rcof_gated_array([np.nan, 1.0], [0.0, np.inf], [100.0, 100.0])
    assert not v.any() and np.all(r == 0.0)


# ------------------------------------------------------------------------------------------- events
def test_normal_gait_events_steps_and_stance_percent() -> None:
    t, fx, fy, fz = gait(4, stance_s=0.6)
    m, samples, events, steps, alerts = run_stream(RcofMonitorConfig(), t, fx, fy, fz)
    assert [e.kind for e in events] == [HEEL_STRIKE, TOE_OFF] * 4
    assert len(steps) == 4 and not any(s.partial for s in steps)
    thr_phase = math.asin(20.0 / 800.0) / math.pi * 0.6      # time from onset to the 20 N crossing
    for k, s in enumerate(steps):
        assert s.heel_strike_ns * 1e-9 == pytest.approx(0.2 + k * 1.0 + thr_phase, abs=2e-4)
        assert s.stance_duration_s == pytest.approx(0.6 - 2 * thr_phase, abs=4e-4)
        assert s.peak_rcof_stance == pytest.approx(math.hypot(0.2, 0.02), rel=1e-6)
        assert s.margin == pytest.approx(0.88 - s.peak_rcof_stance)
        assert s.peak_rcof_weight_acceptance_time_s <= 0.3 * s.stance_duration_s
    assert not alerts
    # online stance %: after complete stances, the estimate at mid-stance is ~50 %
    mid = [s for s in samples if s.in_stance and abs(s.stamp_ns * 1e-9 - (3.2 + 0.3)) < 5e-4]
    assert mid and mid[0].stance_percent == pytest.approx(50.0, abs=1.0)
    rec = analyze_record(ns(t), fx, fy, fz)
    j = np.searchsorted(rec.stamp_ns, 3_500_000_000)
    assert rec.stance_percent[j] == pytest.approx(50.0, abs=0.5)
    assert m.stance.expected_stance_s == pytest.approx(steps[0].stance_duration_s, abs=1e-3)


def test_fz_chattering_at_the_contact_threshold() -> None:
    """Noise around 20 N before and after the stance and a 15 ms dip in mid-stance: one step."""
    t, fx, fy, fz = gait(1, lead_s=0.3)
    fz = fz.copy()
    rng = np.random.default_rng(1)
    quiet = fz == 0
    fz[quiet] = 20.0 + rng.choice([-6.0, 6.0], quiet.sum())      # chatter across the threshold
    dip = (t > 0.6) & (t < 0.615)
    fz[dip] = 5.0                                               # short unloading: merged
    cfg = RcofMonitorConfig()
    m, _samples, steps, _ = assert_stream_matches_offline(cfg, t, fx, fy, fz)
    _, _, events, _, _ = run_stream(cfg, t, fx, fy, fz)
    assert [e.kind for e in events] == [HEEL_STRIKE, TOE_OFF]
    assert len(steps) == 1 and not steps[0].partial
    thr_phase = math.asin(20.0 / 800.0) / math.pi * 0.6
    assert steps[0].heel_strike_ns * 1e-9 == pytest.approx(0.3 + thr_phase, abs=2e-3)
    # under chatter the toe-off is resolved to within min_swing_s after the first unloading
    assert 0.9 - thr_phase - 2e-3 <= steps[0].toe_off_ns * 1e-9 <= 0.9 - thr_phase + 0.02 + 2e-3
    assert m.detector.subthreshold_contacts > 0                  # chatter contacts seen, rejected


def test_fz_chattering_at_the_gate_gives_one_alert() -> None:
    """F_z alternating 45/55 N around the 50 N gate with a large shear: valid flips each sample,
    RCOF > ACOF on the valid ones, and exactly one alert (invalid samples do not re-arm it)."""
    t = np.arange(0, 0.3, 1 / FS)
    fz = np.where(np.arange(len(t)) % 2 == 0, 55.0, 45.0)
    fz[:5] = 0.0
    fx = np.full_like(t, 60.0)
    _, samples, _, _, alerts = run_stream(RcofMonitorConfig(available_cof=0.88), t, fx, 0 * t, fz)
    assert {s.valid for s in samples[10:]} == {True, False}
    assert len(alerts) == 1
    assert alerts[0].rcof == pytest.approx(60 / 55) and 0.5 < alerts[0].confidence <= 1.0


def test_rcof_alert_when_above_available_cof_and_rearm() -> None:
    t, fx, fy, fz = gait(2, shear_ratio=0.3)
    cfg = RcofMonitorConfig(available_cof=0.25)
    _, samples, _, steps, alerts = run_stream(cfg, t, fx, fy, fz)
    # RCOF = 0.3015 (> 0.25) whenever valid: it never drops below 0.9 * ACOF inside a stance, so
    # the alert re-arms only at the next contact: one alert per stance
    assert len(alerts) == 2
    assert [a.sequence for a in alerts] == [0, 1]
    assert all(s.slip_probability > 0.9 and s.margin < 0 for s in steps)
    first_valid_above = next(s.stamp_ns for s in samples if s.valid and s.rcof > 0.25)
    assert alerts[0].stamp_ns == first_valid_above


def test_missing_samples_gap_marks_the_stance_partial() -> None:
    t, fx, fy, fz = gait(3)
    keep = ~((t > 1.4) & (t < 1.5))               # 100 ms hole in the second stance
    keep &= ~((t > 2.4) & (t < 2.402))            # one missing sample in the third: no gap
    m, _, steps, _ = assert_stream_matches_offline(RcofMonitorConfig(), t[keep], fx[keep], fy[keep], fz[keep])
    assert [s.partial for s in steps] == [False, True, False]
    assert m.counts["gaps"] == 1


def test_time_going_backwards_is_dropped() -> None:
    t, fx, fy, fz = gait(1)
    t2 = t.copy()
    t2[300] = t2[100]                              # a stale, out-of-order sample
    m, _samples, steps, _ = assert_stream_matches_offline(RcofMonitorConfig(), t2, fx, fy, fz)
    assert m.counts["dropped_time"] == 1 and steps[0].partial


def test_saturated_sensor() -> None:
    t, fx, fy, fz = gait(2, peak_n=900.0)
    fz = fz.copy()
    fz[t > 1.0] *= 800.0 / 900.0                    # a lighter second step stays within range
    fz = np.minimum(fz, 850.0)                      # the first one clips at the sensor's 850 N
    cfg = RcofMonitorConfig(saturation_n=850.0)
    m, samples, steps, rec = assert_stream_matches_offline(cfg, t, fx, fy, fz)
    assert m.counts["saturated"] > 0 and rec.counts["saturated"] == m.counts["saturated"]
    assert [s.partial for s in steps] == [True, False]
    sat = [s for s in samples if s.normal_force_n >= 850.0]
    assert sat and not any(s.valid for s in sat)


def test_recording_starts_and_ends_mid_stance() -> None:
    t, fx, fy, fz = gait(3, lead_s=0.0)
    a, b = np.searchsorted(t, [0.3, 2.5])
    sl = slice(a, b)                               # starts in stance 1, ends in stance 3
    _m, samples, steps, _ = assert_stream_matches_offline(RcofMonitorConfig(), t[sl], fx[sl], fy[sl], fz[sl])
    _, _, events, _, _ = run_stream(RcofMonitorConfig(), t[sl], fx[sl], fy[sl], fz[sl])
    assert [s.partial for s in steps] == [True, False, True]
    assert steps[0].heel_strike_ns == ns(t[a])
    assert steps[-1].toe_off_ns == ns(t[b - 1])
    # no heel strike reported for the stance already under way, no toe-off for the one cut off
    assert [e.kind for e in events] == [TOE_OFF, HEEL_STRIKE, TOE_OFF, HEEL_STRIKE]
    finite_everywhere(samples, steps)


def test_short_contact_gives_events_but_no_step() -> None:
    t = np.arange(0, 0.5, 1 / FS)
    fz = np.where((t > 0.1) & (t < 0.17), 300.0, 0.0)
    m, _, events, steps, _ = run_stream(RcofMonitorConfig(), t, 0 * t, 0 * t, fz)
    assert [e.kind for e in events] == [HEEL_STRIKE, TOE_OFF] and not steps
    assert m.counts["short_stances"] == 1


def test_bad_config_rejected() -> None:
    with pytest.raises(ValueError):
        GaitEventConfig(contact_threshold_n=60.0, confirm_threshold_n=50.0)
    with pytest.raises(ValueError):
        RcofMonitorConfig(gate_n=float("nan"))
    with pytest.raises(ValueError):
        RcofMonitorConfig(weight_acceptance_fraction=0.0)
    with pytest.raises(ValueError, match="unloading_fraction"):
        RcofMonitorConfig(unloading_fraction=1.5)


def test_random_records_stream_equals_offline() -> None:
    rng = np.random.default_rng(7)
    for _ in range(5):
        t, fx, fy, fz = gait(3, stance_s=rng.uniform(0.4, 0.9), swing_s=rng.uniform(0.2, 0.5))
        fz = fz + rng.normal(0, 8.0, len(t))
        fx = fx + rng.normal(0, 3.0, len(t))
        keep = rng.random(len(t)) > 0.01
        fz[rng.integers(0, len(t), 4)] = np.nan
        _, samples, steps, _ = assert_stream_matches_offline(
            RcofMonitorConfig(saturation_n=790.0), t[keep], fx[keep], fy[keep], fz[keep])
        finite_everywhere(samples, steps)


# ------------------------------------------------------------------------------ stance, slip model
def test_stance_estimator_and_exact_percent() -> None:
    est = StanceEstimator(default_stance_s=0.5, history=3)
    assert est.percent(250_000_000, 0) == pytest.approx(50.0)
    for d in (0.6, 0.7, 0.8, 10.0):
        est.add_stance(d)
    assert est.expected_stance_s == pytest.approx(0.8)      # median of the last three
    assert est.percent(100 * 10**9, 0) == 100.0 and est.percent(-(10**9), 0) == 0.0
    np.testing.assert_allclose(exact_stance_percent(ns([1.0, 1.5, 2.0]), 10**9, 2 * 10**9), [0, 50, 100])
    assert np.all(exact_stance_percent(ns([1.0]), 10**9, 10**9) == 0.0)


def test_slip_probability_model() -> None:
    assert SLIP_LOGISTIC_SLOPE == pytest.approx(math.log(1.7) / 0.01)
    assert slip_probability(0.3, 0.3) == pytest.approx(0.5)
    p1, p2 = slip_probability(0.20, 0.25), slip_probability(0.21, 0.25)
    assert (p2 / (1 - p2)) / (p1 / (1 - p1)) == pytest.approx(1.7)   # odds ratio per 0.01 RCOF
    assert slip_probability(0.25, 0.88) < 1e-12                          # normal walking, clean floor
    assert slip_probability(0.25, 0.17) > 0.98                           # WD-40 (MOS ACOF)
    for r in (-1e300, 1e300, float("nan"), float("inf")):
        assert 0.0 <= slip_probability(r, 0.5) <= 1.0


# ----------------------------------------------------------------------------------------- filters
def test_causal_filter_streaming_equals_block_and_zero_lag_has_no_delay() -> None:
    x = np.zeros((1000, 3))
    x[400:600, 2] = np.hanning(200) * 800
    f = CausalLowpass(20.0, FS, 2)
    stream = np.array([f(r) for r in x])
    np.testing.assert_allclose(stream, causal_lowpass(x, FS, 20.0, 2), atol=1e-9)
    zl = zero_lag_lowpass(x, FS, 20.0, 2)
    assert abs(int(np.argmax(zl[:, 2])) - int(np.argmax(x[:, 2]))) <= 1
    assert int(np.argmax(stream[:, 2])) - int(np.argmax(x[:, 2])) > 5   # causal: delayed
    with pytest.raises(ValueError):
        design_lowpass(600.0, FS)


def test_online_filter_reduces_an_impact_transient() -> None:
    t, fx, fy, fz = gait(1)
    fx = fx.copy()
    hs = np.searchsorted(t, 0.215)
    fx[hs:hs + 5] -= 60.0                          # 5 ms shear spike at heel strike
    raw = run_stream(RcofMonitorConfig(), t, fx, fy, fz)[3][0]
    filt = run_stream(RcofMonitorConfig(online_cutoff_hz=20.0), t, fx, fy, fz)[3][0]
    off = analyze_record(ns(t), fx, fy, fz, RcofMonitorConfig(offline_cutoff_hz=20.0)).steps[0]
    assert filt.peak_rcof_weight_acceptance < 0.8 * raw.peak_rcof_weight_acceptance
    assert off.peak_rcof_weight_acceptance < 0.8 * raw.peak_rcof_weight_acceptance


def test_toe_off_noise_gives_no_alert_while_unloading() -> None:
    """Named hard case: toe-off with RCOF noise. The shear stays at 0.2 F_z (below ACOF 0.25) but
    a 6 N shear offset (a few N of sensor noise / drift) makes RCOF > ACOF once F_z < 120 N as
    the foot unloads. No alert then; with the gate off the same record alerts (the test can fail)."""
    t, fx, fy, fz = gait(1, shear_ratio=0.2)
    fx = fx + np.where(fz > 0, 6.0, 0.0)
    late = (t > 0.2 + 0.3) & (fz > 50.0) & (np.hypot(fx, fy) / np.maximum(fz, 1e-9) > 0.25)
    assert late.any()                                           # the case is really in the record
    _, _, _, _, alerts = run_stream(RcofMonitorConfig(available_cof=0.25), t, fx, fy, fz)
    assert alerts == []
    _, _, _, _, alerts = run_stream(RcofMonitorConfig(available_cof=0.25, unloading_fraction=0.0),
                                    t, fx, fy, fz)
    assert len(alerts) == 1 and alerts[0].stamp_ns > 500_000_000


def test_unloading_gate() -> None:
    g = UnloadingGate(0.3)
    assert [g.update(f) for f in (100.0, 800.0, 300.0, 239.0, 900.0)] == [False, False, False, True, False]
    g.reset()
    assert g.update(50.0) is False                              # a new contact starts unarmed
    assert UnloadingGate(0.0).update(0.0) is False
    with pytest.raises(ValueError, match="unloading_fraction"):
        UnloadingGate(1.0)
