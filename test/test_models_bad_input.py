"""The models never crash on bad input and never put a non-finite number in a field or alert:
a seeded fuzz over the pressure stream -> slip predictor and the RCOF monitor (NaN, Inf, huge
finite values, negative loads, out-of-order times), and the case the fuzz found."""

from __future__ import annotations

import numpy as np

from shoe_floor_ros.core.friction.predictor import SlipPredictor, SlipPredictorConfig
from shoe_floor_ros.core.interfaces import CalibratedPsecrFrame
from shoe_floor_ros.core.pressure.stream import FootPressure, PressureStreamConfig, Wrench3
from shoe_floor_ros.core.rcof.monitor import RcofMonitor, RcofMonitorConfig

T0 = 1_700_000_000_000_000_000
SPECIAL = [0.0, -0.0, np.nan, np.inf, -np.inf, 1e300, -1e300, 1e-300, -5.0, 800.0, 5e4]
N_UNITS = 32


def _frame(force: np.ndarray, rng: np.random.Generator) -> CalibratedPsecrFrame:
    ux = np.linspace(0.01, 0.25, N_UNITS)
    uy = np.random.default_rng(0).uniform(-0.04, 0.04, N_UNITS)
    return CalibratedPsecrFrame(force, rng.integers(0, 2, N_UNITS).astype(np.uint8) * 0, ux, uy,
                      (np.arange(N_UNITS) // 3).astype(np.uint16))


def test_absurd_psecr_reading_is_flagged_not_a_crash() -> None:
    # found by the fuzz below: a finite but absurd unit reading made the longitudinal fit raise
    fp = FootPressure(PressureStreamConfig())
    rng = np.random.default_rng(0)
    force = np.full(N_UNITS, 20.0)
    force[5] = 1e300
    out = fp.add_psecr(T0, _frame(force, rng))
    for s in ("total", "fore", "hind"):
        out += fp.add_wrench(s, T0, Wrench3(800.0 if s == "total" else 400.0, 1.0, -80.0))
    assert len(out) == 1
    est = out[0][1]
    assert np.all(np.isfinite(est.field.values))
    assert est.dropped_units >= 1 or not est.valid


def test_wrench_outside_the_physical_range_is_bad_input() -> None:
    fp = FootPressure(PressureStreamConfig())
    out = fp.add_psecr(T0, _frame(np.full(N_UNITS, 20.0), np.random.default_rng(0)))
    for s in ("total", "fore", "hind"):
        out += fp.add_wrench(s, T0, Wrench3(1e300, 0.0, 0.0))
    est = out[0][1]
    assert not est.valid and est.flags & 2 and not np.any(est.field.values)


def test_seeded_fuzz_never_raises_and_never_emits_nan() -> None:
    rng = np.random.default_rng(1)

    def val(scale: float = 800.0) -> float:
        return float(rng.choice(SPECIAL)) if rng.random() < 0.3 else float(rng.normal(scale / 2, scale))

    fp = FootPressure(PressureStreamConfig())
    sp = SlipPredictor(SlipPredictorConfig())
    rm = RcofMonitor(RcofMonitorConfig())
    solved = 0
    for k in range(600):
        st = T0 + k * 10_000_000 + int(rng.integers(-3, 3)) * 1_000_000
        force = np.array([val(30) for _ in range(N_UNITS)])
        out = fp.add_psecr(st, _frame(force, rng))
        for s in ("total", "fore", "hind"):
            out += fp.add_wrench(s, st + int(rng.integers(-2, 3)) * 1_000_000,
                                 Wrench3(val(), val(50), val(50)))
        for _, est in out:
            assert np.all(np.isfinite(est.field.values))
            res, alerts = sp.update(st, est.field if est.valid else None, val(100), val(100), val())
            if res is not None:
                solved += 1
                assert np.all(np.isfinite(res.friction_x_n)) and np.all(np.isfinite(res.friction_y_n))
            for a in alerts:
                assert np.isfinite([a.rcof, a.available_cof, a.slip_fraction, a.confidence]).all()
        o = rm.update(round((k * 0.01 - 0.05 * (rng.random() < 0.05)) * 1e9), val(100), val(100), val())
        if o.sample is not None:
            assert np.isfinite(o.sample.rcof)
        if o.alert is not None:
            assert np.isfinite([o.alert.rcof, o.alert.confidence]).all()
    assert solved > 20          # the fuzz reached the solver, not only the input checks
