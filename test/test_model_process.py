"""The alert chain's model process (``model_process``: nodes/alert_chain_models.py, the hand-over
processors/model_link.py).

Split equals inline: the committed bags' sensor topics fed to a reader-side core that keeps RCOF
and the fused detector and hands every model input over a real socket to a model-side core give,
sample for sample, the friction fields, alerts and RCOF states of one inline core. The hand-over
never blocks the reader and never corrupts the stream: inputs the peer cannot take are buffered,
beyond the bound dropped whole and counted. Live: the node starts its model process, which
publishes the fields and the model's alerts; the chain survives the process hanging (the reader
kills it and the models go back into the reader thread); stopping the node ends it."""

from __future__ import annotations

import os
import re
import signal
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.config import config_from_dict, load_params_file, node_params
from shoe_floor_ros.core.friction.alerts import SOURCE_MODEL
from shoe_floor_ros.core.friction.floors import FLOORS
from shoe_floor_ros.core.friction.predictor import SlipPredictorConfig
from shoe_floor_ros.core.pressure.stream import PressureStreamConfig
from shoe_floor_ros.core.rcof.monitor import RcofMonitorConfig
from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.processors import model_link
from shoe_floor_ros.processors.alert_chain import AlertChainCore, ChainConfig, ChainOutput
from shoe_floor_ros.processors.model_link import (
    ModelFeed,
    ModelInbox,
    ModelSide,
    ModelsInit,
    socket_pair,
)
from shoe_floor_ros.processors.values import decode_psecr, decode_wrench

ROOT = Path(__file__).resolve().parents[1]
BAGS = [ROOT / "bags" / "delayed_slip_soap", ROOT / "bags" / "slip_and_stop_soap"]
OUTPUTS = ("friction/field", "pressure/field", "slip/alerts", "rcof/state")
SENSOR = {"ft/forefoot/wrench": "fore", "ft/hindfoot/wrench": "hind"}
TOPICS = ["/left/ft/total_wrench", "/left/ft/forefoot/wrench", "/left/ft/hindfoot/wrench",
          "/left/psecr/readings"]


def _config(model_rate_hz: float) -> ChainConfig:
    params = load_params_file(ROOT / "config" / "graph.yaml")
    params.setdefault("/left/slip_predictor", {}).update(FLOORS["soap"])
    return ChainConfig(
        pressure=config_from_dict(PressureStreamConfig, node_params(params, "/left/pressure_estimator")),
        slip=config_from_dict(SlipPredictorConfig, node_params(params, "/left/slip_predictor")),
        rcof=config_from_dict(RcofMonitorConfig, node_params(params, "/left/rcof_monitor")),
        model_rate_hz=model_rate_hz)


def _inputs(bag: Path) -> list[tuple[str, Any]]:
    with BagReader(bag) as r:
        return [(m.topic.split("/", 2)[2], r.decode(m)) for m in r.messages(TOPICS)]


class _Sink:
    def __init__(self) -> None:
        self.got: dict[str, list] = {t: [] for t in OUTPUTS}

    def take(self, out: ChainOutput | None) -> None:
        for topic, value, proc in [] if out is None else [*out.alerts, *out.rest]:
            if topic in self.got:
                self.got[topic].append(proc.encode(topic, value, None))


#: a live floor change (the slip predictor's COF, as ``shoe-floor floor set`` makes it) at this
#: input index of the bag
FLOOR_CHANGE = {"mu_static": (None, 0.2), "mu_dynamic": (None, 0.15)}


def _floor_change(cfg: SlipPredictorConfig) -> dict[str, tuple[Any, Any]]:
    """Apply the change to ``cfg`` as the parameter service does; the hook's argument."""
    changed = {}
    for name, (_, new) in FLOOR_CHANGE.items():
        changed[name] = (getattr(cfg, name), new)
        setattr(cfg, name, new)
    return changed


