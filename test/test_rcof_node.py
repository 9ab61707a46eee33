"""rcof_monitor as a real node in its own process: a real lab recording (imported C3D) replayed
from a bag on an isolated DDS domain, the node's steps, events and RCOF alerts recorded by
``shoe-floor record`` and compared with the offline analysis of the same bag."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.cli.main import main as cli
from shoe_floor_ros.core.rcof.monitor import RcofMonitor, RcofMonitorConfig
from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.resources import gait_data_dir

RAW = gait_data_dir() / "raw" / "btk_PiG_Motion3_FF.c3d"
ACOF = 0.3   # low enough that both left stances exceed it: alerts are exercised


@pytest.mark.skipif(not RAW.is_file(), reason="shared gait data not present")
def test_node_replays_a_lab_recording(tmp_path: Path, spawn, shoe_floor) -> None:
    src, out = tmp_path / "imported", tmp_path / "recorded"
    assert cli(["import", str(RAW), "-o", str(src)]) == 0
    with BagReader(src) as r:
        wr = [r.decode(m) for m in r.messages(["/left/ft/total_wrench"])]
    stamps = np.array([stamp_to_ns(m.header.stamp) for m in wr])
    f = np.array([[m.wrench.force.x, m.wrench.force.y, m.wrench.force.z] for m in wr])
    mon = RcofMonitor(RcofMonitorConfig(available_cof=ACOF))
    want_steps, want_events, want_alerts = [], [], []
    for ns, (fx, fy, fz) in zip(stamps, f):
        o = mon.update(int(ns), fx, fy, fz)
        want_events += o.events
        want_steps += [o.step] if o.step else []
        want_alerts += [(ns, o.alert)] if o.alert else []
    assert len(want_steps) == 2 and len(want_events) == 4 and len(want_alerts) >= 2
    total = len(want_steps) + len(want_events) + len(want_alerts)

    node = spawn(*shoe_floor[:2], "shoe_floor_ros.nodes.rcof_monitor", "--ros-args",
                 "-r", "__ns:=/left", "-p", f"available_cof:={ACOF}")
    node.wait_for("ready")
    topics = ["/left/gait/steps", "/left/gait/events", "/left/rcof/alerts"]
    rec = spawn(*shoe_floor, "record", str(out), "--topics", *topics, "--max-messages", str(total))
    for t in topics:
        rec.wait_for(f"subscribed {t}")
        node.wait_for(f"{t} matched 1 subscriber")    # events/steps are volatile: match first
    player = spawn(*shoe_floor, "replay", str(src), "--topics", "/left/ft/total_wrench",
                   "--rate", "0.5", "--wait-subscribers", "1")
    done = node.wait_for("[rcof_monitor] left step", timeout_s=60, count=2)[-1]
    gaps = int(done.rsplit("gaps", 1)[1])
    assert rec.wait(30) == 0, rec.output + node.output
    assert player.wait(30) == 0, player.output

    with BagReader(out) as b:
        got = {t: [b.decode(m) for m in b.messages([t])] for t in topics}
    steps, events, alerts = got["/left/gait/steps"], got["/left/gait/events"], got["/left/rcof/alerts"]
    assert len(steps) == 2 and len(events) == 4 and len(alerts) == len(want_alerts)
    for s, w in zip(steps, want_steps):
        assert s.foot == "left" and s.header.frame_id == "shoe_left"
        assert abs(stamp_to_ns(s.heel_strike) - w.heel_strike_ns) <= 3_000_000
        assert abs(stamp_to_ns(s.toe_off) - w.toe_off_ns) <= 3_000_000
        assert s.peak_rcof_stance == pytest.approx(w.peak_rcof_stance, abs=0.01)
        assert s.peak_rcof_weight_acceptance == pytest.approx(w.peak_rcof_weight_acceptance, abs=0.01)
        assert s.available_cof == ACOF and s.margin < 0
        assert s.margin == pytest.approx(w.margin, abs=0.01)
        assert s.slip_probability == pytest.approx(w.slip_probability, rel=0.5, abs=1e-6)
        # best-effort transport may drop samples under load: a gap > max_gap_s marks it partial
        assert s.partial == w.partial or gaps, (s, w, node.output)
    assert [e.type for e in events] == [1, 2, 1, 2]
    for a, (ns, w) in zip(alerts, want_alerts):
        assert a.rcof == pytest.approx(w.rcof, abs=0.05)
        assert a.source == 2 and a.type == 2 and a.foot == "left" and a.rcof_valid
        assert abs(stamp_to_ns(a.trigger_stamp) - ns) <= 5_000_000   # the sample that crossed ACOF
        assert a.rcof > ACOF and np.isfinite(a.confidence)


def test_node_survives_bad_wrenches(tmp_path: Path, spawn, shoe_floor) -> None:
    """NaN / inf components, zero and negative F_z inside and around a stance: the node keeps running,
    publishes a state for every finite sample, never NaN, never valid outside the gate."""
    from shoe_floor_ros.bag.writer import BagWriter
    from shoe_floor_ros.msgconv.wrench import build_wrench_stamped, rosbags_geometry_types

    types = rosbags_geometry_types()
    fz = np.concatenate([np.zeros(20), 600 * np.sin(np.linspace(0, np.pi, 60)), -40 * np.ones(20)])
    fz[30], fz[35], fz[90] = np.nan, np.inf, 0.0
    fx = 0.2 * np.nan_to_num(fz, posinf=0.0)
    fx[40] = np.nan
    src, out = tmp_path / "bad", tmp_path / "states"
    t0 = 1_700_000_000_000_000_000
    with BagWriter(src) as w:
        for i, (a, c) in enumerate(zip(fx, fz)):
            ns = t0 + i * 10_000_000
            w.write("/left/ft/total_wrench", "geometry_msgs/msg/WrenchStamped", ns,
                    build_wrench_stamped(types, ns, "shoe_left", (a, 0.0, c)))
    finite = int(np.sum(np.isfinite(fx) & np.isfinite(fz)))
    node = spawn(*shoe_floor[:2], "shoe_floor_ros.nodes.rcof_monitor", "--ros-args", "-r", "__ns:=/left")
    node.wait_for("ready")
    rec = spawn(*shoe_floor, "record", str(out), "--topics", "/left/rcof/state", "/left/gait/steps",
                "--max-messages", str(finite + 1))
    rec.wait_for("subscribed /left/rcof/state")
    rec.wait_for("subscribed /left/gait/steps")
    node.wait_for("/left/gait/steps matched 1 subscriber")
    node.wait_for("/left/rcof/state matched 1 subscriber")
    player = spawn(*shoe_floor, "replay", str(src), "--rate", "1", "--wait-subscribers", "1")
    assert rec.wait(30) == 0, rec.output + node.output
    assert player.wait(30) == 0
    assert node.p.poll() is None, node.output
    with BagReader(out) as b:
        states = [b.decode(m) for m in b.messages(["/left/rcof/state"])]
        steps = [b.decode(m) for m in b.messages(["/left/gait/steps"])]
    assert len(states) == finite and len(steps) == 1 and steps[0].partial   # dropped samples inside
    for s in states:
        assert all(np.isfinite(v) for v in (s.rcof, s.normal_force_n, s.shear_force_n, s.stance_percent))
        if s.normal_force_n < 50.0:
            assert not s.valid and s.rcof == 0.0
    assert any(s.valid for s in states)
