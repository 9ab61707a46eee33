"""slip_predictor as a real node: a real MCAP bag replayed over DDS into it, its alerts received by
the example assistive-device listener (also one that joins late: transient local, depth 1000),
its friction fields recorded to a real bag."""

from __future__ import annotations

import re
import sys
import time
from pathlib import Path

import numpy as np
from friction_helpers import write_stance_bag

from shoe_floor_ros.bag.reader import BagReader

NODE = [sys.executable, "-m", "shoe_floor_ros.nodes.slip_predictor", "--ros-args",
        "-r", "__ns:=/left", "-p", "mu_static:=0.1", "-p", "mu_dynamic:=0.1"]
LISTENER = [sys.executable, "-m", "shoe_floor_ros.nodes.alert_listener", "--ros-args",
            "-p", "feet:=[left]", "-p", "topics:=[slip/alerts]"]


def _trigger_s(line: str) -> float:
    return float(re.search(r"trigger=([0-9.]+)", line).group(1))


def test_node_predicts_delayed_slip_live(tmp_path: Path, spawn, shoe_floor) -> None:
    bag, rec_bag = tmp_path / "soap", tmp_path / "rec"
    # heel strike 'now' so the listener's latency is meaningful; swing first (while DDS
    # discovery settles, best-effort samples before the match may be lost: swing samples only)
    t0 = time.time_ns() + 3_000_000_000
    samples = write_stance_bag(bag, "delayed_slip", cell_size_m=0.006, t0_ns=t0, lead_in_s=0.5)
    node = spawn(*NODE)
    listener = spawn(*LISTENER)
    rec = spawn(*shoe_floor, "record", str(rec_bag), "--topics", "/left/friction/field",
                "--max-messages", str(len(samples) + 40))
    node.wait_for("ready")
    rec.wait_for("subscribed /left/friction/field")
    player = spawn(*shoe_floor, "replay", str(bag), "--rate", "1", "--wait-subscribers", "1")
    onset = listener.wait_for("[alert] left onset", timeout_s=60)[0]
    term = listener.wait_for("[alert] left termination", timeout_s=60)[0]
    assert "source=model" in onset
    assert 0.055 <= _trigger_s(onset) - t0 / 1e9 <= 0.085         # paper: ~70 ms after HS
    assert _trigger_s(term) > _trigger_s(onset)
    lat = [float(x) for x in re.findall(r"latency_ms=(-?[0-9.]+)", "\n".join(listener.lines))]
    assert lat and all(v > 0 for v in lat)
    assert player.wait(60) == 0, player.output
    n_live = len(listener.wait_for("[alert] left"))
    # an assistive device that joins late still gets every alert (transient local, depth 1000)
    late = spawn(*LISTENER)
    assert len(late.wait_for("[alert] left", count=n_live)) == n_live
    assert rec.wait(60) == 0, rec.output
    with BagReader(rec_bag) as rd:
        fields = [rd.decode(m) for m in rd.messages(["/left/friction/field"])]
    assert any(f.global_slip for f in fields) and any(f.valid and not f.global_slip for f in fields)
    for f in fields:
        assert np.all(np.isfinite(f.friction_x_n)) and np.isfinite(f.residual_n)
        if f.valid and not f.global_slip:
            assert abs(float(np.sum(f.friction_x_n)) - f.applied_friction_x_n) < 1e-2