def _inline(inputs: list[tuple[str, Any]], cfg: ChainConfig, change_at: int) -> dict[str, list]:
    core, sink = AlertChainCore(cfg, "left", live=False), _Sink()
    for k, (rel, msg) in enumerate(inputs):
        if k == change_at:
            core.slip.reconfigure(_floor_change(core.slip.cfg))
        if rel == "psecr/readings":
            sink.take(core.add_psecr(decode_psecr(msg), None))
        elif rel == "ft/total_wrench":
            sink.take(core.add_total_alerts(decode_wrench(msg), None))
            sink.take(core.add_total_models(decode_wrench(msg), None))
        else:
            sink.take(core.add_sensor(SENSOR[rel], decode_wrench(msg), None))
    return sink.got


def _split(inputs: list[tuple[str, Any]], cfg: ChainConfig, change_at: int) -> dict[str, list]:
    """The reader's side as nodes/alert_chain.py runs it with ``model_process``, the model side
    as nodes/alert_chain_models.py does, over a real socket pair (the model side in a thread):
    the model side gets its configuration pickled (:class:`ModelsInit`), the PSECR layout once."""
    import pickle

    reader, sink = AlertChainCore(cfg, "left", live=False), _Sink()
    first = next(decode_psecr(m).value for rel, m in inputs if rel == "psecr/readings")
    init = pickle.loads(pickle.dumps(ModelsInit(cfg, "left", (first.unit_x_m, first.unit_y_m,
                                                                first.section_index))))
    side, model_sink = ModelSide(init, live=False), _Sink()
    mine, theirs = socket_pair()
    feed, inbox = ModelFeed(mine), ModelInbox(theirs)
    failed: list[BaseException] = []

    def model_side() -> None:
        try:
            while True:
                _, items = inbox.recv()
                for item in items:
                    model_sink.take(side.apply(item, None))
        except EOFError:
            pass
        except BaseException as exc:  # noqa: BLE001 - the test reports it
            failed.append(exc)

    t = threading.Thread(target=model_side)
    t.start()
    for k, (rel, msg) in enumerate(inputs):
        if k == change_at:    # the reader applies it, then hands it over (alert_chain._inbox_inputs)
            changed = _floor_change(reader.slip.cfg)
            reader.slip.reconfigure(changed)
            feed.send_control((k, [("reconfigure", changed)]))
        if rel == "psecr/readings":
            frame = decode_psecr(msg)
            if reader.psecr_due(frame.stamp_ns):
                feed.send(k, [("psecr", frame.stamp_ns, frame.value.force_n, frame.value.status)])
        elif rel == "ft/total_wrench":
            w = decode_wrench(msg)
            sink.take(reader.add_total_alerts(w, None))
            feed.send(k, [("total", w)])
        else:
            feed.send(k, [("sensor", SENSOR[rel], decode_wrench(msg))])
    deadline = time.monotonic() + 60
    while feed.pending_bytes and t.is_alive() and time.monotonic() < deadline:
        feed.flush()
        time.sleep(0.001)   # polling a non-blocking socket for the other thread to drain it
    assert not failed, failed
    assert feed.pending_bytes == 0 and feed.dropped == 0
    feed.close()
    t.join(30)
    assert not t.is_alive() and not failed, failed
    for topic in OUTPUTS:
        sink.got[topic] += model_sink.got[topic]
    return sink.got


def _alerts(d: dict) -> list:
    return sorted((stamp_to_ns(a.trigger_stamp), stamp_to_ns(a.decision_stamp), a.type, a.source,
                   a.sequence) for a in d["slip/alerts"])


