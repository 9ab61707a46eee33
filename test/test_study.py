"""``shoe-floor study``: real Dask clusters on loopback (2 worker processes) over committed bags and
the real gait trials (shared/data/gait), a corrupt input, resuming, and a worker killed with
SIGKILL while it runs a trial."""

from __future__ import annotations

import csv
import json
import os
import signal
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.bag.writer import BagWriter
from shoe_floor_ros.cli.main import main as cli
from shoe_floor_ros.config import load_params_file
from shoe_floor_ros.resources import gait_data_dir
from shoe_floor_ros.study.inputs import config_hash, discover, input_hash
from shoe_floor_ros.study.manifest import Manifest

ROOT = Path(__file__).resolve().parents[1]
BAGS = ROOT / "bags"
GAIT = gait_data_dir()
needs_gait = pytest.mark.skipif(not GAIT.is_dir(), reason="shared gait data not present")


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def _bag_with(tmp: Path, src: str, name: str, custom: dict[str, str]) -> Path:
    """A copy of a committed bag, every message, with ``custom`` as its metadata custom_data."""
    dst = tmp / name
    with BagReader(BAGS / src) as r, BagWriter(dst, custom_data=custom) as w:
        for topic, msgtype in r.topics.items():
            w.add_topic(topic, msgtype)
        for m in r.messages():
            w.write_raw(m.topic, m.log_time_ns, m.rawdata)
    return dst


def test_discover_ids_kinds_and_errors(tmp_path: Path) -> None:
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    for d in ("a", "b"):
        (tmp_path / d / "walk.csv").write_text("x")
    (tmp_path / "a" / "notes.txt").write_text("ignored")
    bag = _bag_with(tmp_path / "a", "heel_slip", "bag1", {})
    trials = discover([tmp_path, next(bag.glob("*.mcap"))])
    assert sorted(t.trial_id for t in trials) == ["a__walk.csv", "b__walk.csv", "bag1"]
    assert {t.kind for t in trials} == {"csv", "bag"}
    with pytest.raises(ValueError, match="no such file"):
        discover([tmp_path / "missing"])
    with pytest.raises(ValueError, match="not a bag directory nor a lab file"):
        discover([tmp_path / "a" / "notes.txt"])


@needs_gait
def test_study_two_workers_bags_gait_corrupt_and_resume(tmp_path: Path, capsys) -> None:
    inputs = tmp_path / "in"
    inputs.mkdir()
    _bag_with(inputs, "heel_slip", "s01_heel_slip",
              {"subject": "S01", "trial": "t1", "floor_name": "soap_tile", "floor_mu_static": "0.1",
               "floor_mu_kinetic": "0.1"})
    _bag_with(inputs, "worn_sole_dry", "s02_worn_dry",
              {"subject": "S02", "trial": "t1", "floor_name": "soap", "floor_mu_static": "0.1",
               "floor_mu_kinetic": "0.1"})
    corrupt = inputs / "corrupt.c3d"
    corrupt.write_bytes(b"\x02\x50" + os.urandom(4000))
    out = tmp_path / "study"
    args = ["study", str(inputs), str(GAIT / "csv" / "opensim_subject01_walk1.csv"),
            str(GAIT / "raw" / "btk_c3dorg_sample01_Eb015pr.c3d"), "--out", str(out),
            "--workers", "2", "--no-progress"]
    assert cli(args) == 1                   # one trial failed: said so in the exit code
    text = capsys.readouterr().out
    summary = json.loads(text.strip().splitlines()[-1])
    assert summary["workers"] == 2
    assert (summary["trials"], summary["ok"], summary["failed"], summary["skipped"]) == (5, 4, 1, 0)
    assert "FAILED corrupt.c3d" in text

    trials = {r["trial_id"]: r for r in _rows(out / "trials.csv")}
    assert set(trials) == {"s01_heel_slip", "s02_worn_dry", "corrupt.c3d",
                           "opensim_subject01_walk1.csv", "btk_c3dorg_sample01_Eb015pr.c3d"}
    bad = trials.pop("corrupt.c3d")
    assert bad["status"] == "failed" and "corrupt.c3d" in bad["error"]
    assert all(r["status"] == "ok" and int(r["full_steps"]) > 0 for r in trials.values()), trials
    # groups: the bag's custom_data, else the file name / unknown
    s01, s02 = trials["s01_heel_slip"], trials["s02_worn_dry"]
    assert (s01["subject"], s01["trial"], s01["floor_name"], s01["floor_mu_static"]) == (
        "S01", "t1", "soap_tile", "0.1")
    assert (s02["subject"], s02["trial"], s02["floor_name"]) == ("S02", "t1", "soap")
    lab = trials["opensim_subject01_walk1.csv"]
    assert (lab["subject"], lab["trial"], lab["floor_name"]) == ("unknown", "opensim_subject01_walk1.csv",
                                                                 "unknown")
    # analysed with the bag's floor (soap COF): the simulated slip is a slip, counted and scored
    assert int(s01["slip_onsets"]) >= 1 and int(s01["rcof_alerts"]) >= 1
    assert int(s01["true_episodes"]) >= 1 and int(s01["detected"]) >= 1

    steps = _rows(out / "steps.csv")
    assert {s["trial_id"] for s in steps} == set(trials)
    assert len(steps) == sum(int(r["steps"]) for r in trials.values())
    for stem in ("trials", "steps", "conditions", "subjects", "alert_scores"):
        assert pq.read_table(out / f"{stem}.parquet").num_rows == len(_rows(out / f"{stem}.csv"))
    assert pq.read_table(out / "steps.parquet").schema.field("peak_rcof_weight_acceptance").type == "double"
    conds = {r["floor_name"]: r for r in _rows(out / "conditions.csv")}
    assert set(conds) == {"soap", "soap_tile", "unknown"} and conds["unknown"]["failed"] == "1"
    assert conds["soap_tile"]["trials"] == "1" and int(conds["soap"]["slip_onsets"]) >= 1
    assert (conds["unknown"]["trials"], conds["unknown"]["slip_onsets"]) == ("3", "0")  # params COF
    html = (out / "report.html").read_text()
    for fig in ("peak_rcof_by_condition.png", "slips_by_condition.png", "alert_scores_by_condition.png"):
        assert fig in html and (out / fig).stat().st_size > 5000
    assert "Failed trials" in html and "corrupt.c3d" in html
    assert (out / "trials" / "s01_heel_slip" / "report.html").is_file()

    # resume: the four done trials are skipped (no cluster needed), a failed one would be retried
    entries = json.loads((out / "manifest.json").read_text())["trials"]
    bad_entry = entries["corrupt.c3d"]
    assert bad_entry["status"] == "failed" and "corrupt.c3d" in bad_entry["error"]
    assert Manifest(out).done("corrupt.c3d", bad_entry["input_hash"], bad_entry["config_hash"]) is None
    corrupt.unlink()
    assert cli(args) == 0
    text = capsys.readouterr().out
    summary = json.loads(text.strip().splitlines()[-1])
    assert (summary["skipped"], summary["analysed"], summary["failed"], summary["workers"]) == (4, 0, 0, 0)
    assert "all done before" in text
    again = {r["trial_id"]: r for r in _rows(out / "trials.csv")}
    assert again["s01_heel_slip"]["cached"] == "True"
    assert again["s01_heel_slip"]["peak_rcof_max"] == trials["s01_heel_slip"]["peak_rcof_max"]
    # what decides a skip: the same input hash and config hash (another floor is another config)
    manifest, trial = Manifest(out), discover([inputs / "s01_heel_slip"])[0]
    params = load_params_file(ROOT / "config" / "graph.yaml")
    same, dry = (config_hash(params, f, ("left", "right")) for f in (None, "dry"))
    assert manifest.done(trial.trial_id, input_hash(trial), same) is not None
    assert manifest.done(trial.trial_id, input_hash(trial), dry) is None
    assert manifest.done(trial.trial_id, "0" * 64, same) is None


