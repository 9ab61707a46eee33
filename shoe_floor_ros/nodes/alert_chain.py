"""alert_chain: the fused low-latency alert chain of one foot (issue 13, docs/latency.md).

One process, one reader thread, receives both F/T sensors (shoe protocol) and the PSECR array over
UDP, decodes them (:class:`FtDriverCore`, :class:`PsecrReaderCore`) and runs pressure, friction,
slip alerts and RCOF in the same call (:class:`~shoe_floor_ros.core.chain.AlertChainCore`): no
DDS hop, no executor wake-up and no message conversion between the datagram and the alert. The
alerts (``slip/alerts``, ``rcof/alerts``) are published first; then, in the same thread, every
topic the separate nodes publish (``ft/*``, ``psecr/readings``, ``pressure/field``,
``friction/field``, ``rcof/state``, ``gait/*``), so recording and other subscribers see the same
graph, and ``/floor/condition`` (latched) as the slip predictor and RCOF monitor do. The camera's
``contact/contour`` and ``contact/dots`` and live parameter changes (the slip predictor's and
RCOF monitor's ``LIVE_PARAMETERS`` under ``chain.slip.`` / ``chain.rcof.``) are taken on the
executor thread and handed to the reader thread through a lock-free queue.

The reader thread runs under SCHED_FIFO ``rt_priority`` on ``rt_cpus`` (root or CAP_SYS_NICE;
without it a warning and normal scheduling). Parameters: ``ft.*`` (FtDriverConfig; shoe protocol
only), ``psecr.*`` (PsecrReaderConfig), ``pressure.*`` (PressureStreamConfig), ``slip.*``
(SlipPredictorConfig), ``rcof.*`` (RcofMonitorConfig), ``model_rate_hz``, ``rt_priority``,
``rt_cpus``, ``diagnostics_period_s``; the foot is the last namespace token unless ``foot`` is
set. ``config/graph_fast.yaml`` is the graph (generated from ``config/graph.yaml`` by
``tools/gen_graph_fast.py``).
"""

from __future__ import annotations

import gc
import selectors
import sys
import threading
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from rclpy.node import Node
from shoe_floor_msgs.msg import ContactContour, DotField, FrictionField, PressureField, SlipAlert

from shoe_floor_ros.config import ConfigError
from shoe_floor_ros.core.chain import AlertChainCore, ChainConfig, ChainOutput
from shoe_floor_ros.core.contour import ContactPolygon
from shoe_floor_ros.core.friction.predictor import SlipPredictorConfig
from shoe_floor_ros.core.ft.driver import FtDriverConfig, FtDriverCore
from shoe_floor_ros.core.latency import LatencyStats, StageStats
from shoe_floor_ros.core.pressure.estimator import PsecrFrame
from shoe_floor_ros.core.psecr import protocol
from shoe_floor_ros.core.psecr.reader import PsecrReaderConfig, PsecrReaderCore
from shoe_floor_ros.core.rcof.monitor import MonitorOutput, RcofMonitorConfig
from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.io.udp import UdpEndpoint
from shoe_floor_ros.msgconv.friction import (
    build_friction_field,
    build_slip_alert,
    rclpy_friction_types,
    vision_slip_fraction,
)
from shoe_floor_ros.msgconv.pressure import build_pressure_field, polygon_from_contour, rclpy_pressure_types
from shoe_floor_ros.nodes.ft_driver import FtTopics
from shoe_floor_ros.nodes.psecr_reader import PsecrTopic
from shoe_floor_ros.nodes.rcof_monitor import RcofTopics
from shoe_floor_ros.ros.diagnostics import ERROR, WARN, Diagnostics, Status
from shoe_floor_ros.ros.floor import FloorPublisher
from shoe_floor_ros.ros.malformed import DECODE_ERRORS, MalformedInput
from shoe_floor_ros.ros.params import declare_config
from shoe_floor_ros.ros.qos import for_topic
from shoe_floor_ros.ros.realtime import set_thread_realtime
from shoe_floor_ros.ros.runner import run_node

POLL_S = 0.01
RING = 8192             # values kept per latency statistic
GIL_SWITCH_S = 0.0005
SENSOR_STREAM = {"forefoot": "fore", "hindfoot": "hind"}
# the node's own stages (the core adds pressure_compute, handoff, friction_compute, rcof_compute):
# decode = datagram arrival -> decoded sample; alert_publish = building + publishing one alert;
# publish_rest = every other topic of one datagram, after the alerts (off the alert's path)
# arrival_to_* = from the kernel receive time of the datagram that completed the sample (the
# chain cannot start earlier) to the alert / friction field / RCOF state being published
STAGES = ("decode", "alert_publish", "publish_rest", "arrival_to_alert", "arrival_to_field",
          "arrival_to_rcof_state")
