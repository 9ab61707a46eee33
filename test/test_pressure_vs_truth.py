"""The normal-load estimator against fields outside its family: sigma held per
stance vs per frame, and ``shoe-floor bench pressure_truth`` on a small run."""

from __future__ import annotations

import json

import numpy as np
import pytest

from shoe_floor_ros.bench import pressure_truth
from shoe_floor_ros.core.pressure.estimator import PressureEstimator, PressureEstimatorConfig


def test_sigma_per_stance_is_held_after_its_fit_frames_and_reset_by_a_new_stance() -> None:
    rng = np.random.default_rng(0)
    frames = pressure_truth.sigma_frames(rng, n=14)
    held = PressureEstimator(PressureEstimatorConfig(sigma_mode="stance", sigma_stance_frames=4))
    free = PressureEstimator(PressureEstimatorConfig(sigma_mode="frame"))
    sig_h, sig_f = [], []
    for f in frames:
        sig_h.append(held.estimate(f.polygon, f.forces, f.psecr, f.stance_fraction).params.heel_sigma)
        sig_f.append(free.estimate(f.polygon, f.forces, f.psecr, f.stance_fraction).params.heel_sigma)
    assert np.ptp(sig_h[5:]) < 1e-12                  # held from frame 5 on
    assert np.ptp(sig_f[5:]) > 0.05                   # per frame it follows the true 0.25 -> 0.6
    held.reset()
    assert held._sigma_held is None and held._sigma_fits == []
    with pytest.raises(ValueError, match="sigma_mode"):
        PressureEstimatorConfig(sigma_mode="step")


def test_bench_pressure_truth_small_run(capsys) -> None:
    assert pressure_truth.main(["--stances", "1"]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert set(out) >= {f"truth/{c}/sigma {m}" for c in pressure_truth.CONTOURS
                        for m in ("frame", "stance")}
    r = out["truth/outline/sigma frame"]
    assert r["frames"] > 5 and 0 < r["l2_rel_p50"] < 2 and r["cop_mm_p50"] < 30
    # outside its family the estimator is measurably off (this check can fail either way)
    assert out["sigma_varies/sigma frame"]["l2_rel_p50"] < r["l2_rel_p50"]
