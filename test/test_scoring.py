"""Alerts scored against ground truth: episodes, detection windows, false onsets, per emitter."""

from __future__ import annotations

import numpy as np

from shoe_floor_ros.report.scoring import Episode, episode_rows, episodes, scores


def test_episodes_from_truth_samples() -> None:
    t = np.arange(10) * 0.01
    slip = np.array([0, 1, 1, 0, 0, 1, 0, 0, 1, 1], bool)
    assert episodes(t, slip) == [Episode(0.01, 0.02), Episode(0.05, 0.05), Episode(0.08, 0.09)]
    assert episodes(t, np.zeros(10, bool)) == []


def test_scores_count_hits_misses_and_false_onsets_per_emitter() -> None:
    eps = [Episode(1.0, 1.2), Episode(3.0, 3.1)]
    alerts = [{"type": "onset", "stamp_s": 0.9},                        # 100 ms early: a hit
              {"type": "onset", "stamp_s": 1.1},                        # second onset, same slip
              {"type": "termination", "stamp_s": 1.25},
              {"type": "onset", "stamp_s": 2.0},                        # no slip there: false
              {"type": "onset", "stamp_s": 3.5},                        # after the end: false
              {"type": "onset", "stamp_s": 3.02, "emitter": "rcof_monitor"},
              {"type": "onset", "stamp_s": 1.05, "source": "fused"}]         # the fused emitter
    sp, fu, rm = scores("left", eps, alerts)
    assert (fu["emitter"], fu["detected"], fu["false_onsets"], fu["onset_delay_ms_max"]) == (
        "fused", 1, 0, 50.0)
    assert (sp["emitter"], sp["detected"], sp["missed"], sp["false_onsets"]) == ("slip_predictor", 1, 1, 2)
    assert sp["onset_delay_ms_median"] == -100.0 and sp["termination_delay_ms_median"] == 50.0
    assert (rm["detected"], rm["missed"], rm["false_onsets"], rm["onset_delay_ms_max"]) == (1, 1, 0, 20.0)
    rows = episode_rows("left", eps, alerts)
    assert rows[0]["onset_delay_ms"] == -100.0 and rows[0]["rcof_monitor_alert_s"] == ""
    assert rows[1]["onset_alert_s"] == "" and rows[1]["rcof_monitor_delay_ms"] == 20.0
    assert rows[0]["fused_delay_ms"] == 50.0 and rows[1]["fused_alert_s"] == ""


def test_consistency_bench_alerts_quick_default_finds_every_slip_without_false_onsets() -> None:
    import json
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "shoe_floor_ros.bench.alerts", "--quick", "--steps", "1"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    last = json.loads(r.stdout.strip().splitlines()[-1])
    assert last["default_episodes"] == 4 and last["default_detected"] == 4  # 2 scenes x 2 noise levels
    assert last["default_false_onsets"] == 0
    assert 0.0 <= last["default_worst_seen_delay_ms"] <= 40.0
