"""Real walking recordings (shared/data/gait, third-party labs): every trial through
``shoe-floor import`` -> ``shoe-floor analyze``; physiologic ranges and agreement with an
independent computation of the README's definitions, written here from the converted CSVs."""

from __future__ import annotations

import csv
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.cli.main import main as cli
from shoe_floor_ros.resources import gait_data_dir
from shoe_floor_ros.sim.truth.runs import merged_runs

DATA = gait_data_dir()
pytestmark = pytest.mark.skipif(not DATA.is_dir(), reason="shared gait data not present")

# trial id -> (raw file, {CSV channel: foot}) -- the foot of each plate as the data README states it
TRIALS: dict[str, tuple[str, dict[str, str]]] = {
    "opensim_subject01_walk1": ("opensim_subject01_walk1_grf.mot", {"R": "right", "L": "left"}),
    "opensim_rajagopal_walk": ("opensim_rajagopal_grf_walk.mot", {"R": "right", "L": "left"}),
    "c3dorg_sample01_Eb015pr": ("btk_c3dorg_sample01_Eb015pr.c3d", {"FP1": "right", "FP2": "right"}),
    "c3dorg_sample09_PlugInC3D": ("btk_c3dorg_sample09_PlugInC3D.c3d", {"FP1": "right", "FP2": "left"}),
    "c3dorg_sample10_type-2a": ("btk_c3dorg_sample10_type-2a.c3d", {"FP1": "left", "FP2": "right"}),
    "btk_PiG_Motion3_FF": ("btk_PiG_Motion3_FF.c3d", {"FP1": "left", "FP2": "right", "FP3": "left"}),
    "btk_PiG_Motion-FlatFoot-Full": ("btk_PiG_Motion-FlatFoot-Full.c3d", {"FP1": "right", "FP2": "left"}),
    "btk_others_Gait": ("btk_others_Gait.c3d", {"FP1": "left", "FP2": "right"}),
    "btk_others_FunctionalWalk": ("btk_others_FunctionalWalk.c3d", {"FP3": "left", "FP1": "right",
                                                                    "FP2": "left"}),
}


def reference_steps(trial: str) -> list[dict]:
    """README definitions, computed independently of the detector over the CSV of one trial (plain
    loops, the truth side's run finder :func:`merged_runs`):
    contact = run of Fz > 20 N (dips < 20 ms merged, contacts < 0.10 s dropped), HS/TO = 20 N
    crossings (linear interpolation), partial = touches the file start or end,
    RCOF = sqrt(Fx^2 + Fy^2) / Fz, WA peak where Fz > 50 N and t <= HS + 0.3 (TO - HS)."""
    rows = list(csv.DictReader((DATA / "csv" / f"{trial}.csv").open()))
    t = [float(r["t"]) for r in rows]
    out = []
    for ch, foot in TRIALS[trial][1].items():
        fx = [float(r[f"{ch}_Fx"]) for r in rows]
        fy = [float(r[f"{ch}_Fy"]) for r in rows]
        fz = [float(r[f"{ch}_Fz"]) for r in rows]
        n = len(t)
        runs = merged_runs([f > 20.0 for f in fz], lambda end, start: t[start - 1] - t[end + 1] < 0.020)
        def cross(k0: int, k1: int, fz: list[float] = fz) -> float:
            return t[k0] + (20.0 - fz[k0]) / (fz[k1] - fz[k0]) * (t[k1] - t[k0])

        for a, b in runs:
            hs = t[0] if a == 0 else cross(a - 1, a)
            to = t[-1] if b == n - 1 else cross(b, b + 1)
            if to - hs < 0.10:
                continue
            wa = st = 0.0
            for k in range(a, b + 1):
                if fz[k] > 50.0:
                    r = math.sqrt(fx[k] ** 2 + fy[k] ** 2) / fz[k]
                    st = max(st, r)
                    if t[k] <= hs + 0.3 * (to - hs):
                        wa = max(wa, r)
            out.append({"foot": foot, "hs": hs, "to": to, "wa": wa, "stance": st,
                        "partial": a == 0 or b == n - 1, "peak_fz": max(fz[a:b + 1])})
    return out