def test_worker_killed_mid_run_study_completes(tmp_path: Path, spawn) -> None:
    """An existing cluster (--scheduler), 2 worker processes; SIGKILL the worker that is executing a
    trial: the scheduler reruns it elsewhere (the nanny restarts the dead worker) and every trial
    succeeds."""
    from dask.distributed import Client, LocalCluster

    def executing(dask_worker) -> list[str]:  # runs on the worker
        return [str(ts.key) for ts in dask_worker.state.executing]

    bags = ["heel_slip", "worn_sole_dry"]
    out = tmp_path / "study"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      scheduler_port=0, dashboard_address=None) as cluster, Client(cluster) as client:
        proc = spawn(sys.executable, "-m", "shoe_floor_ros.cli.main", "study",
                     *[str(BAGS / b) for b in bags], "--out", str(out),
                     "--scheduler", cluster.scheduler_address, "--workers", "2", "--no-progress")
        victim, key = None, ""
        deadline = time.monotonic() + 45
        while victim is None and time.monotonic() < deadline and proc.p.poll() is None:
            busy = client.run(executing)
            victim, key = next(((addr, keys[0]) for addr, keys in busy.items() if keys), (None, ""))
        assert victim is not None, "no trial was ever seen executing:\n" + proc.output
        pid = client.run(os.getpid, workers=[victim])[victim]
        os.kill(pid, signal.SIGKILL)
        assert proc.wait(90) == 0, proc.output
        summary = json.loads(proc.lines[-1])
        assert (summary["ok"], summary["failed"]) == (len(bags), 0)
        pids = set(client.run(os.getpid).values())
        assert pid not in pids                          # the worker really died ...
        client.wait_for_workers(2, timeout=30)          # ... and its nanny started a new one
    killed = next(b for b in bags if key.startswith(f"trial-{b}-"))
    entry = json.loads((out / "manifest.json").read_text())["trials"][killed]
    assert entry["status"] == "ok" and not entry["worker"].endswith(f":{pid}")  # it ran again elsewhere
    rows = _rows(out / "trials.csv")
    assert sorted(r["trial_id"] for r in rows) == sorted(bags)
    assert all(r["status"] == "ok" and int(r["full_steps"]) > 0 for r in rows)
