"""The floor changed in the middle of a live stream: a committed two-stance bag
is replayed into real slip_predictor and rcof_monitor processes while ``shoe-floor record`` runs;
after the first stance ``shoe-floor floor set`` (the ROS 2 parameter services) lowers the COF.
The RCOF alerts follow the new COF from the next stance (exactly the alerts the core gives with
the COF switched between the stances), the step summaries carry the COF of their stance, and
the recording holds the floor at its start (custom_data) and the change (``/floor/condition``).
``shoe-floor analyze`` of that recording applies each recorded change from its stamp on, to the
stage of the node that made it: the offline steps and RCOF alerts follow the new COF from the
same stance, and the report names each segment's floor."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.bag.writer import BagWriter
from shoe_floor_ros.cli.main import main as cli
from shoe_floor_ros.config import config_from_dict, load_params_file, node_params
from shoe_floor_ros.core.rcof.monitor import RcofMonitor, RcofMonitorConfig
from shoe_floor_ros.core.timebase import stamp_to_ns

ROOT = Path(__file__).resolve().parents[1]
BAG = ROOT / "bags" / "normal_dry_hard"          # two stances, peak RCOF 0.32 and 0.28
CONFIG = ROOT / "config" / "graph.yaml"          # RCOF monitor ACOF 0.88, slip predictor dry
NEW = (0.2, 0.15)              # the second stance's RCOF passes 0.2 twice (weight acceptance, push-off)
TOPICS = ["/floor/condition", "/left/rcof/alerts", "/left/gait/steps", "/left/rcof/state",
          "/left/ft/total_wrench"]


def _wrenches() -> list[tuple[int, float, float, float]]:
    with BagReader(BAG) as r:
        out = []
        for m in r.messages(["/left/ft/total_wrench"]):
            w = r.decode(m)
            f = w.wrench.force
            out.append((stamp_to_ns(w.header.stamp), f.x, f.y, f.z))
    return out


def _expected_alerts(switch_after_ns: int) -> list[int]:
    """Trigger stamps of the core's RCOF alerts with the COF lowered after ``switch_after_ns``."""
    cfg = config_from_dict(RcofMonitorConfig, node_params(load_params_file(CONFIG),
                                                          "/left/rcof_monitor"))
    mon = RcofMonitor(cfg)
    ws = _wrenches()
    out, switched = [], False
    for ns, fx, fy, fz in ws:
        if not switched and ns > switch_after_ns:
            cfg.available_cof = NEW[0]
            mon.reconfigure()
            switched = True
        if mon.update(ns, fx, fy, fz).alert is not None:
            out.append(ns)
    return out


def _split_in_swing(out_dir: Path) -> tuple[Path, Path]:
    """The bag's total wrench cut in two at the middle of the swing between its stances, so the
    floor is set while nothing streams (no race between the CLI's start-up and the next stance)."""
    ws = _wrenches()
    fz_off = [ns for ns, _, _, fz in ws if fz < 20.0]
    loaded = [ns for ns, _, _, fz in ws if fz >= 20.0]
    first_off = min(ns for ns in fz_off if ns > loaded[0])
    next_on = min(ns for ns in loaded if ns > first_off)
    cut_ns = (first_off + next_on) // 2
    parts = (out_dir / "part0", out_dir / "part1")
    with BagReader(BAG) as r, BagWriter(parts[0]) as w0, BagWriter(parts[1]) as w1:
        for m in r.messages(["/left/ft/total_wrench"]):
            w = w0 if m.log_time_ns < cut_ns else w1
            w.add_topic(m.topic, m.msgtype)
            w.write_raw(m.topic, m.log_time_ns, m.rawdata)
    return parts