@pytest.fixture(scope="module")
def analyzed(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[Path, list[dict]]]:
    root = tmp_path_factory.mktemp("gait")
    out = {}
    for trial, (raw, _) in TRIALS.items():
        bag, res = root / f"bag_{trial}", root / trial
        assert cli(["import", str(DATA / "raw" / raw), "-o", str(bag)]) == 0
        assert cli(["analyze", str(bag), "--out", str(res), "--no-progress", "--stages", "rcof"]) == 0
        out[trial] = (bag, list(csv.DictReader((res / "steps.csv").open())))
    return out


@pytest.mark.parametrize("trial", list(TRIALS))
def test_trial_agrees_with_independent_computation(analyzed, trial: str) -> None:
    _, steps = analyzed[trial]
    ref = reference_steps(trial)
    assert len(steps) == len(ref), (steps, ref)
    for r in ref:
        got = [s for s in steps
               if s["foot"] == r["foot"] and abs(float(s["heel_strike_s"]) - r["hs"]) < 0.002]
        assert len(got) == 1, (r, steps)
        s = got[0]
        assert float(s["toe_off_s"]) == pytest.approx(r["to"], abs=0.002)
        assert bool(int(s["partial"])) == r["partial"]
        assert float(s["peak_rcof_stance"]) == pytest.approx(r["stance"], abs=0.005)
        assert float(s["peak_rcof_weight_acceptance"]) == pytest.approx(r["wa"], abs=0.005)
        assert float(s["peak_normal_force_n"]) == pytest.approx(r["peak_fz"], rel=0.01)


@pytest.mark.parametrize("trial", list(TRIALS))
def test_trial_physiologic_ranges(analyzed, trial: str) -> None:
    _, steps = analyzed[trial]
    full = [s for s in steps if s["partial"] == "0"]
    assert full, "every trial has at least one complete stance"
    for s in full:
        dur = float(s["stance_duration_s"])
        assert 0.45 <= dur <= 2.5                       # walking stance (sample01: a very slow walker)
        assert 450.0 <= float(s["peak_normal_force_n"]) <= 1300.0    # about 0.7-1.5 body weight
        assert 0.1 <= float(s["peak_rcof_weight_acceptance"]) <= 0.75
        assert 0.15 <= float(s["peak_rcof_stance"]) <= 0.75
        assert 0.0 <= float(s["peak_rcof_weight_acceptance_time_s"]) <= 0.3 * dur + 1e-9
        assert 0.0 <= float(s["slip_probability"]) < 0.01   # clean floor (ACOF 0.88): no slip
        assert float(s["margin"]) > 0.1


