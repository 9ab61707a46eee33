"""``shoe-floor analyze BAG --out DIR`` with the slip stage: alerts.csv from a real MCAP bag."""

from __future__ import annotations

import csv
import itertools
import subprocess
import sys
from pathlib import Path

import numpy as np
import yaml
from friction_helpers import T0_NS, write_stance_bag

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.config import load_params_file
from shoe_floor_ros.core.friction.alerts import SOURCE_FUSED
from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.offline.pipeline import Pipeline
from shoe_floor_ros.offline.stages.slip import build
from shoe_floor_ros.report import scoring
from shoe_floor_ros.resources import bags_dir, config_file

DEFAULT_CONFIG = config_file("graph.yaml")
SOAP = {"/left/slip_predictor": {"mu_static": 0.1, "mu_dynamic": 0.1}}


def _rows(path: Path) -> list[dict]:
    with path.open() as fh:
        return list(csv.DictReader(fh))


def test_analyze_writes_alerts_csv(tmp_path: Path) -> None:
    bag = tmp_path / "soap"
    write_stance_bag(bag, "delayed_slip")
    cfg = tmp_path / "params.yaml"
    graph = yaml.safe_load(DEFAULT_CONFIG.read_text())
    graph["/left/slip_predictor"] = {"ros__parameters": {"mu_static": 0.1, "mu_dynamic": 0.1}}
    cfg.write_text(yaml.safe_dump(graph, sort_keys=False))
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "shoe_floor_ros.cli.main", "analyze", str(bag),
                        "--out", str(out), "--config", str(cfg), "--stages", "slip",
                        "--feet", "left", "--no-progress"], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    rows = _rows(out / "alerts.csv")
    assert {"stamp_s", "type", "source", "foot"} <= set(rows[0])
    types = [x["type"] for x in rows]
    assert types.index("partial_slip") < types.index("onset") < types.index("termination")
    onset = rows[types.index("onset")]
    assert onset["foot"] == "left" and onset["source"] == "model"
    assert 0.055 <= float(onset["stamp_s"]) - T0_NS / 1e9 <= 0.085
    frames = _rows(out / "friction_left.csv")
    assert len(frames) > 50 and all(f["converged"] == "1" for f in frames)


def test_slip_stage_counts_bad_frames_and_emits_messages(tmp_path: Path) -> None:
    bag = tmp_path / "nan"
    samples = write_stance_bag(bag, "normal", nan_at=20)
    params = {**load_params_file(DEFAULT_CONFIG), **SOAP}
    stages = build(params, ["left"])
    got: dict[str, list] = {}

    class Sink:
        name = "sink"
        inputs = ("/left/friction/field", "/left/slip/alerts")
        outputs = ()

        def bind(self, bus): pass
        def on_message(self, env): got.setdefault(env.topic, []).append(env.payload)
        def finish(self, out_dir): return {}

    pipe = Pipeline([*stages, Sink()])
    pipe.run_bag(bag, progress=False)
    summary = pipe.finish(tmp_path / "o")
    assert summary["slip_left"]["bad_input"] == 1
    fields = got["/left/friction/field"]
    assert len(fields) >= len(samples) - 3
    assert any(not f.valid for f in fields)                # the NaN frame: invalid, zeros
    for f in fields:
        for a in (f.friction_x_n, f.deflection_x_m):
            assert np.all(np.isfinite(a))
    with BagReader(bag) as rd:
        assert "/left/pressure/field" in rd.topics


def _analyze(bag: Path, params: dict) -> tuple[list, list]:
    from shoe_floor_ros.offline.stages import build_stages

    stages = build_stages(params, ["left"], ["pressure", "slip"])
    pipe = Pipeline(stages)
    pipe.run_bag(bag, progress=False)
    pipe.finish(None)
    # the predictor's decision (the fused detector's alerts on the same topic are its own emitter)
    alerts = [a for st in stages if st.name.startswith("slip_") and hasattr(st, "alerts")
              for a in st.alerts if a.source != SOURCE_FUSED]
    with BagReader(bag) as rd:
        truth = [rd.decode(m) for m in rd.messages(["/left/truth/slip"])]
    return alerts, truth


def test_consistency_simulated_bags_against_their_scripted_truth() -> None:
    """The simulator's committed bags through pressure + slip stages (the simulator's scenes)."""
    root = bags_dir()
    dry = load_params_file(DEFAULT_CONFIG)
    alerts, truth = _analyze(root / "normal_dry_hard", dry)
    assert not any(t.global_slip for t in truth)
    assert [a for a in alerts if a.type != "partial_slip"] == []
    soap = {**dry, **SOAP}
    alerts, truth = _analyze(root / "delayed_slip_soap", soap)
    t_end = next(stamp_to_ns(b.header.stamp) for a, b in itertools.pairwise(truth)
                 if a.global_slip and not b.global_slip)
    terms = [a for a in alerts if a.type == "termination"]
    assert len(terms) == 1 and abs(terms[0].stamp_ns - t_end) <= 30_000_000
    # the onset lands on the true one (the simulator keeps the demand inside the cone before it),
    # and nothing else is called a slip: no onset at toe-off
    t_start = next(stamp_to_ns(b.header.stamp) for a, b in itertools.pairwise(truth)
                   if b.global_slip and not a.global_slip)
    onsets = [a for a in alerts if a.type == "onset"]
    assert len(onsets) == 1 and abs(onsets[0].stamp_ns - t_start) <= 20_000_000
    # slip-and-stop: two stances, each slip found within 20 ms and no false onset
    alerts, truth = _analyze(root / "slip_and_stop_soap", soap)
    t = np.array([stamp_to_ns(m.header.stamp) for m in truth]) / 1e9
    eps = scoring.episodes(t, np.array([m.global_slip for m in truth]))
    rows = [{"type": a.type, "stamp_s": a.stamp_ns / 1e9} for a in alerts]
    sc = scoring.scores("left", eps, rows)[0]
    assert sc["true_episodes"] == 2 and sc["detected"] == 2 and sc["false_onsets"] == 0
    assert sc["onset_delay_ms_max"] <= 20.0
    # MOS heel slip: Coulomb sliding at exactly COF_A = mu (demand = capacity up to rounding)
    alerts, truth = _analyze(root / "heel_slip", soap)
    t = np.array([stamp_to_ns(m.header.stamp) for m in truth]) / 1e9
    eps = scoring.episodes(t, np.array([m.global_slip for m in truth]))
    sc = scoring.scores("left", eps, [{"type": a.type, "stamp_s": a.stamp_ns / 1e9} for a in alerts])[0]
    assert sc["detected"] == 1 and sc["false_onsets"] == 0 and sc["onset_delay_ms_max"] <= 20.0
    assert sc["termination_delay_ms_median"] <= 30.0