@pytest.mark.skipif(not BAG.exists(), reason="committed bag missing")
def test_floor_set_mid_stream_applies_from_the_next_stance_and_is_recorded(
        tmp_path: Path, spawn, shoe_floor, capsys) -> None:
    out = tmp_path / "rec"
    nodes = {n: spawn(*shoe_floor[:2], f"shoe_floor_ros.nodes.{n}", "--ros-args",
                      "-r", f"__node:={n}", "-r", "__ns:=/left", "--params-file", str(CONFIG))
             for n in ("rcof_monitor", "slip_predictor")}
    for p in nodes.values():
        p.wait_for("ready", timeout_s=60)
    rm = nodes["rcof_monitor"]
    rec = spawn(*shoe_floor, "record", str(out), "--topics", *TOPICS)
    for t in TOPICS[:-1]:            # the recorder subscribes to the wrench once replay offers it
        rec.wait_for(f"subscribed {t}", timeout_s=60)
    rm.wait_for("/left/gait/steps matched 1 subscriber", timeout_s=60)
    rec.wait_for("[record] floor dry (mu_s 1.05, mu_k 0.75)", timeout_s=30)   # latched, ranked
    part0, part1 = _split_in_swing(tmp_path)
    replay = [*shoe_floor, "replay", "--rate", "0.5", "--expect", "/left/ft/total_wrench=3",  # + record
              "--wait-timeout", "60"]
    player = spawn(*replay, str(part0))                          # stance 0 and half the swing
    rm.wait_for("left step 0 ", timeout_s=120)                # first toe-off: the foot swings
    assert player.wait(120) == 0, player.output
    cmd = spawn(*shoe_floor, "floor", "set", f"{NEW[0]},{NEW[1]}", "--expect", "2", "--wait", "30")
    assert cmd.wait(60) == 0, cmd.output
    assert "setting floor custom (mu_s 0.2, mu_k 0.15) on 2 node(s)" in cmd.output
    rm.wait_for("set available_cof 0.88 -> 0.2")
    nodes["slip_predictor"].wait_for("set mu_static 1.05 -> 0.2, mu_dynamic 0.75 -> 0.15")
    player = spawn(*replay, str(part1))                          # the rest of the swing, stance 1
    assert player.wait(120) == 0, player.output
    rm.wait_for("left step 1 ", timeout_s=60)
    rec.stop()

    with BagReader(out) as r:
        assert r.custom_data["floor_name"] == "dry"            # the floor the recording began with
        assert (r.custom_data["floor_mu_static"], r.custom_data["floor_mu_kinetic"]) == ("1.05", "0.75")
        got = {t: [(m.log_time_ns, r.decode(m)) for m in r.messages([t])] for t in TOPICS}
    floors = got["/floor/condition"]
    start = [(m.source, m.mu_static) for _, m in floors if "start-up parameters" in m.source]
    assert sorted(start) == [("/left/rcof_monitor: start-up parameters (rcof_monitor)", 0.88),
                             ("/left/slip_predictor: start-up parameters (slip_predictor)", 1.05)]
    changes = [(t, m) for t, m in floors if "parameter set" in m.source]
    assert sorted(m.source.split(":")[0] for _, m in changes) == ["/left/rcof_monitor",
                                                               "/left/slip_predictor"]
    assert all((m.name, m.mu_static) == ("custom", NEW[0]) for _, m in changes)
    assert {m.mu_kinetic for _, m in changes} == {NEW[0], NEW[1]}   # the RCOF monitor holds one COF
    # the change took effect in the swing: after the last sample of stance 0, before stance 1
    t_change = min(t for t, m in changes if m.source.startswith("/left/rcof_monitor"))
    steps = [m for _, m in got["/left/gait/steps"]]
    assert [s.step_index for s in steps] == [0, 1]
    hs1 = stamp_to_ns(steps[1].heel_strike)
    states = got["/left/rcof/state"]
    before = [stamp_to_ns(m.header.stamp) for t, m in states if t < t_change]
    after = [stamp_to_ns(m.header.stamp) for t, m in states if t > t_change]
    assert before and after and stamp_to_ns(steps[0].toe_off) <= max(before) < hs1
    # step summaries carry the COF of their stance; alerts only in stance 1, at the new COF
    assert [s.available_cof for s in steps] == [0.88, NEW[0]]
    alerts = [m for _, m in got["/left/rcof/alerts"]]
    assert alerts and all(a.available_cof == NEW[0] and a.rcof >= NEW[0] for a in alerts)
    trig = [stamp_to_ns(a.trigger_stamp) for a in alerts]
    assert all(hs1 <= t <= stamp_to_ns(steps[1].toe_off) for t in trig)
    assert len(trig) == 2 and trig == _expected_alerts(max(before)), rm.output
    assert _expected_alerts(10**20) == []                    # without the change: no alert at all

    # the offline analysis of the recording: the bag's floor (dry, metadata) until the change,
    # then each node's own change from its stamp on
    an = tmp_path / "analysis"
    capsys.readouterr()
    assert cli(["analyze", str(out), "--out", str(an), "--feet", "left", "--no-progress"]) == 0
    printed = capsys.readouterr().out
    assert printed.count("applied from that stamp on") == 2, printed      # the two nodes' changes
    for name in ("steps.csv", "steps_online.csv"):
        with (an / name).open() as fh:
            cofs = [float(r["available_cof"]) for r in csv.DictReader(fh)]
        assert cofs == [1.05, NEW[0]], (name, cofs)          # dry's static COF, then the new one
    with (an / "alerts.csv").open() as fh:
        offline_us = [round(float(r["stamp_s"]) * 1e6) for r in csv.DictReader(fh)
                      if r["emitter"] == "rcof_monitor"]
    assert offline_us == [round(t / 1000) for t in trig]             # the live RCOF alerts, stance 1 only
    report = (an / "report.html").read_text()
    assert "from the start: dry (mu_s 1.05, mu_k 0.75)" in report
    assert "custom (mu_s 0.2, mu_k 0.15) (/left/slip_predictor: parameter set" in report
    assert "custom (mu_s 0.2, mu_k 0.2) (/left/rcof_monitor: parameter set" in report
