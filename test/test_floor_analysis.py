"""The floor travels with the recording: ``analyze`` uses the bag's floor unless
``--floor`` overrides it and says which; a missed true slip leads the report and alert_scores.csv;
alerts.csv holds every emitter's alerts (also without a pressure field); the report's tables give
times since the first sample."""

from __future__ import annotations

import csv
import re
import subprocess
import sys
from pathlib import Path

import pytest

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.bag.typestore import typestore
from shoe_floor_ros.bag.writer import BagError, BagWriter
from shoe_floor_ros.core.friction.floors import FloorCondition, source_text
from shoe_floor_ros.msgconv.floor import build_floor_condition, rosbags_floor_types
from shoe_floor_ros.offline.floor import bag_floor, resolve
from shoe_floor_ros.offline.stages.alerts import ALERT_COLUMNS
from shoe_floor_ros.offline.stages.report import ReportStage
from shoe_floor_ros.resources import gait_data_dir

ROOT = Path(__file__).resolve().parents[1]
BAG = ROOT / "bags" / "delayed_slip_soap"
MOT = gait_data_dir() / "raw" / "opensim_subject01_walk1_grf.mot"


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "shoe_floor_ros.cli.main", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=240)


def _csv(path: Path) -> list[dict]:
    with path.open() as fh:
        return list(csv.DictReader(fh))


def test_analyze_uses_the_bags_floor_and_says_so(tmp_path: Path) -> None:
    with BagReader(BAG) as r:
        assert r.custom_data["floor_name"] == "soap"
    out = tmp_path / "r"
    res = _cli("analyze", str(BAG), "--out", str(out), "--feet", "left", "--no-progress")
    assert res.returncode == 0, res.stderr
    assert "floor: soap (mu_s 0.1, mu_k 0.1) from the bag's metadata" in res.stdout
    html = (out / "report.html").read_text()
    assert "The detector used floor soap (mu_s 0.1, mu_k 0.1) from the bag&#x27;s metadata" in html
    scores = _csv(out / "alert_scores.csv")
    assert next(iter(scores[0])) == "verdict"
    assert all(s["verdict"] == "detected all 1 true slip(s)" for s in scores)
    alerts = _csv(out / "alerts.csv")
    assert list(alerts[0]) == list(ALERT_COLUMNS)
    assert {a["emitter"] for a in alerts if a["type"] == "onset"} == {"slip_predictor", "fused",
                                                                      "rcof_monitor"}
    assert {a["available_cof"] for a in alerts} == {"0.1"}          # one COF: the detector's
    # report tables: seconds since the first sample, never epoch stamps
    assert "1.7e+09" not in html and "since the recording&#x27;s first sample" in html
    cells = re.findall(r"<td>([-0-9.e+]+)</td>", html)
    assert cells and max(abs(float(c)) for c in cells) < 1e6


def test_floor_option_overrides_and_a_missed_slip_comes_first(tmp_path: Path) -> None:
    out = tmp_path / "dry"
    res = _cli("analyze", str(BAG), "--out", str(out), "--feet", "left", "--floor", "dry",
               "--no-progress")
    assert res.returncode == 0, res.stderr
    assert "from --floor (overrides the bag's soap (mu_s 0.1, mu_k 0.1))" in res.stdout
    scores = _csv(out / "alert_scores.csv")
    assert scores[0]["verdict"] == "MISSED 1 of 1 true slip(s)" and scores[0]["missed"] == "1"
    html = (out / "report.html").read_text()
    first = html.index("<h2>")
    assert html.index("MISSED 1 of 1 true slip(s)", first) < html.index("Floor condition")
    assert html.index("Floor condition") < html.index("<h2>left foot")
    bad = _cli("analyze", str(BAG), "--feet", "left", "--floor", "ice", "--no-progress")
    assert bad.returncode == 2 and "not a known floor" in bad.stderr


