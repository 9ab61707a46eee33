"""The offline analysis fed bag columns (offline/column_feed.py, the default of
``Pipeline.run_bag``), whole or in chunks, gives exactly what it gives fed decoded messages
(test_live_equals_offline.py holds the default feed equal to the live graph)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.config import load_params_file
from shoe_floor_ros.core.friction.floors import floor_overrides
from shoe_floor_ros.offline.column_feed import iter_column_envelopes
from shoe_floor_ros.offline.pipeline import Envelope, Pipeline, Stage
from shoe_floor_ros.offline.stages import build_stages

ROOT = Path(__file__).resolve().parents[1]
BAG = ROOT / "bags" / "delayed_slip_soap"
OUTPUTS = ("/left/pressure/field", "/left/friction/field", "/left/slip/alerts", "/left/rcof/state")


class Capture(Stage):
    name = "capture"
    inputs = OUTPUTS

    def __init__(self) -> None:
        super().__init__()
        self.got: dict[str, list] = {t: [] for t in OUTPUTS}

    def on_message(self, env: Envelope) -> None:
        self.got[env.topic].append(env.payload)


def _run(feed: str) -> dict[str, list]:
    params = load_params_file(ROOT / "config" / "graph.yaml")
    for fqn, values in floor_overrides("soap", ("left",)).items():
        params.setdefault(fqn, {}).update(values)   # an exact entry over /*/<node>
    cap = Capture()
    pipe = Pipeline([*build_stages(params, ["left"], ["rcof", "pressure", "slip"]), cap])
    if feed in ("messages", "columns"):
        pipe.run_bag(BAG, progress=False, feed=feed)
    else:                                 # columns in small chunks (the layout checked per chunk)
        with BagReader(BAG) as r:
            topics = [t for t in r.topics if t not in pipe.produced]
            for chunk in iter_column_envelopes(r, topics, chunk_messages=37):
                assert len(chunk) <= 37
                pipe.run_envelopes(chunk)
    pipe.finish(None)
    return cap.got


@pytest.mark.skipif(not BAG.exists(), reason="committed bag missing")
@pytest.mark.parametrize("feed", ["columns", "chunks"])
def test_column_feed_equals_message_feed(feed: str) -> None:
    a, b = _run("messages"), _run(feed)
    for t in OUTPUTS:
        assert len(a[t]) == len(b[t]) > 0, t
    for x, y in zip(a["/left/friction/field"], b["/left/friction/field"], strict=True):
        assert x.header.stamp == y.header.stamp and x.global_slip == y.global_slip
        np.testing.assert_array_equal(x.friction_x_n, y.friction_x_n)
    for x, y in zip(a["/left/pressure/field"], b["/left/pressure/field"], strict=True):
        np.testing.assert_array_equal(x.pressure_pa, y.pressure_pa)
    assert [(m.trigger_stamp, m.type) for m in a["/left/slip/alerts"]] == \
        [(m.trigger_stamp, m.type) for m in b["/left/slip/alerts"]]
    assert [m.rcof for m in a["/left/rcof/state"]] == [m.rcof for m in b["/left/rcof/state"]]
