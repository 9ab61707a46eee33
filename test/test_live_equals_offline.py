"""On the same bag, the offline pipeline (``shoe-floor analyze``, no DDS) gives what the live
graph publishes: the bag's sensor topics are replayed into real node processes, their outputs
recorded by ``shoe-floor record`` and compared message by message with the offline stages'
(the slip alerts of both emitters on ``slip/alerts``: the predictor's and the fused detector's)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.config import load_params_file
from shoe_floor_ros.core.friction.alerts import SOURCE_FUSED
from shoe_floor_ros.core.friction.floors import FLOORS
from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.offline.pipeline import Envelope, Pipeline, Stage
from shoe_floor_ros.offline.stages import build_stages
from shoe_floor_ros.resources import bags_dir, config_file

ROOT = Path(__file__).resolve().parents[1]
BAG = bags_dir() / "delayed_slip_soap"
CONFIG = config_file("graph.yaml")
INPUTS = ["/left/ft/forefoot/wrench", "/left/ft/hindfoot/wrench", "/left/ft/total_wrench",
          "/left/psecr/readings"]
OUTPUTS = ["/left/pressure/field", "/left/friction/field", "/left/slip/alerts", "/left/rcof/state"]


class Capture(Stage):
    name = "capture"

    def __init__(self) -> None:
        super().__init__()
        self.inputs = tuple(OUTPUTS)
        self.got: dict[str, list] = {t: [] for t in OUTPUTS}

    def on_message(self, env: Envelope) -> None:
        self.got[env.topic].append(env.payload)


def _soap_config(tmp_path: Path) -> Path:
    """The default graph's parameters with the soap floor's COF (the bag is on soap)."""
    params = yaml.safe_load(CONFIG.read_text())
    params["/left/slip_predictor"] = {"ros__parameters": dict(FLOORS["soap"])}  # after /*/...
    path = tmp_path / "soap.yaml"
    path.write_text(yaml.safe_dump(params, sort_keys=False))
    return path


def _offline(cfg: Path) -> dict[str, list]:
    cap = Capture()
    stages = build_stages(load_params_file(cfg), ["left"], ["rcof", "pressure", "slip"])
    pipe = Pipeline([*stages, cap])
    pipe.run_bag(BAG, progress=False)
    pipe.finish(None)
    return cap.got


def _key(topic: str, m) -> tuple[int, ...]:
    """Alerts by (trigger stamp, source, type): the fused detector and the predictor may alert
    on the same sample; other topics by stamp."""
    if topic.endswith("alerts"):
        return (stamp_to_ns(m.trigger_stamp), int(m.source), int(m.type))
    return (stamp_to_ns(m.header.stamp),)


@pytest.mark.skipif(not BAG.exists(), reason="committed bag missing")
def test_live_graph_equals_offline(tmp_path: Path, spawn, shoe_floor) -> None:
    cfg = _soap_config(tmp_path)
    want = _offline(cfg)
    assert all(want[t] for t in OUTPUTS), "offline produced nothing on some output"
    sources = {int(m.source) for m in want["/left/slip/alerts"]}
    assert SOURCE_FUSED in sources and sources - {SOURCE_FUSED}, sources   # both emitters alert
    nodes = [spawn(*shoe_floor[:2], f"shoe_floor_ros.nodes.{n}", "--ros-args", "-r", f"__node:={n}",
                   "-r", "__ns:=/left", "--params-file", str(cfg))
             for n in ("pressure_estimator", "slip_predictor", "rcof_monitor")]
    out = tmp_path / "live"
    total = sum(len(v) for v in want.values())
    rec = spawn(*shoe_floor, "record", str(out), "--topics", *OUTPUTS, "--max-messages", str(total))
    # the replay starts once the nodes and the recorder are matched on every input / output
    for t in OUTPUTS:
        if want[t]:
            rec.wait_for(f"subscribed {t}", timeout_s=60)
    # half speed: a loaded CI machine must not drop best-effort samples between the processes
    player = spawn(*shoe_floor, "replay", str(BAG), "--topics", *INPUTS, "--rate", "0.5",
                   "--wait-subscribers", "1", "--expect", "/left/ft/total_wrench=3",
                   "--wait-timeout", "60")
    assert player.wait(60) == 0, player.output
    # every output message the offline pipeline made must arrive: the recorder stops at that count
    try:
        rec.wait(30)
    except AssertionError:
        rec.stop()  # SIGINT: the recorder closes the bag, so the shortfall can be named below

    with BagReader(out) as r:
        got: dict[str, list] = {t: [] for t in OUTPUTS}
        for m in r.messages():
            got[m.topic].append(r.decode(m))
    counts = {t: (len(want[t]), len(got[t])) for t in OUTPUTS}
    assert all(a == b for a, b in counts.values()), (
        f"(offline, live) messages per topic: {counts}\n" + "\n".join(n.output for n in nodes))
    for t in OUTPUTS:
        a = {_key(t, m): m for m in want[t]}
        b = {_key(t, m): m for m in got[t]}
        assert sorted(a) == sorted(b), f"{t}: stamps differ live vs offline"
        for k in a:
            _assert_same(t, a[k], b[k])


def _assert_same(topic: str, off, live) -> None:
    if topic.endswith("pressure/field"):
        assert off.valid == live.valid and off.flags == live.flags
        np.testing.assert_allclose(live.pressure_pa, off.pressure_pa, rtol=1e-9, atol=1e-9)
        assert live.total_force_n == pytest.approx(off.total_force_n, rel=1e-9)
    elif topic.endswith("friction/field"):
        assert off.valid == live.valid and off.global_slip == live.global_slip
        np.testing.assert_allclose(live.friction_x_n, off.friction_x_n, rtol=1e-7, atol=1e-9)
        np.testing.assert_array_equal(live.stick, off.stick)
    elif topic.endswith("alerts"):
        assert (off.type, off.source, off.foot, off.sequence, off.evidence_mask) == (
            live.type, live.source, live.foot, live.sequence, live.evidence_mask)
        assert live.rcof == pytest.approx(off.rcof, rel=1e-12)
        assert live.available_cof == pytest.approx(off.available_cof, rel=1e-12)
        assert stamp_to_ns(live.decision_stamp) == stamp_to_ns(off.decision_stamp)
    else:
        assert off.valid == live.valid
        assert live.rcof == pytest.approx(off.rcof, rel=1e-12, abs=1e-12)
        assert live.stance_percent == pytest.approx(off.stance_percent, abs=1e-9)
