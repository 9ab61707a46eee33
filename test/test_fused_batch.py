"""The fused detector over a whole record in one compiled call (core/friction/fused_batch.py)
gives the alerts, counters and COF estimate of the streaming detector fed sample by sample (its
reference, the live path), on the committed bags at several COFs and settings and on a noisy
synthetic stream with NaN and out-of-order samples; the offline slip stage uses it."""

from __future__ import annotations

import numpy as np
import pytest

from shoe_floor_ros.core.friction.fused import FusedConfig, FusedSlipDetector
from shoe_floor_ros.core.friction.fused_batch import detect_record
from shoe_floor_ros.offline.column_feed import column_envelopes
from shoe_floor_ros.resources import bags_dir

BAGS = ("delayed_slip_soap", "slip_and_stop_soap", "heel_slip", "normal_dry_hard")
VARIANTS = ({}, {"gate": ()}, {"use_coulomb": False}, {"debounce": 2, "window": 3},
            {"learn": False, "use_drop": False}, {"window": 1})


def _streamed(cfg: FusedConfig, st, fx, fy, fz) -> tuple[list, FusedSlipDetector]:
    det = FusedSlipDetector("left", cfg)
    out = []
    for s, a, b, c in zip(st.tolist(), fx.tolist(), fy.tolist(), fz.tolist(), strict=True):
        out += det.update(s, a, b, c)
    return out, det


def _same(cfg: FusedConfig, st, fx, fy, fz) -> int:
    want, ref = _streamed(cfg, st, fx, fy, fz)
    det = FusedSlipDetector("left", cfg)
    got = detect_record(det, st, fx, fy, fz)
    assert got == want
    assert (det.counters, det.mu_hat, det.sequence, det.sliding) == (
        ref.counters, ref.mu_hat, ref.sequence, ref.sliding)
    return len(want)


def _wrenches(name: str) -> tuple[np.ndarray, ...]:
    w = [e.value for e in column_envelopes(bags_dir() / name, ["/left/ft/total_wrench"])]
    return (np.array([x.stamp_ns for x in w], dtype=np.int64), np.array([x.fx_n for x in w]),
            np.array([x.fy_n for x in w]), np.array([x.fz_n for x in w]))


@pytest.mark.parametrize("name", BAGS)
def test_record_equals_streaming_on_bags(name: str) -> None:
    if not (bags_dir() / name).exists():
        pytest.skip("committed bag missing")
    arrays = _wrenches(name)
    n = sum(_same(FusedConfig(mus, muk, **extra), *arrays)
            for mus, muk in ((1.05, 0.75), (0.12, 0.1), (0.3, 0.25)) for extra in VARIANTS)
    assert n > 0                            # every bag alerts at one of these COFs at least


def test_record_equals_streaming_on_noisy_stream_with_bad_samples() -> None:
    rng = np.random.default_rng(0)
    n = 4000
    t = np.cumsum(rng.integers(5_000_000, 15_000_000, n)).astype(np.int64)
    fz = np.clip(600 * np.sin(np.arange(n) / 40.0), -50, None) + rng.normal(0, 20, n)
    fx = fz * (0.1 + 0.15 * rng.random(n)) * np.sign(rng.normal(size=n))
    fy = fz * 0.05 * rng.normal(size=n)
    fx[::97] = np.nan
    t[::211] -= 30_000_000                  # out of order: dropped
    kinds = 0
    for mus, muk in ((0.2, 0.15), (0.25, 0.2)):
        kinds += _same(FusedConfig(mus, muk), t, fx, fy, fz)
    assert kinds > 100                      # onsets, partial slips and terminations


def test_record_needs_a_fresh_detector() -> None:
    det = FusedSlipDetector("left", FusedConfig())
    det.update(1, 0.0, 0.0, 100.0)
    with pytest.raises(ValueError, match="fresh"):
        detect_record(det, np.array([2], dtype=np.int64), np.zeros(1), np.zeros(1), np.ones(1))


def test_offline_slip_processor_equals_streaming_across_a_floor_change() -> None:
    """The slip processor's record mode (offline stage) gives the streaming alerts also when the
    floor changes mid-record (the samples so far go through the streaming detector)."""
    from shoe_floor_ros.core.friction.predictor import SlipPredictorConfig
    from shoe_floor_ros.core.interfaces import StampedWrench
    from shoe_floor_ros.processors.slip import SlipProcessor

    st, fx, fy, fz = _wrenches("slip_and_stop_soap")
    change = len(st) // 2
    got = {}
    for record in (False, True):
        for switch in (None, change):
            proc = SlipProcessor(SlipPredictorConfig(mu_static=0.12, mu_dynamic=0.1), "left",
                                 live=False, fused_record=record)
            out = []
            for k, w in enumerate(zip(st.tolist(), fx.tolist(), fy.tolist(), fz.tolist(),
                                      strict=True)):
                if k == switch:
                    proc.cfg.mu_static, proc.cfg.mu_dynamic = 0.3, 0.25
                    proc.reconfigure({"mu_static": (0.12, 0.3)})
                out += proc.step("ft/total_wrench", StampedWrench(*w), None)
            got[record, switch] = [a for _t, a in out + proc.flush()]
    assert got[True, None] == got[False, None] and got[True, None]
    assert got[True, change] == got[False, change] != got[False, None]