@pytest.mark.parametrize(("model_rate_hz", "change_at"), [(0.0, -1), (50.0, -1), (0.0, 0.45)])
@pytest.mark.parametrize("bag", BAGS, ids=lambda b: b.name)
def test_split_chain_equals_inline(bag: Path, model_rate_hz: float, change_at: float,
                                   monkeypatch: pytest.MonkeyPatch) -> None:
    """Also with a live floor change part-way (``change_at``: that fraction of the inputs), which
    must reach the model process's copy of the configuration. (The backlog's age bound is off:
    the test feeds faster than real time, and nothing may be dropped.)"""
    monkeypatch.setattr(model_link, "MAX_BACKLOG_S", float("inf"))
    if not bag.exists():
        pytest.skip("committed bag missing")
    inputs = _inputs(bag)
    at = int(change_at * len(inputs)) if change_at >= 0 else -1
    want = _inline(inputs, _config(model_rate_hz), at)
    got = _split(inputs, _config(model_rate_hz), at)
    assert _alerts(want), "no slip alert on the bag: nothing to compare"
    assert SOURCE_MODEL in {a[3] for a in _alerts(want)}, "no model alert: nothing to compare"
    assert _alerts(got) == _alerts(want)
    if at >= 0:   # the change mattered: without it the alerts differ
        assert _alerts(want) != _alerts(_inline(inputs, _config(model_rate_hz), -1))
    for topic in ("friction/field", "pressure/field"):
        assert len(got[topic]) == len(want[topic]) > 20, topic
    for a, b in zip(want["friction/field"], got["friction/field"], strict=True):
        assert stamp_to_ns(a.header.stamp) == stamp_to_ns(b.header.stamp)
        np.testing.assert_array_equal(a.friction_x_n, b.friction_x_n)
        np.testing.assert_array_equal(a.stick, b.stick)
    for a, b in zip(want["pressure/field"], got["pressure/field"], strict=True):
        np.testing.assert_array_equal(a.pressure_pa, b.pressure_pa)
    assert ([(stamp_to_ns(s.header.stamp), s.rcof) for s in got["rcof/state"]]
            == [(stamp_to_ns(s.header.stamp), s.rcof) for s in want["rcof/state"]])


def test_feed_never_blocks_and_drops_whole_inputs(monkeypatch: pytest.MonkeyPatch) -> None:
    """A peer that reads nothing: the feed returns at once every time, buffers up to the bound,
    then drops and counts whole inputs; what the peer finally reads decodes frame by frame and is
    exactly what was not dropped, in order."""
    monkeypatch.setattr(model_link, "MAX_PENDING_BYTES", 64 << 10)
    mine, theirs = socket_pair()
    feed, inbox = ModelFeed(mine), ModelInbox(theirs)
    theirs.settimeout(10)      # a frame missing would fail the read, not hang it
    payload = np.arange(64, dtype=float)
    slowest = 0.0
    for k in range(20_000):
        t0 = time.perf_counter()
        feed.send(k, [("dots", (k, payload))])
        slowest = max(slowest, time.perf_counter() - t0)
        if feed.dropped > 100:
            break
    assert feed.dropped > 100, "the bound never reached"
    assert feed.pending_bytes <= model_link.MAX_PENDING_BYTES + 2_000
    assert slowest < 0.5     # not a timing target: a blocked send would hang here for ever
    feed.flush()
    seen = []
    while feed.pending_bytes or len(seen) < feed.sent:
        rx, _items = inbox.recv()
        seen.append(rx)
        feed.flush()
    assert len(seen) == feed.sent
    assert seen == sorted(seen) and seen[0] == 0
    assert seen == list(range(len(seen)))   # every input before the bound, none after it


def test_feed_to_a_closed_peer_counts_and_does_not_raise() -> None:
    mine, theirs = socket_pair()
    feed = ModelFeed(mine)
    theirs.close()
    for k in range(5):
        feed.send(k, [("dots", (k, 0.5))])
    assert feed.closed and feed.dropped >= 4


def test_unknown_input_kind_is_a_clear_error() -> None:
    empty = np.zeros(0)
    side = ModelSide(ModelsInit(ChainConfig(), "left", (empty, empty, empty.astype(np.int64))),
                     live=False)
    with pytest.raises(ValueError, match="unknown input kind 'bogus'"):
        side.apply(("bogus", 1), None)


# ---------------------------------------------------------------------- live
def _diag(m) -> dict[str, dict[str, str]]:
    return {st.name: {kv.key: kv.value for kv in st.values} for st in m.status}