def test_bag_contents_time_base_and_frames(analyzed) -> None:
    bag, _ = analyzed["btk_others_Gait"]
    with BagReader(bag) as r:
        assert r.topics == {"/left/ft/total_wrench": "geometry_msgs/msg/WrenchStamped",
                            "/right/ft/total_wrench": "geometry_msgs/msg/WrenchStamped"}
        msgs = [(m.log_time_ns, r.decode(m)) for m in r.messages(["/right/ft/total_wrench"])]
    assert len(msgs) == 4870                            # 4.87 s of analog data at 1000 Hz
    assert msgs[0][1].header.stamp.sec == 0 and msgs[1][1].header.stamp.nanosec == 1_000_000
    assert all(lt == m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for lt, m in msgs)
    assert msgs[0][1].header.frame_id == "shoe_right"
    fz = np.array([m.wrench.force.z for _, m in msgs])
    fx = np.array([m.wrench.force.x for _, m in msgs])
    k = int(np.argmax(fz))
    assert fz[k] > 700
    # braking (Fx < 0) early in stance, propulsion (Fx > 0) late: x is the walking direction
    on = np.flatnonzero(fz > 50)
    assert fx[on[: len(on) // 5]].mean() < 0 < fx[on[-len(on) // 5:]].mean()


def test_csv_import_matches_raw_import(analyzed, tmp_path: Path) -> None:
    for trial in ("btk_PiG_Motion3_FF", "opensim_subject01_walk1"):
        bag, res = tmp_path / f"bag_{trial}", tmp_path / trial
        assert cli(["import", str(DATA / "csv" / f"{trial}.csv"), "-o", str(bag)]) == 0
        assert cli(["analyze", str(bag), "--out", str(res), "--no-progress", "--stages", "rcof"]) == 0
        got = list(csv.DictReader((res / "steps.csv").open()))
        want = analyzed[trial][1]
        assert [(s["foot"], s["step_index"]) for s in got] == [(s["foot"], s["step_index"]) for s in want]
        for a, b in zip(got, want):
            assert float(a["heel_strike_s"]) == pytest.approx(float(b["heel_strike_s"]), abs=2e-3)
            assert float(a["peak_rcof_stance"]) == pytest.approx(float(b["peak_rcof_stance"]), abs=0.01)


def test_unattributable_plates_give_a_clear_error(tmp_path: Path, capsys) -> None:
    lone = tmp_path / "lone_trial.csv"
    shutil.copy(DATA / "csv" / "btk_others_Gait.csv", lone)       # FP channels, no companion C3D
    assert cli(["import", str(lone), "-o", str(tmp_path / "b")]) == 2
    assert "cannot attribute plates" in capsys.readouterr().err
    assert not (tmp_path / "b").exists()
    assert cli(["import", str(lone), "-o", str(tmp_path / "c"), "--plate-feet", "FP1=left,FP2=right"]) == 0
    assert cli(["import", str(lone), "-o", str(tmp_path / "d"), "--plate-feet", "FP1=middle"]) == 2
    bad = tmp_path / "x.mot"
    bad.write_text("no header here\n1 2 3\n")
    assert cli(["import", str(bad), "-o", str(tmp_path / "e")]) == 2
    assert "endheader" in capsys.readouterr().err


def test_zero_lag_filter_damps_the_heel_strike_transient(analyzed, tmp_path: Path) -> None:
    """sample10 has a sharp heel-strike transient in the raw analog data (README): a 20 Hz zero-lag
    filter lowers its weight-acceptance peak RCOF; the stance peak of a smooth trial barely moves."""
    cfg = tmp_path / "filt.yaml"
    cfg.write_text("/**/rcof_monitor:\n  ros__parameters:\n    offline_cutoff_hz: 20.0\n")
    res = {}
    for trial in ("c3dorg_sample10_type-2a", "opensim_rajagopal_walk"):
        out = tmp_path / trial
        assert cli(["analyze", str(analyzed[trial][0]), "--out", str(out), "--no-progress",
                    "--stages", "rcof", "--config", str(cfg)]) == 0
        res[trial] = list(csv.DictReader((out / "steps.csv").open()))
    raw10 = {s["foot"]: s for s in analyzed["c3dorg_sample10_type-2a"][1]}
    f10 = {s["foot"]: s for s in res["c3dorg_sample10_type-2a"]}
    wa = "peak_rcof_weight_acceptance"
    assert float(f10["left"][wa]) < 0.8 * float(raw10["left"][wa])
    for a, b in zip(res["opensim_rajagopal_walk"], analyzed["opensim_rajagopal_walk"][1]):
        assert float(a["peak_rcof_stance"]) == pytest.approx(float(b["peak_rcof_stance"]), abs=0.02)


def test_per_sample_csv_online_equals_offline(analyzed) -> None:
    """rcof_<foot>.csv: the stream (what the node publishes) and the offline analysis agree sample
    by sample without filtering; exact stance % runs 0..100 inside each stance; never NaN."""
    bag, steps = analyzed["btk_PiG_Motion3_FF"]
    for foot in ("left", "right"):
        path = bag.parent / "btk_PiG_Motion3_FF" / f"rcof_{foot}.csv"
        d = np.genfromtxt(path, delimiter=",", names=True)
        assert len(d) == 2930 and np.all(np.isfinite(d.view((float, len(d.dtype.names)))))
        np.testing.assert_allclose(d["rcof_online"], d["rcof"], atol=1e-6)
        np.testing.assert_array_equal(d["valid_online"], d["valid"])
        assert np.all(d["rcof"][d["valid"] == 0] == 0.0) and np.all(d["fz_n"][d["valid"] == 1] >= 50.0)
        st = d["stance_percent"][d["in_stance"] == 1]
        assert st.min() < 1.0 and st.max() > 99.0
        n_steps = sum(s["foot"] == foot for s in steps)
        assert np.sum(np.diff(d["in_stance"]) == 1) == n_steps
