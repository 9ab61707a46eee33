"""Real walking as negatives: the third-party trials in shared/data/gait (no
slips: clean lab floors) analysed at the dry COF give zero onsets, and the RCOF monitor's alerts
fire exactly where the measured RCOF exceeds a configured COF (a sweep of that COF)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from shoe_floor_ros.cli.main import main as cli
from shoe_floor_ros.core.friction.floors import FLOORS
from shoe_floor_ros.core.friction.fused import FusedConfig, FusedSlipDetector
from shoe_floor_ros.core.rcof.monitor import RcofMonitor, RcofMonitorConfig
from shoe_floor_ros.gaitdata import importer
from shoe_floor_ros.resources import gait_data_dir

DATA = gait_data_dir()
pytestmark = pytest.mark.skipif(not DATA.is_dir(), reason="shared gait data not present")
TRIALS = sorted(p.name for p in (DATA / "raw").glob("*") if p.suffix in (".c3d", ".mot")) \
    if DATA.is_dir() else []
GATE_N = 50.0


def _feet(name: str) -> dict[str, np.ndarray]:
    try:
        rec = importer.load(DATA / "raw" / name)
    except importer.GaitImportError:
        pytest.skip(f"{name}: needs --plate-feet (covered by test_rcof_realdata)")
    return {foot: np.column_stack([rec.t_s, f]) for foot, f in rec.feet.items()}


def test_dry_floor_analysis_of_every_trial_gives_no_onset(tmp_path, capsys) -> None:
    assert TRIALS
    for name in TRIALS:
        bag, out = tmp_path / f"bag_{name}", tmp_path / f"out_{name}"
        if cli(["import", str(DATA / "raw" / name), "-o", str(bag)]) != 0:
            continue                                      # plate attribution needed
        capsys.readouterr()
        assert cli(["analyze", str(bag), "--out", str(out), "--no-progress",
                    "--stages", "rcof", "--floor", "dry"]) == 0
        summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
        feet = {f: c for f, c in summary["rcof"].items() if isinstance(c, dict)}
        assert feet and all("alerts" in c for c in feet.values()), summary["rcof"]
        for foot, counts in feet.items():
            assert counts["alerts"] == 0, (name, foot)
        onsets = {k: v for k, v in summary.get("alerts", {}).items() if "onset" in k}
        assert not any(onsets.values()), (name, onsets)


@pytest.mark.parametrize("name", TRIALS)
def test_fused_detector_at_the_dry_cof_gives_no_onset(name: str) -> None:
    dry = FLOORS["dry"]
    for foot, d in _feet(name).items():
        det = FusedSlipDetector(foot, FusedConfig(mu_static=dry["mu_static"],
                                                  mu_kinetic=dry["mu_dynamic"]))
        step = max(1, round(0.01 / float(np.median(np.diff(d[:, 0])))))   # to 100 Hz
        alerts = []
        for t, fx, fy, fz in d[::step]:
            alerts += det.update(round(t * 1e9), fx, fy, fz)
        assert not [a for a in alerts if a.type == "onset"], (name, foot)


def _contacts(fz: np.ndarray) -> list[tuple[int, int]]:
    runs, i, n = [], 0, fz.size
    while i < n:
        if fz[i] > 20.0:
            j = i
            while j + 1 < n and fz[j + 1] > 20.0:
                j += 1
            runs.append((i, j))
            i = j + 1
        else:
            i += 1
    return runs


@pytest.mark.parametrize("name", TRIALS)
def test_rcof_alerts_fire_exactly_where_the_rcof_exceeds_the_configured_cof(name: str) -> None:
    """Sweep of the configured COF. Independently of the monitor: a contact "exceeds" when some
    sample with F_z >= 50 N, before the foot unloads (F_z >= 0.3 x the contact's peak so far),
    has |F_t| / F_z >= COF. Every exceeding contact has an alert, no other contact has one, and
    every alert's RCOF is >= the COF."""
    checked = 0
    seen: set[bool] = set()
    for foot, d in _feet(name).items():
        t, fx, fy, fz = d.T
        r = np.hypot(fx, fy) / np.where(fz > 0, fz, 1.0)
        for cof in (0.15, 0.3, 0.5, 0.8):
            mon = RcofMonitor(RcofMonitorConfig(available_cof=cof))
            alert_t = []
            for k in range(t.size):
                o = mon.update(round(t[k] * 1e9), float(fx[k]), float(fy[k]), float(fz[k]))
                if o.alert is not None:
                    assert o.alert.rcof >= cof and math.isfinite(o.alert.rcof)
                    alert_t.append(float(t[k]))
            for a, b in _contacts(fz):
                peak = np.maximum.accumulate(fz[a:b + 1])
                ok = (fz[a:b + 1] >= GATE_N) & (fz[a:b + 1] >= 0.3 * peak)
                exceeds = bool(np.any(ok & (r[a:b + 1] >= cof)))
                fired = any(t[a] <= x <= t[b] for x in alert_t)
                if (b - a) * float(np.median(np.diff(t))) < 0.1:
                    continue                              # not a stance
                assert fired == exceeds, (name, foot, cof, t[a], float(r[a:b + 1][ok].max()))
                checked += 1
                seen.add(exceeds)
    assert checked > 0 and seen == {True, False}       # the sweep crosses the trial's RCOF
