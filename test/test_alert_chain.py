"""The fused alert chain (processors/alert_chain.py, nodes/alert_chain.py) decides what the separate nodes
decide. On a committed bag, its core fed the recorded sensor topics in recording order gives, sample
for sample, the friction fields, slip alerts and RCOF states of the separate nodes' twins (the
offline rcof / pressure / slip stages, which ``test_live_equals_offline.py`` holds equal to the
live ``pressure_estimator`` / ``slip_predictor`` / ``rcof_monitor`` processes)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.cli.analyze import build_stages
from shoe_floor_ros.config import config_from_dict, load_params_file, node_params
from shoe_floor_ros.core.friction.floors import FLOORS
from shoe_floor_ros.core.friction.predictor import SlipPredictorConfig
from shoe_floor_ros.core.pressure.stream import PressureStreamConfig
from shoe_floor_ros.core.rcof.monitor import RcofMonitorConfig
from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.offline.pipeline import Envelope, Pipeline, Stage
from shoe_floor_ros.processors.alert_chain import AlertChainCore, ChainConfig
from shoe_floor_ros.processors.values import decode_psecr, decode_wrench

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "graph.yaml"
BAGS = [ROOT / "bags" / "delayed_slip_soap", ROOT / "bags" / "slip_and_stop_soap"]
OUTPUTS = ("friction/field", "slip/alerts", "rcof/state")
SENSOR = {"ft/forefoot/wrench": "fore", "ft/hindfoot/wrench": "hind"}


class Capture(Stage):
    name = "capture"

    def __init__(self, foot: str) -> None:
        super().__init__()
        self.inputs = tuple(f"/{foot}/{t}" for t in OUTPUTS)
        self.got: dict[str, list] = {t: [] for t in OUTPUTS}

    def on_message(self, env: Envelope) -> None:
        self.got[env.topic.split("/", 2)[2]].append(env.payload)


def _params(floor: str) -> dict:
    params = load_params_file(CONFIG)
    params.setdefault("/left/slip_predictor", {}).update(FLOORS[floor])  # over /*/slip_predictor
    return params


def _separate(bag: Path, params: dict) -> dict[str, list]:
    cap = Capture("left")
    pipe = Pipeline([*build_stages(params, ["left"], ["rcof", "pressure", "slip"]), cap])
    pipe.run_bag(bag, progress=False)
    pipe.finish(None)
    return cap.got


def _fused(bag: Path, params: dict) -> dict[str, list]:
    """The fused core fed the bag's sensor topics as alert_chain feeds it its decoded datagrams."""
    cfg = ChainConfig(
        pressure=config_from_dict(PressureStreamConfig, node_params(params, "/left/pressure_estimator")),
        slip=config_from_dict(SlipPredictorConfig, node_params(params, "/left/slip_predictor")),
        rcof=config_from_dict(RcofMonitorConfig, node_params(params, "/left/rcof_monitor")))
    core = AlertChainCore(cfg, "left", live=False)
    got: dict[str, list] = {t: [] for t in OUTPUTS}
    topics = ["/left/ft/total_wrench", "/left/ft/forefoot/wrench", "/left/ft/hindfoot/wrench",
              "/left/psecr/readings"]

    def take(out) -> None:
        for topic, value, proc in [*out.alerts, *out.rest]:
            if topic in got:
                got[topic].append(proc.encode(topic, value, None))

    with BagReader(bag) as r:
        for m in r.messages(topics):
            msg, rel = r.decode(m), m.topic.split("/", 2)[2]
            if rel == "psecr/readings":
                take(core.add_psecr(decode_psecr(msg), None))
            elif rel == "ft/total_wrench":
                take(core.add_total_alerts(decode_wrench(msg), None))
                take(core.add_total_models(decode_wrench(msg), None))
            else:
                take(core.add_sensor(SENSOR[rel], decode_wrench(msg), None))
    return got


@pytest.mark.parametrize("bag", BAGS, ids=lambda b: b.name)
def test_fused_chain_equals_separate_nodes(bag: Path) -> None:
    if not bag.exists():
        pytest.skip("committed bag missing")
    params = _params("soap")
    want, got = _separate(bag, params), _fused(bag, params)
    def alerts(d: dict) -> list:
        # sorted: offline, the fused detector's alerts of the record come at its end
        return sorted((stamp_to_ns(a.trigger_stamp), stamp_to_ns(a.decision_stamp), a.type,
                       a.source, a.sequence) for a in d["slip/alerts"])

    assert alerts(want), "the bag's separate chain raised no slip alert: nothing to compare"
    assert alerts(got) == alerts(want)
    assert len(got["friction/field"]) == len(want["friction/field"]) > 50
    for a, b in zip(want["friction/field"], got["friction/field"], strict=True):
        assert stamp_to_ns(a.header.stamp) == stamp_to_ns(b.header.stamp)
        assert (a.valid, a.global_slip) == (b.valid, b.global_slip)
        np.testing.assert_array_equal(a.friction_x_n, b.friction_x_n)
        np.testing.assert_array_equal(a.stick, b.stick)
    def rcof(d: dict) -> list:
        return [(stamp_to_ns(s.header.stamp), s.rcof, s.valid) for s in d["rcof/state"]]

    assert rcof(got) == rcof(want)


@pytest.mark.parametrize(("input_hz", "jitter_ns", "modelled"), [(1000, 0, 5), (1000, 200_000, 5),
                                                                  (100, 600_000, 50), (50, 0, 50)])
def test_decimation_models_at_the_configured_rate(input_hz: int, jitter_ns: int, modelled: int) -> None:
    """model_rate_hz = 100: one frame per 10 ms of a faster stream, every frame of a 100 Hz stream
    with clock-mapping jitter or of a slower one."""
    from shoe_floor_ros.core.interfaces import CalibratedPsecrFrame, Stamped

    core = AlertChainCore(ChainConfig(model_rate_hz=100.0), "left", live=False)
    n = 50 * input_hz // 1000 if input_hz > 100 else 50
    rng = np.random.default_rng(1)
    for k in range(n):
        jitter = int(rng.uniform(-jitter_ns, jitter_ns)) if jitter_ns else 0
        core.add_psecr(Stamped(1_000_000_000 + k * 1_000_000_000 // input_hz + jitter,
                               CalibratedPsecrFrame.empty()), None)
    assert n - core.decimated == modelled


def test_graph_fast_is_generated_from_graph_yaml() -> None:
    """config/graph_fast.yaml is tools/gen_graph_fast.py's output for the current graph.yaml."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("gen_graph_fast", ROOT / "tools" / "gen_graph_fast.py")
    assert spec is not None and spec.loader is not None
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    assert (ROOT / "config" / "graph_fast.yaml").read_text() == gen.render(), (
        "config/graph_fast.yaml is stale: run .venv/bin/python tools/gen_graph_fast.py")
