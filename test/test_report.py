"""``shoe-floor analyze`` writes the analyst's report: figures, tables, alerts against truth;
benchmarks end with one JSON line."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BAG = ROOT / "bags" / "delayed_slip_soap"


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "shoe_floor_ros.cli.main", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=180)


def test_analyze_writes_report_with_figures_and_truth(tmp_path: Path) -> None:
    out = tmp_path / "rep"
    r = _cli("analyze", str(BAG), "--out", str(out), "--feet", "left", "--floor", "soap", "--no-progress")
    assert r.returncode == 0, r.stderr
    html = (out / "report.html").read_text()
    for fig in ("rcof_stance_left.png", "grf_left.png", "pressure_left.png", "alert_timeline.png",
                "friction_onset_left.png"):
        assert f"src='{fig}'" in html, fig
        assert (out / fig).stat().st_size > 5000, fig      # a real picture, not an empty canvas
    with (out / "alerts_vs_truth.csv").open() as fh:
        episodes = list(csv.DictReader(fh))
    assert len(episodes) == 1                               # the bag's one true slip episode
    assert episodes[0]["onset_alert_s"] and episodes[0]["termination_alert_s"]
    assert abs(float(episodes[0]["onset_delay_ms"])) <= 20.0
    with (out / "alert_scores.csv").open() as fh:
        scores = {r["emitter"]: r for r in csv.DictReader(fh)}
    for emitter in ("slip_predictor", "rcof_monitor"):
        assert scores[emitter]["detected"] == "1" and scores[emitter]["false_onsets"] == "0", emitter
    assert "alert scores against ground truth" in html
    with (out / "steps.csv").open() as fh:
        steps = list(csv.DictReader(fh))
    assert len(steps) == 1 and float(steps[0]["peak_rcof_stance"]) > 0.1


def test_dry_floor_config_gives_no_onset_on_the_same_bag(tmp_path: Path) -> None:
    # the floor's COF is what decides: with dry friction the same forces never slip
    out = tmp_path / "dry"
    r = _cli("analyze", str(BAG), "--out", str(out), "--feet", "left", "--floor", "dry", "--no-progress")
    assert r.returncode == 0, r.stderr
    with (out / "alerts.csv").open() as fh:
        assert not [a for a in csv.DictReader(fh) if a["type"] == "onset"]


def test_bench_ends_with_one_json_line() -> None:
    r = _cli("bench", "throughput", "--repeat", "1", "--all-bags")
    assert r.returncode == 0, r.stderr
    last = json.loads(r.stdout.strip().splitlines()[-1])
    assert last["x_realtime_no_camera"] > 0 and last["x_realtime_camera"] > 0
    bags = {p.name for p in BAG.parent.iterdir() if (p / "metadata.yaml").is_file()}
    assert {row["bag"] for row in last["per_bag"]} == bags
    assert all(row["x_realtime_no_camera"] > 0 and row["decode_sensor_x_realtime"] > 0
               for row in last["per_bag"])
