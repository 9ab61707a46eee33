"""pressure_estimator as a real node in its own process on an isolated DDS domain: a real MCAP bag
of PSECR frames and wrenches is replayed into it, its pressure fields are recorded by
``shoe-floor record`` and read back; the same bag through the offline stage gives the same fields.
The bag holds one frame with a NaN total wrench (published flagged, zeros) and one malformed PSECR
message (dropped, counted); the node keeps running."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from _pressure_bag import stance_cases, write_stance_bag

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.msgconv.pressure import field_from_msg
from shoe_floor_ros.offline.pipeline import Pipeline
from shoe_floor_ros.offline.stages.pressure import build

N = 15
NAN_FRAME, MALFORMED_FRAME = 6, 9


def test_node_publishes_one_field_per_psecr_frame(tmp_path: Path, spawn, shoe_floor) -> None:
    cases = stance_cases(N)
    src, out = tmp_path / "src", tmp_path / "out"
    stamps = write_stance_bag(src, cases, nan_total=(NAN_FRAME,), malformed_psecr=(MALFORMED_FRAME,))
    published = [t for i, t in enumerate(stamps) if i != MALFORMED_FRAME]
    node = spawn(*shoe_floor[:2], "shoe_floor_ros.nodes.pressure_estimator", "--ros-args",
                 "-r", "__ns:=/left", "-p", "estimator.cell_size_m:=0.005")
    node.wait_for("ready")
    rec = spawn(*shoe_floor, "record", str(out), "--topics", "/left/pressure/field",
                "--max-messages", str(N - 1))
    rec.wait_for("subscribed /left/pressure/field")
    player = spawn(*shoe_floor, "replay", str(src), "--rate", "1", "--wait-subscribers", "1")
    assert player.wait() == 0, player.output
    assert rec.wait(60) == 0, rec.output + "\n--- node:\n" + node.output
    node.wait_for("malformed psecr/readings message dropped")
    assert node.p.poll() is None                      # still running

    with BagReader(out) as r:
        live = [r.decode(m) for m in r.messages(["/left/pressure/field"])]
    assert len(live) == N - 1
    got_stamps = sorted(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in live)
    assert got_stamps == published
    live.sort(key=lambda m: (m.header.stamp.sec, m.header.stamp.nanosec))
    kept = [c for i, c in enumerate(cases) if i != MALFORMED_FRAME]
    for i, (m, c) in enumerate(zip(live, kept)):
        f = field_from_msg(m)
        assert np.all(np.isfinite(f.values)) and np.isfinite(m.total_force_n)
        if i == NAN_FRAME:
            assert not m.valid and m.flags & 2 and not np.any(m.pressure_pa)
            continue
        fz = c.forces.normal_force_n
        assert m.valid and m.header.frame_id == "left_contact"
        assert m.contour_source == 1                     # no vision contour: stance model
        assert f.mask.any()
        assert abs(float(f.values[f.mask].sum()) * f.grid.cell_area_m2 - fz) <= 1e-9 * fz

    # the offline stage over the same bag produces the same fields
    offline: list = []

    class Sink:
        name, inputs, outputs = "sink", ("/left/pressure/field",), ()

        def bind(self, bus): ...

        def on_message(self, env):
            offline.append(env.payload)

        def finish(self, out_dir):
            return {}

    pipe = Pipeline([*build({}, ["left"]), Sink()])
    pipe.run_bag(src, progress=False)
    assert len(offline) == N - 1
    for a, b in zip(live, offline):
        assert np.allclose(a.pressure_pa, b.pressure_pa, rtol=1e-9, atol=1e-6)
        assert a.cop_x_m == b.cop_x_m and a.flags == b.flags