class _Watch:
    """A probe of ``topics`` on its own executor for a live test (rclpy up on enter, everything
    torn down on exit): ``spin_until``, ``spin_once`` and the last ``/diagnostics`` status whose
    name ends with a suffix."""

    def __init__(self, topics: dict[str, Any]) -> None:
        self.topics = {**topics, "/diagnostics": _diag}

    def __enter__(self) -> _Watch:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        from shoe_floor_ros.ros.probe import Probe

        rclpy.init(args=[])
        self.probe = Probe(self.topics)
        self.ex = SingleThreadedExecutor()
        self.ex.add_node(self.probe)
        return self

    def __exit__(self, *exc: object) -> None:
        import rclpy

        self.ex.shutdown()
        self.probe.destroy_node()
        rclpy.try_shutdown()

    def spin_once(self) -> None:
        self.ex.spin_once(timeout_sec=0.02)

    def spin_until(self, cond: Any, timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while not cond() and time.monotonic() < deadline:
            self.ex.spin_once(timeout_sec=0.05)
        return bool(cond())

    def status(self, suffix: str) -> dict[str, str]:
        reports = [d for _, ds in self.probe.records["/diagnostics"] for n, d in ds.items()
                   if n.endswith(suffix)]
        return reports[-1] if reports else {}


@pytest.mark.skipif(not BAGS[0].exists(), reason="committed bag missing")
def test_model_process_live_and_survives_it_hanging(tmp_path: Path) -> None:
    from shoe_floor_ros.ros.livegraph import LiveGraph

    chain = "alert_chain: alert chain"
    with _Watch({"/left/slip/alerts": lambda m: m.source, "/left/friction/field": lambda m: m.valid,
                 "/left/rcof/state": lambda m: m.rcof}) as w:
        probe = w.probe
        with LiveGraph(tmp_path, "left", "soap", fused=True,
                       chain_params={"model_process": True}) as g:
            assert w.spin_until(probe.matched, 60), "alert_chain did not come up on every topic"
            assert w.spin_until(lambda: w.status(chain).get("model_process", "").startswith(
                "process"), 30), w.status(chain)
            pid = int(re.findall(r"\d+", w.status(chain)["model_process"])[0])
            g.replay(f"bag:{BAGS[0]}", 100.0, 4.0, w.spin_once, lambda: probe.last_ns)
            models = w.status("alert_chain_models: alert chain models")
            reader_slip = w.status("alert_chain: slip")
            fields_before = len(probe.records["/left/friction/field"])
            sources = {s for _, s in probe.records["/left/slip/alerts"]}
            # the model process hangs (stopped): the reader gives up on it once its inputs wait
            # longer than STALLED_S, and the chain goes on with the models inline
            os.kill(pid, signal.SIGSTOP)
            g.replay(f"bag:{BAGS[0]}", 100.0, 4.0, w.spin_once, lambda: probe.last_ns)
            assert w.spin_until(lambda: w.status(chain).get("model_process", "").startswith(
                "inline"), 30), w.status(chain)
            g.check_alive()
            log = (tmp_path / "alert_chain.log").read_text()
        state = w.status(chain)
    assert "models: process" in log, log
    assert fields_before > 50, log
    assert models and int(models["inputs"]) > 100, models
    assert float(models["stage_friction_compute_n"]) > 0
    # the reader's slip status: its fused detector, not zero counters of a model it does not run
    assert reader_slip and "fused_alerts" in reader_slip, reader_slip
    assert "solved" not in reader_slip, reader_slip
    assert len(sources) == 2, f"model and fused alerts expected, got sources {sources}"
    assert len(probe.records["/left/friction/field"]) > fields_before + 20, "no fields inline"
    assert "stopped reading its input" in state["model_process"], state
    assert not _alive(pid), "the hung model process was not killed"


@pytest.mark.skipif(not BAGS[0].exists(), reason="committed bag missing")
def test_model_process_takes_the_nodes_remaps(tmp_path: Path) -> None:
    """The graph file remaps the chain's slip/alerts: the model process's alerts (SOURCE_MODEL)
    land on the remapped topic beside the reader's (fused), none on the original; its executor
    thread's scheduling is on its /diagnostics."""
    from shoe_floor_msgs.msg import SlipAlert

    from shoe_floor_ros.ros.livegraph import LiveGraph
    from shoe_floor_ros.ros.qos import for_topic

    models = "alert_chain_models: alert chain models"
    remapped: list[int] = []        # not a contract name: subscribed as the alerts are
    with _Watch({"/left/slip/alerts": lambda m: m.source,
                 "/left/friction/field": lambda m: m.valid}) as w:
        def on_alert(m: Any) -> None:
            remapped.append(m.source)

        w.probe.create_subscription(SlipAlert, "/left/exo/slip_alerts", on_alert,
                                    for_topic("/left/slip/alerts"))
        with LiveGraph(tmp_path, "left", "soap", fused=True, chain_params={"model_process": True},
                       remaps=("/left/alert_chain slip/alerts:=exo/slip_alerts",)) as g:
            # both publishers of the remapped topic (reader and model process) are matched
            assert w.spin_until(lambda: w.probe.count_publishers("/left/exo/slip_alerts") == 2,
                                60), w.probe.count_publishers("/left/exo/slip_alerts")
            assert w.spin_until(lambda: bool(w.status(models)), 30), "no model process diagnostics"
            g.replay(f"bag:{BAGS[0]}", 100.0, 4.0, w.spin_once, lambda: w.probe.last_ns)
            g.check_alive()
        status = w.status(models)
        original = list(w.probe.records["/left/slip/alerts"])
        fields = len(w.probe.records["/left/friction/field"])
    sources = set(remapped)
    assert sources == {SlipAlert.SOURCE_MODEL, SlipAlert.SOURCE_FUSED}, sources
    assert not original
    assert fields, "the fields are not remapped"
    assert "executor_scheduling" in status, status


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"      # a zombie has ended


@pytest.mark.skipif(not BAGS[0].exists(), reason="committed bag missing")
def test_model_process_that_ends_is_reported_with_its_exit_code(tmp_path: Path) -> None:
    """A model process that ends by itself (SIGTERM: it shuts down, closing its link before it
    exits) is reported with its exit code once reaped, not killed in its grace; the chain goes
    on with the models inline."""
    from shoe_floor_ros.ros.livegraph import LiveGraph, child_pids

    with _Watch({"/left/friction/field": lambda m: m.valid}) as w:
        def chain_state() -> str:
            return w.status("alert_chain: alert chain").get("model_process", "")

        with LiveGraph(tmp_path, "left", "soap", fused=True,
                       chain_params={"model_process": True}) as g:
            assert w.spin_until(lambda: chain_state().startswith("process"), 60), chain_state()
            (pid,) = child_pids(g.procs["/left/alert_chain"].pid)
            # ended while inputs stream, so the reader sees its link close before it exits
            # (either order is reported with the exit code)
            timer = threading.Timer(0.5, os.kill, (pid, signal.SIGTERM))
            timer.start()
            g.replay(f"bag:{BAGS[0]}", 100.0, 2.0, w.spin_once, lambda: w.probe.last_ns)
            timer.join()
            assert w.spin_until(lambda: "exited with code" in chain_state(), 30), chain_state()
            g.check_alive()
        state = chain_state()
        fields = len(w.probe.records["/left/friction/field"])
    assert re.fullmatch(r"inline \(model process (closed its link, )?exited with code -?\d+\)",
                        state), state
    assert fields, "no fields inline after the model process died"


def test_model_process_ends_with_the_node(tmp_path: Path) -> None:
    """Stopping the node (SIGTERM from the launcher) ends its model process too: none is left."""
    from shoe_floor_ros.ros.livegraph import LiveGraph, child_pids

    with LiveGraph(tmp_path, "left", "soap", fused=True, chain_params={"model_process": True}) as g:
        node = g.procs["/left/alert_chain"]
        deadline = time.monotonic() + 60
        while not child_pids(node.pid) and time.monotonic() < deadline:
            g.check_alive()
            time.sleep(0.05)    # polling /proc for the process the node starts
        children = child_pids(node.pid)
        assert children, "alert_chain started no model process"
    deadline = time.monotonic() + 15
    while any(_alive(c) for c in children) and time.monotonic() < deadline:
        time.sleep(0.05)        # polling /proc: the model process exits at the end of its input
    assert not any(_alive(c) for c in children), f"model process {children} outlived its node"