# live parameters: those of the slip predictor and the RCOF monitor (the floor's COF among them)
FLOOR_GROUPS = (("chain.slip.", "slip_predictor", SlipPredictorConfig),
                ("chain.rcof.", "rcof_monitor", RcofMonitorConfig))
LIVE = tuple(prefix + n for prefix, _, cls in FLOOR_GROUPS for n in cls.LIVE_PARAMETERS)


@dataclass
class AlertChainConfig:
    foot: str = ""                     # "" = from the namespace
    ft: FtDriverConfig = field(default_factory=FtDriverConfig)
    psecr: PsecrReaderConfig = field(default_factory=PsecrReaderConfig)
    chain: ChainConfig = field(default_factory=ChainConfig)
    rt_priority: int = 20              # SCHED_FIFO priority of the reader thread (0 = normal)
    rt_cpus: tuple[int, ...] = (-1,)   # CPUs of the reader thread (-1 = any)
    diagnostics_period_s: float = 1.0


class AlertChain(Node):
    def __init__(self, node_name: str = "alert_chain", namespace: str = "") -> None:
        super().__init__(node_name, namespace=namespace)
        self.cfg = declare_config(self, AlertChainConfig, live=LIVE, on_change=self._reconfigure)
        ns_foot = self.get_namespace().strip("/").split("/")[-1]
        foot = self.cfg.foot or (ns_foot if ns_foot in ("left", "right") else "left")
        self.foot = foot
        self.cfg.ft.foot = self.cfg.psecr.foot = self.cfg.chain.slip.foot = foot
        if self.cfg.ft.protocol != "shoe":
            raise ConfigError(f"node {self.get_fully_qualified_name()}: ft.protocol must be 'shoe' "
                              f"(one datagram stream for both sensors), got {self.cfg.ft.protocol!r}")
        try:
            self.ft = FtDriverCore(self.cfg.ft)
            self.psecr = PsecrReaderCore(self.cfg.psecr)
        except (ValueError, OSError, KeyError) as exc:
            raise ConfigError(f"node {self.get_fully_qualified_name()}: {exc}") from None
        self.core = AlertChainCore(self.cfg.chain)
        self.core.warm_up()
        groups = {"chain.slip.": self.cfg.chain.slip, "chain.rcof.": self.cfg.chain.rcof}
        self.floors = {prefix: FloorPublisher(self, kind, groups[prefix])
                       for prefix, kind, _ in FLOOR_GROUPS}
        lay = self.psecr.layout   # as a subscriber of psecr/readings reads it (msgconv.pressure)
        self._layout = (np.asarray(lay.x_m, dtype=float), np.asarray(lay.y_m, dtype=float),
                        np.asarray(lay.section_index, dtype=np.int64))
        self.ptypes, self.ftypes = rclpy_pressure_types(), rclpy_friction_types()
        self.bad = MalformedInput(self.get_logger())
        # outputs: the same topics as ft_driver, psecr_reader, pressure_estimator, slip_predictor
        # and rcof_monitor
        self.ft_topics = FtTopics(self, tuple(self.ft.sensors), foot)
        self.psecr_topic = PsecrTopic(self, self.psecr, foot)
        self.rcof_topics = RcofTopics(self, foot, self.core.rcof)
        self.pub_pressure = self.create_publisher(PressureField, "pressure/field",
                                                  for_topic("pressure/field"))
        self.pub_friction = self.create_publisher(FrictionField, "friction/field",
                                                  for_topic("friction/field"))
        self.pub_alert = self.create_publisher(SlipAlert, "slip/alerts", for_topic("slip/alerts"))
        # camera inputs and live parameter changes: taken on the executor, applied by the reader
        # thread between two datagrams
        self._inbox: deque[tuple[str, int, Any]] = deque(maxlen=256)
        self.subs = [
            self.create_subscription(ContactContour, "contact/contour", self._on_contour,
                                     for_topic("contact/contour")),
            self.create_subscription(DotField, "contact/dots", self._on_dots, for_topic("contact/dots")),
        ]
        self.stages = StageStats(STAGES)
        # bounded rings: the executor thread's percentiles hold the GIL the reader thread needs
        self.field_latency, self.alert_latency, self.state_latency = (
            LatencyStats(RING), LatencyStats(RING), LatencyStats(RING))
        self.alerts = 0
        self.ft_ep = UdpEndpoint(self.cfg.ft.bind_host, self.cfg.ft.listen_port,
                                 self.cfg.ft.allowed_sources, max_datagram_bytes=512)
        self.psecr_ep = UdpEndpoint(self.cfg.psecr.bind_host, self.cfg.psecr.listen_port,
                                    self.cfg.psecr.allowed_sources,
                                    max_datagram_bytes=protocol.frame_size(self.cfg.psecr.n_units) + 64)
        self._alive = {"ft": False, "psecr": False}
        self._rx_ns = 0          # arrival of the datagram being handled (reader thread)
        self.scheduling = "starting"
        self.diag = Diagnostics(self, self.cfg.diagnostics_period_s, hardware_id=f"shoe_{foot}")
        self.diag.add("alert chain", self._diagnose)
        # everything allocated so far out of the collector's reach: a full collection no longer
        # walks it (and stalls the reader thread)
        gc.collect()
        gc.freeze()
        # a thread waiting for the GIL asks for it after this long (CPython default 5 ms): the
        # reader thread then waits at most about this for the executor thread
        sys.setswitchinterval(GIL_SWITCH_S)
        self._stop = threading.Event()
        self._started = threading.Event()
        self._thread = threading.Thread(target=self._run, name="alert_chain", daemon=True)
        self._thread.start()
        self._started.wait(5.0)
        print(f"[alert_chain] {self.get_fully_qualified_name()} foot={foot} ft on "
              f"{self.ft_ep.address[0]}:{self.ft_ep.port}, psecr on {self.psecr_ep.address[0]}:"
              f"{self.psecr_ep.port}, model_rate_hz={self.cfg.chain.model_rate_hz:g}, "
              f"reader thread: {self.scheduling}", flush=True)

    # --- executor thread: camera inputs, live parameters ----------------------------------------
    def _reconfigure(self, changed: dict) -> None:
        self._inbox.append(("reconfigure", 0, changed))

    def _on_contour(self, msg: ContactContour) -> None:
        try:
            self._inbox.append(("contour", stamp_to_ns(msg.header.stamp), polygon_from_contour(msg)))
        except DECODE_ERRORS as exc:
            self.bad.drop("contact/contour", exc)

    def _on_dots(self, msg: DotField) -> None:
        try:
            self._inbox.append(("dots", stamp_to_ns(msg.header.stamp), vision_slip_fraction(msg)))
        except DECODE_ERRORS as exc:
            self.bad.drop("contact/dots", exc)

    # --- reader thread -------------------------------------------------------------------------
    def _run(self) -> None:
        self.scheduling = set_thread_realtime(self.cfg.rt_priority, self.cfg.rt_cpus, self.get_logger())
        self._started.set()
        sel = selectors.DefaultSelector()
        sel.register(self.ft_ep.fileno(), selectors.EVENT_READ, "ft")
        sel.register(self.psecr_ep.fileno(), selectors.EVENT_READ, "psecr")
        while not self._stop.is_set():
            for key, _ in sel.select(POLL_S):
                ep = self.ft_ep if key.data == "ft" else self.psecr_ep
                for dg in ep.read_all():
                    self._inbox_inputs()
                    self._rx_ns = dg.receive_ns
                    if key.data == "ft":
                        self._on_ft(dg.data, dg.receive_ns)
                    else:
                        self._on_psecr(dg.data, dg.receive_ns)
            self._rx_ns = time.time_ns()
            self._inbox_inputs()
            self._housekeeping(self._rx_ns)
        sel.close()

    def _inbox_inputs(self) -> None:
        while self._inbox:
            kind, stamp, value = self._inbox.popleft()
            if kind == "dots":
                self.core.add_vision(stamp, value)
            elif kind == "reconfigure":
                self.core.slip.reconfigure()
                self.core.rcof.reconfigure()
                for prefix, floor in self.floors.items():
                    floor.changed({k[len(prefix):]: v for k, v in value.items() if k.startswith(prefix)})
            else:
                poly: ContactPolygon = value
                self._emit(self.core.add_contour(stamp, poly))

    def _on_ft(self, data: bytes, receive_ns: int) -> None:
        reading, total = self.ft.process(data, receive_ns)
        if reading is None:
            return
        self.stages.add_ns("decode", time.time_ns() - receive_ns)
        out = self.core.add_sensor(SENSOR_STREAM[reading.sensor], reading.stamp_ns, reading.wrench)
        self._emit(out)
        t0 = time.perf_counter_ns()
        self.ft_topics.publish(reading)
        self.stages.add_ns("publish_rest", time.perf_counter_ns() - t0)
        if total is not None:
            # RCOF first (cheap), then the models this sample may complete
            self._rcof(self.core.add_total_rcof(total.stamp_ns, total.wrench), total.stamp_ns)
            self._emit(self.core.add_total_models(total.stamp_ns, total.wrench))
            self.ft_topics.publish_total(total)

    def _on_psecr(self, data: bytes, receive_ns: int) -> None:
        o = self.psecr.process(data, receive_ns)
        if o is None:
            return
        self.stages.add_ns("decode", time.time_ns() - receive_ns)
        frame = PsecrFrame(o.force_n, o.status, *self._layout)
        self._emit(self.core.add_psecr(o.stamp_ns, frame))
        t0 = time.perf_counter_ns()
        self.psecr_topic.publish(o)
        self.stages.add_ns("publish_rest", time.perf_counter_ns() - t0)

    def _rcof(self, r: MonitorOutput, stamp_ns: int) -> None:
        """RCOF alert, then state, gait events and steps of one total wrench."""
        self.rcof_topics.publish_alert(r, stamp_ns, time.time_ns())
        state_ns = self.rcof_topics.publish(r, stamp_ns, self.core.rcof_t0_ns or 0,
                                            self.get_clock().now, alert=False)
        if state_ns:
            self.state_latency.add(stamp_ns, state_ns)
            self.stages.add_ns("arrival_to_rcof_state", state_ns - self._rx_ns)

    def _emit(self, out: ChainOutput) -> None:
        """Slip alerts first, then the rest of what one input produced."""
        for a in out.alerts:
            t0 = time.perf_counter_ns()
            now = time.time_ns()
            self.pub_alert.publish(build_slip_alert(self.ftypes, a, now, f"shoe_{self.foot}"))
            self.stages.add_ns("alert_publish", time.perf_counter_ns() - t0)
            self.stages.add_ns("arrival_to_alert", now - self._rx_ns)
            self.alert_latency.add(a.decided_ns or a.stamp_ns, now)
            self.alerts += 1
        if not (out.pressure or out.friction):
            return
        t0 = time.perf_counter_ns()
        for stamp, est in out.pressure:
            self.pub_pressure.publish(build_pressure_field(self.ptypes, est, stamp, f"{self.foot}_contact"))
        for f in out.friction:
            self.pub_friction.publish(build_friction_field(
                self.ftypes, f.result, f.stamp_ns, f"{self.foot}_contact",
                None if f.field is None else f.field.grid))
            now = time.time_ns()
            self.field_latency.add(f.stamp_ns, now)
            self.stages.add_ns("arrival_to_field", now - self._rx_ns)
        self.stages.add_ns("publish_rest", time.perf_counter_ns() - t0)
        for a in out.alerts:
            print(f"[alert_chain] {self.foot} {a.type} source={a.source_name} seq={a.sequence} "
                  f"trigger={a.stamp_ns / 1e9:.6f}", flush=True)

    def _housekeeping(self, now_ns: int) -> None:
        alive = {"ft": not all(self.ft.stale(s, now_ns) for s in self.ft.sensors),
                 "psecr": not self.psecr.stale(now_ns)}
        if alive != self._alive:
            self._alive = alive
            self.diag.publish()

    # --- diagnostics -----------------------------------------------------------------------------
    def _diagnose(self, st: Status) -> None:
        c = self.core
        for s, ss in self.ft.sensors.items():
            st.set(f"ft_{s}_published", ss.published)
            st.set(f"ft_{s}_lost", ss.seq.lost)
        st.set("ft_malformed", sum(self.ft.malformed.values()))
        st.set("psecr_published", self.psecr.published)
        st.set("psecr_lost", self.psecr.seq.lost)
        st.set("psecr_malformed", sum(self.psecr.malformed.values()))
        for k, v in c.pressure.counters().items():
            st.set(f"pressure_{k}", v)
        sc = c.slip.counters
        for k in ("frames", "solved", "no_contact", "bad_input", "unconverged"):
            st.set(f"slip_{k}", getattr(sc, k))
        st.set("unpaired_dropped", c.pairer.dropped)
        st.set("decimated_frames", c.decimated)
        st.set("alerts", self.alerts)
        st.set("malformed", self.bad.count)
        st.set("scheduling", self.scheduling)
        for prefix, stats in (("field_", self.field_latency), ("alert_", self.alert_latency),
                              ("state_", self.state_latency)):
            for k, v in stats.summary().items():
                st.set(prefix + k, v)
        for stage_stats in (self.stages, c.stages):
            for k, v in stage_stats.summary().items():
                st.set(k, v)
        now = time.time_ns()
        stale = [n for n, ok in (("ft", not all(self.ft.stale(s, now) for s in self.ft.sensors)),
                                 ("psecr", not self.psecr.stale(now))) if not ok]
        if stale:
            st.worst(ERROR, f"no data from {', '.join(stale)}")
        elif sc.bad_input or self.bad.count or sc.unconverged or c.pairer.dropped:
            st.worst(WARN, f"{sc.bad_input} bad input ({sc.last_error}), {self.bad.count} malformed, "
                           f"{sc.unconverged} unconverged, {c.pairer.dropped} unpaired")
        else:
            st.message = f"streaming; reader thread {self.scheduling}"

    def close(self) -> None:
        self._stop.set()
        self._thread.join(2.0)
        self.ft_ep.close()
        self.psecr_ep.close()


NODE_CLASS = AlertChain


def main() -> int:
    return run_node(AlertChain)


if __name__ == "__main__":
    raise SystemExit(main())
