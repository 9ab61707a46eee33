"""The fused alert chain (core/chain.py, nodes/alert_chain.py) decides what the separate nodes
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
from shoe_floor_ros.core.chain import AlertChainCore, ChainConfig
from shoe_floor_ros.core.friction.floors import FLOORS
from shoe_floor_ros.core.friction.predictor import SlipPredictorConfig
from shoe_floor_ros.core.pressure.stream import PressureStreamConfig
from shoe_floor_ros.core.rcof.monitor import RcofMonitorConfig
from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.msgconv.friction import ALERT_TYPES, build_friction_field, rosbags_friction_types
from shoe_floor_ros.msgconv.pressure import psecr_from_msg
from shoe_floor_ros.msgconv.wrench import wrench_force, wrench_torque
from shoe_floor_ros.offline.pipeline import Envelope, Pipeline, Stage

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
    params["/left/slip_predictor"].update(FLOORS[floor])
    return params


def _separate(bag: Path, params: dict) -> dict[str, list]:
    cap = Capture("left")
    pipe = Pipeline([*build_stages(params, ["left"], ["rcof", "pressure", "slip"]), cap])
    pipe.run_bag(bag, progress=False)
    pipe.finish(None)
    return cap.got


def _fused(bag: Path, params: dict) -> dict[str, list]:
    cfg = ChainConfig(
        pressure=config_from_dict(PressureStreamConfig, node_params(params, "/left/pressure_estimator")),
        slip=config_from_dict(SlipPredictorConfig, {**node_params(params, "/left/slip_predictor"),
                                                    "foot": "left"}),
        rcof=config_from_dict(RcofMonitorConfig, node_params(params, "/left/rcof_monitor")))
    core = AlertChainCore(cfg)
    types = rosbags_friction_types()
    got: dict[str, list] = {t: [] for t in OUTPUTS}
    topics = ["/left/ft/total_wrench", "/left/ft/forefoot/wrench", "/left/ft/hindfoot/wrench",
              "/left/psecr/readings"]
    with BagReader(bag) as r:
        for m in r.messages(topics):
            msg, rel = r.decode(m), m.topic.split("/", 2)[2]
            stamp = stamp_to_ns(msg.header.stamp)
            if rel == "psecr/readings":
                out = core.add_psecr(stamp, psecr_from_msg(msg))
            else:
                w = (*wrench_force(msg), *wrench_torque(msg))
                out = (core.add_total(stamp, w) if rel == "ft/total_wrench"
                       else core.add_sensor(SENSOR[rel], stamp, w))
            got["slip/alerts"] += [(a.stamp_ns, ALERT_TYPES[a.type], int(a.source)) for a in out.alerts]
            got["friction/field"] += [build_friction_field(types, f.result, f.stamp_ns, "left_contact",
                                                           None if f.field is None else f.field.grid)
                                      for f in out.friction]
            if out.rcof is not None and out.rcof.sample is not None:
                got["rcof/state"].append((stamp, out.rcof.sample.rcof))
    return got


@pytest.mark.parametrize("bag", BAGS, ids=lambda b: b.name)
def test_fused_chain_equals_separate_nodes(bag: Path) -> None:
    if not bag.exists():
        pytest.skip("committed bag missing")
    params = _params("soap")
    want, got = _separate(bag, params), _fused(bag, params)
    alerts = [(stamp_to_ns(a.trigger_stamp), a.type, a.source) for a in want["slip/alerts"]]
    assert alerts, "the bag's separate chain raised no slip alert: nothing to compare"
    assert got["slip/alerts"] == alerts
    assert len(got["friction/field"]) == len(want["friction/field"]) > 50
    for a, b in zip(want["friction/field"], got["friction/field"], strict=True):
        assert stamp_to_ns(a.header.stamp) == stamp_to_ns(b.header.stamp)
        assert (a.valid, a.global_slip) == (b.valid, b.global_slip)
        np.testing.assert_array_equal(a.friction_x_n, b.friction_x_n)
        np.testing.assert_array_equal(a.stick, b.stick)
    rc = [(stamp_to_ns(s.header.stamp), s.rcof) for s in want["rcof/state"]]
    assert got["rcof/state"] == rc


@pytest.mark.parametrize(("input_hz", "jitter_ns", "modelled"), [(1000, 0, 5), (1000, 200_000, 5),
                                                                  (100, 600_000, 50), (50, 0, 50)])
def test_decimation_models_at_the_configured_rate(input_hz: int, jitter_ns: int, modelled: int) -> None:
    """model_rate_hz = 100: one frame per 10 ms of a faster stream, every frame of a 100 Hz stream
    with clock-mapping jitter or of a slower one."""
    from shoe_floor_ros.core.pressure.estimator import PsecrFrame

    core = AlertChainCore(ChainConfig(model_rate_hz=100.0))
    n = 50 * input_hz // 1000 if input_hz > 100 else 50
    rng = np.random.default_rng(1)
    for k in range(n):
        jitter = int(rng.uniform(-jitter_ns, jitter_ns)) if jitter_ns else 0
        core.add_psecr(1_000_000_000 + k * 1_000_000_000 // input_hz + jitter, PsecrFrame.empty())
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
