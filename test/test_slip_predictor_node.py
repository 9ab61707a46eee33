"""slip_predictor as a real node: a real MCAP bag replayed over DDS into it, its alerts received by
the example assistive-device listener (also one that joins late: transient local, depth 1000),
its friction fields recorded to a real bag. The live alerts must equal the offline stage's."""

from __future__ import annotations

import re
import sys
import time
from pathlib import Path

import numpy as np
from friction_helpers import write_stance_bag

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.offline.pipeline import Pipeline
from shoe_floor_ros.offline.stages.slip import build

NODE = [sys.executable, "-m", "shoe_floor_ros.nodes.slip_predictor", "--ros-args",
        "-r", "__ns:=/left", "-p", "mu_static:=0.1", "-p", "mu_dynamic:=0.1"]
LISTENER = [sys.executable, "-m", "shoe_floor_ros.nodes.alert_listener", "--ros-args",
            "-p", "feet:=[left]", "-p", "topics:=[slip/alerts]"]
ALERT = re.compile(r"\[alert\] left (\w+) source=(\w+) seq=(\d+) trigger=([0-9]+)\.([0-9]{9}) "
                   r"latency_ms=(-?[0-9.]+)")


def _parse(lines: list[str]) -> list[tuple[str, str, int, int, float]]:
    """(type, source, sequence, trigger stamp [ns], latency [ms]) of each alert line; the listener
    prints the stamp as exact decimal seconds, so it comes back to the nanosecond."""
    out = []
    for ln in lines:
        m = ALERT.search(ln)
        if m:
            out.append((m[1], m[2], int(m[3]), int(m[4]) * 1_000_000_000 + int(m[5]), float(m[6])))
    return out


def _offline(bag: Path) -> list[tuple[str, int, str]]:
    stages = build({"/left/slip_predictor": {"mu_static": 0.1, "mu_dynamic": 0.1}}, ["left"])
    pipe = Pipeline(stages)
    pipe.run_bag(bag, progress=False)
    pipe.finish(None)           # the fused detector's alerts of the record come at its end
    return [(a.type, a.stamp_ns, a.source_name) for a in stages[0].alerts]


def test_node_predicts_delayed_slip_live(tmp_path: Path, spawn, shoe_floor) -> None:
    bag, rec_bag = tmp_path / "soap", tmp_path / "rec"
    # stamps just behind the wall clock, so every alert arrives after its trigger stamp whatever
    # the start-up time; swing first (while DDS discovery settles, best-effort samples before
    # the match may be lost: swing samples only)
    t0 = time.time_ns() - 1_000_000_000
    samples = write_stance_bag(bag, "delayed_slip", cell_size_m=0.006, t0_ns=t0, lead_in_s=0.5)
    every = _offline(bag)
    # the predictor's decision; the fused detector's alerts (source fused) share the topic
    want = [(k, s) for k, s, src in every if src != "fused"]
    fused = [(k, s) for k, s, src in every if src == "fused"]
    assert [k for k, _ in want][:3] == ["partial_slip", "onset", "termination"]
    node = spawn(*NODE)
    listener = spawn(*LISTENER)
    rec = spawn(*shoe_floor, "record", str(rec_bag), "--topics", "/left/friction/field",
                "--max-messages", str(len(samples)))
    node.wait_for("ready")
    rec.wait_for("subscribed /left/friction/field")
    player = spawn(*shoe_floor, "replay", str(bag), "--rate", "0.5", "--wait-subscribers", "1")
    listener.wait_for("[alert] left", count=len(every), timeout_s=60)
    got_all = _parse(listener.lines)
    got = [g for g in got_all if g[1] != "fused"]
    assert [g[0] for g in got] == [k for k, _ in want]               # live == offline
    got_fused = sorted((g[0], g[3]) for g in got_all if g[1] == "fused")
    assert got_fused == sorted(fused)                                  # stamps to the ns
    assert [g[3] for g in got] == [s for _k, s in want]
    onset = next(g for g in got if g[0] == "onset")
    assert onset[1] == "model" and 55_000_000 <= onset[3] - t0 <= 85_000_000   # paper: ~70 ms
    assert [g[2] for g in got] == list(range(1, len(want) + 1))      # sequence, in order
    assert all(g[4] > 0 for g in got)                                  # latency after trigger
    assert player.wait(60) == 0, player.output
    # an assistive device that joins late still gets every alert (transient local, depth 1000)
    late = spawn(*LISTENER)
    late.wait_for("[alert] left", count=len(every))
    assert [g[2] for g in _parse(late.lines) if g[1] != "fused"] == [g[2] for g in got]
    assert rec.wait(60) == 0, rec.output
    with BagReader(rec_bag) as rd:
        fields = [rd.decode(m) for m in rd.messages(["/left/friction/field"])]
    assert any(f.global_slip for f in fields) and any(f.valid and not f.global_slip for f in fields)
    for f in fields:
        assert np.all(np.isfinite(f.friction_x_n)) and np.isfinite(f.residual_n)
        if f.valid and not f.global_slip:
            assert abs(float(np.sum(f.friction_x_n)) - f.applied_friction_x_n) < 1e-6