def test_rcof_plot_draws_the_detectors_cof() -> None:
    # the simulator's truth holds soap's static COF 0.55; the detector and its plot use 0.1
    params = {"/shoe_floor_analyze": {}, **FloorCondition("soap", 0.1, 0.1).overrides(["left"])}
    st = ReportStage(["left"], params)
    assert st.cof["left"] == (0.1, 0.1, 0.1)
    assert st._cof_label(*st.cof["left"]) == "detector's available COF 0.1"
    dry = ReportStage(["left"], FloorCondition("dry", 1.05, 0.75).overrides(["left"]))
    assert "mu_k 0.75" in dry._cof_label(*dry.cof["left"])


@pytest.mark.skipif(not MOT.is_file(), reason="shared gait data not present")
def test_force_plate_trial_alerts_csv_holds_the_rcof_monitors_alerts(tmp_path: Path) -> None:
    bag, out = tmp_path / "imp", tmp_path / "r"
    assert _cli("import", str(MOT), "-o", str(bag)).returncode == 0
    res = _cli("analyze", str(bag), "--out", str(out), "--floor", "soap", "--no-progress")
    assert res.returncode == 0, res.stderr
    assert "it has none" in res.stdout                        # an imported trial carries no floor
    alerts = _csv(out / "alerts.csv")
    rcof = [a for a in alerts if a["emitter"] == "rcof_monitor"]     # the slip model needs a
    assert len(rcof) >= 5 and {a["source"] for a in rcof} == {"rcof"}  # pressure field: no rows
    assert {a["emitter"] for a in alerts} <= {"rcof_monitor", "fused"}
    counts = _summary(res.stdout)["rcof"]
    assert len(rcof) == sum(counts[f]["alerts"] for f in ("left", "right"))
    html = (out / "report.html").read_text()
    header = re.search(r"alerts \(alerts.csv, every emitter\).*?<tr>(.*?)</tr>", html, re.S)
    assert header is not None
    assert re.findall(r"<th>(.*?)</th>", header.group(1)) == list(ALERT_COLUMNS)


def _summary(stdout: str) -> dict:
    import json

    return json.loads(stdout.strip().splitlines()[-1])


def _floor_bag(path: Path, conditions: list[tuple[int, FloorCondition]],
               custom: dict[str, str] | None = None) -> None:
    types = rosbags_floor_types()
    with BagWriter(path, custom_data=custom) as w:
        for ns, fc in conditions:
            w.write("/floor/condition", "shoe_floor_msgs/msg/FloorCondition", ns,
                    build_floor_condition(types, fc, ns))


def test_bag_floor_from_the_topic_prefers_the_slip_model_and_lists_changes(tmp_path: Path) -> None:
    rm = FloorCondition("custom", 0.88, 0.88, source_text("/left/rcof_monitor", "rcof_monitor", "x"))
    sp = FloorCondition("dry", 1.05, 0.75, source_text("/left/slip_predictor", "slip_predictor", "x"))
    soap = FloorCondition("soap", 0.1, 0.1, source_text("/left/slip_predictor", "slip_predictor", "set"))
    bag = tmp_path / "b"
    _floor_bag(bag, [(1_000, rm), (2_000, sp), (5_000_000_000, soap)])
    fc, where, changes = bag_floor(bag)
    assert fc == sp and "/floor/condition topic" in where
    assert changes == [(5_000_000_000, soap)]
    af = resolve(None, bag, {}, "graph.yaml", ["left"])
    assert af.floor == sp and af.as_params()["floor_changes"][0].startswith("5.000000 soap")
    assert typestore()  # the bag's custom type resolves
    bad = tmp_path / "bad"
    _floor_bag(bad, [], {"floor_name": "soap", "floor_mu_static": "slippery",
                         "floor_mu_kinetic": "0.1"})
    with pytest.raises(BagError, match="custom_data: floor condition"):
        bag_floor(bad)
    none = tmp_path / "none"
    _floor_bag(none, [], {"trial": "t1"})
    af = resolve(None, none, {"/left/slip_predictor": {"mu_static": 0.4, "mu_dynamic": 0.3}},
                 "p.yaml", ["left"])
    assert af.floor.mu_static == 0.4 and "params file p.yaml" in af.origin
