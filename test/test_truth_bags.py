"""The truth model through the existing bag path (gait ``contact_truth`` + effect
``contact_pressure`` -> ft / psecr / sensor_noise / camera -> sim.bagout), and
``shoe-floor bench detection`` on a tiny population."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.bench import detection
from shoe_floor_ros.sim import cli
from shoe_floor_ros.sim.pipeline import run_scene
from shoe_floor_ros.sim.scene import SceneError, load_scene, parse_scene

SCENE = {"name": "truth_test", "feet": ["left"], "steps": 1,
         "gait": {"kind": "contact_truth"},
         "floor": {"contaminant": "soap", "mu_static": 0.15, "mu_dynamic": 0.09},
         "sensors": {"ft": {}, "psecr": {}}, "effects": ["contact_pressure", "sensor_noise"]}


def test_truth_scene_feeds_every_sensor_and_the_ft_sensors_sum_to_the_truth(tmp_path) -> None:
    res = run_scene(parse_scene(SCENE))
    p = res.products["left"]
    kin, ft, ps = p["kinematics"], p["ft"], p["psecr"]
    assert kin.global_slip.any()                         # soap: the heel slips by itself
    loaded = kin.grf_n[:, 2] > 200.0
    # the two sensors (each in its frame, summed in the shoe frame) carry the truth's force
    np.testing.assert_allclose(ft.total[loaded, :3], kin.grf_n[loaded], atol=8.0)
    assert np.all(ps.force_n >= 0) and ps.force_n[loaded].sum(axis=1).max() > 50.0
    out = tmp_path / "bag"
    cli.simulate_to_bag(str(_scene_file(tmp_path)), out)
    with BagReader(out) as r:
        for t in ("/left/ft/forefoot/wrench", "/left/ft/hindfoot/wrench", "/left/ft/total_wrench",
                  "/left/psecr/readings", "/left/truth/slip", "/left/truth/pressure"):
            assert t in r.topics, t
        slips = [r.decode(m).global_slip for m in r.messages() if m.topic == "/left/truth/slip"]
    assert any(slips)


def _scene_file(tmp_path: Path) -> Path:
    import yaml
    f = tmp_path / "truth_test.yaml"
    f.write_text(yaml.safe_dump(SCENE))
    return f


def test_committed_truth_scene_parses_and_contact_truth_rejects_a_scripted_stance() -> None:
    sc = load_scene("truth_soap")
    assert sc.gait.kind == "contact_truth" and sc.effect("camera") is not None
    bad = dict(SCENE, gait={"kind": "contact_truth", "stance_s": 0.6})
    with pytest.raises((SceneError, ValueError), match="stance"):
        run_scene(parse_scene(bad))
    with pytest.raises((SceneError, ValueError), match="contact_truth"):
        run_scene(parse_scene(dict(SCENE, gait={"kind": "normal"})))


def test_bench_detection_tiny_population(tmp_path, capsys) -> None:
    png = tmp_path / "d.png"
    assert detection.main(["--trials", "4", "--stances", "2", "--small-grid", "--no-model",
                           "--plot", str(png)]) == 0
    last = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    for k in ("recall_onset", "false_onsets_per_100_stances", "onset_delay_ms_p95",
              "termination_delay_ms_p95", "partial_lead_ms_p50"):
        assert k in last
    assert last["split"] == "test" and png.stat().st_size > 1000


def test_truth_soap_bag_analysed_gives_its_slips_to_the_fused_emitter(tmp_path) -> None:
    """The committed truth scene (config/scenes/truth_soap.yaml, slips emerging from the brush
    contact, not scripted) simulated to a bag and analysed at the soap COF: ``alerts.csv`` holds
    the fused detector's alerts as their own source and ``alert_scores.csv`` scores it as its own
    emitter: every true slip episode detected, no false onset."""
    import csv
    import subprocess
    import sys

    bag, out = tmp_path / "truth_soap", tmp_path / "an"
    cli.simulate_to_bag("truth_soap", bag)
    r = subprocess.run([sys.executable, "-m", "shoe_floor_ros.cli.main", "analyze", str(bag),
                        "--out", str(out), "--feet", "left", "--floor", "soap",
                        "--stages", "rcof", "slip", "report", "--no-progress"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    with (out / "alerts.csv").open() as fh:
        assert "fused" in {a["source"] for a in csv.DictReader(fh) if a["type"] == "onset"}
    with (out / "alert_scores.csv").open() as fh:
        fused = next(s for s in csv.DictReader(fh) if s["emitter"] == "fused")
    assert int(fused["true_episodes"]) >= 1
    assert fused["detected"] == fused["true_episodes"] and fused["false_onsets"] == "0", fused
