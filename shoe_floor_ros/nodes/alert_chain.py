"""alert_chain: the fused low-latency alert chain of one foot (docs/latency.md).

One process, one reader thread, receives both F/T sensors (shoe protocol) and the PSECR array over
UDP, decodes them (:class:`FtDriverCore`, :class:`PsecrReaderCore`) and runs pressure, friction,
slip alerts and RCOF in the same call (:class:`~shoe_floor_ros.processors.alert_chain.AlertChainCore`): no
DDS hop, no executor wake-up and no message conversion between the datagram and the alert. What a
total wrench decides alone (RCOF and the fused slip detector) is published before the pressure and
friction models run on it; the alerts (``slip/alerts``, ``rcof/alerts``) of each step are
published before anything else it produced; then, in the same thread, every
topic the separate nodes publish (``ft/*``, ``psecr/readings``, ``pressure/field``,
``friction/field``, ``rcof/state``, ``gait/*``), so recording and other subscribers see the same
graph, and ``/floor/condition`` (latched) as the slip predictor and RCOF monitor do. The camera's
``contact/contour`` and ``contact/dots`` and live parameter changes (the slip predictor's and
RCOF monitor's ``LIVE_PARAMETERS`` under ``chain.slip.`` / ``chain.rcof.``) are taken on the
executor thread and handed to the reader thread through a lock-free queue.

With ``model_process`` the pressure and friction models (and the model's slip alerts, and the
``pressure/field`` / ``friction/field`` topics) run in a process of their own,
:mod:`shoe_floor_ros.nodes.alert_chain_models`, started by this node and fed every model input in
arrival order through a socket the reader never waits on
(:mod:`shoe_floor_ros.processors.model_link`); the reader keeps RCOF and the fused detector, so
a long friction solve no longer holds up the datagrams behind it. If that process cannot start
or exits, the models run in the reader thread again (a warning, and ``model_process`` on
/diagnostics says so).

The reader thread runs under SCHED_FIFO ``rt_priority`` on ``rt_cpus`` (root or CAP_SYS_NICE;
without it a warning and normal scheduling); the model process's thread under
``model_rt_priority`` on ``model_cpus``. Parameters: ``ft.*`` (FtDriverConfig; shoe protocol
only), ``psecr.*`` (PsecrReaderConfig), ``pressure.*`` (PressureStreamConfig), ``slip.*``
(SlipPredictorConfig), ``rcof.*`` (RcofMonitorConfig), ``model_rate_hz``, ``rt_priority``,
``rt_cpus``, ``model_process``, ``model_rt_priority``, ``model_cpus``, ``model_start_timeout_s``,
``diagnostics_period_s``; the foot is the last namespace token unless ``foot`` is set.
``config/graph_fast.yaml`` is the graph (generated from ``config/graph.yaml`` by
``tools/gen_graph_fast.py``).
"""

from __future__ import annotations

import functools
import gc
import math
import selectors
import subprocess
import sys
import threading
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import rclpy
from rclpy.node import Node
from shoe_floor_msgs.msg import ContactContour, DotField

from shoe_floor_ros.config import ConfigError
from shoe_floor_ros.core.friction.predictor import SlipPredictorConfig
from shoe_floor_ros.core.ft.driver import FtDriverConfig, FtDriverCore
from shoe_floor_ros.core.interfaces import CalibratedPsecrFrame, Stamped, StampedWrench
from shoe_floor_ros.core.latency import StageStats
from shoe_floor_ros.core.psecr import protocol
from shoe_floor_ros.core.psecr.reader import PsecrReaderConfig, PsecrReaderCore
from shoe_floor_ros.core.rcof.monitor import RcofMonitorConfig
from shoe_floor_ros.io.udp import UdpEndpoint
from shoe_floor_ros.nodes.ft_driver import FtTopics
from shoe_floor_ros.nodes.psecr_reader import PsecrTopic
from shoe_floor_ros.processors.alert_chain import AlertChainCore, ChainConfig, ChainOutput
from shoe_floor_ros.processors.base import Processor
from shoe_floor_ros.processors.model_link import (
    READY,
    STALLED_S,
    Item,
    ModelFeed,
    ModelsInit,
    socket_pair,
)
from shoe_floor_ros.ros.diagnostics import ERROR, OK, WARN, Diagnostics, Status, report_health
from shoe_floor_ros.ros.floor import FloorPublisher
from shoe_floor_ros.ros.msgtypes import message_class
from shoe_floor_ros.ros.params import declare_config
from shoe_floor_ros.ros.publish import publish_output
from shoe_floor_ros.ros.qos import for_topic
from shoe_floor_ros.ros.realtime import helper_executor_priority, set_thread_realtime
from shoe_floor_ros.ros.remaps import helper_ros_args
from shoe_floor_ros.ros.runner import run_node
from shoe_floor_ros.topics import topic as contract_topic

POLL_S = 0.01
GIL_SWITCH_S = 0.0005
#: a model process that closed its link has this long [s] to exit before it is killed
EXIT_GRACE_S = 2.0
CLOSED_LINK = "closed its link"
SENSOR_STREAM = {"forefoot": "fore", "hindfoot": "hind"}
# the node's own stages (the core adds pressure_compute, handoff, friction_compute, rcof_compute,
# fused_compute):
# decode = datagram arrival -> decoded sample; alert_publish = building + publishing one alert;
# publish_rest = every other topic of one datagram, after the alerts (off the alert's path)
# arrival_to_* = from the kernel receive time of the datagram that completed the sample (the
# chain cannot start earlier) to the alert / friction field / RCOF state being published
STAGES = ("decode", "alert_publish", "publish_rest", "arrival_to_alert", "arrival_to_field",
          "arrival_to_rcof_state")
ARRIVAL_STAGES = {"friction/field": "arrival_to_field", "rcof/state": "arrival_to_rcof_state"}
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
    rt_cpus: tuple[int, ...] = (-1,)   # CPUs of the reader and executor threads (-1 = any)
    # the executor thread (camera inputs, parameters, /diagnostics) under SCHED_FIFO too, below
    # the reader: holding the GIL it then cannot be preempted by other processes while the
    # reader waits for it (0 = normal scheduling)
    executor_rt_priority: int = 1
    # the pressure and friction models in a process of their own (nodes/alert_chain_models.py)
    model_process: bool = False
    model_rt_priority: int = 10        # its thread's SCHED_FIFO priority (below rt_priority)
    model_cpus: tuple[int, ...] = (-1,)  # its CPUs (-1 = any)
    model_start_timeout_s: float = 60.0  # to come up, else the models run in the reader thread
    diagnostics_period_s: float = 1.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.model_start_timeout_s) and self.model_start_timeout_s > 0):
            raise ValueError(f"model_start_timeout_s must be > 0, got {self.model_start_timeout_s}")
        if self.model_process and self.model_rt_priority > 0 and (
                self.rt_priority <= self.model_rt_priority):
            raise ValueError(f"model_rt_priority ({self.model_rt_priority}) must be below "
                             f"rt_priority ({self.rt_priority}; 0 = normal scheduling, then "
                             f"model_rt_priority must be 0 too): the reader goes first")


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
        self.core = AlertChainCore(self.cfg.chain, foot, live=True)
        lay = self.psecr.layout   # as a subscriber of psecr/readings reads it (msgconv.pressure)
        self._layout = (np.asarray(lay.x_m, dtype=float), np.asarray(lay.y_m, dtype=float),
                        np.asarray(lay.section_index, dtype=np.int64))
        self.ft_ep = UdpEndpoint(self.cfg.ft.bind_host, self.cfg.ft.listen_port,
                                 self.cfg.ft.allowed_sources, max_datagram_bytes=512)
        self.psecr_ep = UdpEndpoint(self.cfg.psecr.bind_host, self.cfg.psecr.listen_port,
                                    self.cfg.psecr.allowed_sources,
                                    max_datagram_bytes=protocol.frame_size(self.cfg.psecr.n_units) + 64)
        #: the model process (``model_process``): its socket feed and process, None = inline;
        #: ``models_state`` says which. Started (and waited for) before any publisher exists, so
        #: a subscriber that waits for this node's topics finds the chain ready to read.
        self.models: ModelFeed | None = None
        self.models_proc: subprocess.Popen[bytes] | None = None
        self.models_state = "inline"
        #: model processes still to reap, each with the time [monotonic s] it is killed by
        self._exited: list[tuple[subprocess.Popen[bytes], float]] = []
        try:
            if self.cfg.model_process:
                self._start_models()
            self._start()
        except BaseException:
            self._close_models()
            raise

    def _start(self) -> None:
        """The rest of the start-up, after the model process (if any) is up."""
        foot = self.foot
        groups = {"chain.slip.": self.cfg.chain.slip, "chain.rcof.": self.cfg.chain.rcof}
        self.floors = {prefix: FloorPublisher(self, kind, groups[prefix])
                       for prefix, kind, _ in FLOOR_GROUPS}
        # outputs: the same topics as ft_driver, psecr_reader and the pressure, slip and RCOF nodes
        self.ft_topics = FtTopics(self, tuple(self.ft.sensors), foot)
        self.psecr_topic = PsecrTopic(self, self.psecr, foot)
        self.pubs = {t: self.create_publisher(message_class(contract_topic(t).msgtype), t, for_topic(t))
                     for proc in self.core.processors for t in proc.outputs}
        # camera inputs and live parameter changes: taken on the executor, applied by the reader
        # thread between two datagrams (camera inputs bounded; a parameter change is never lost:
        # the parameter service has already written it into the config)
        self._inbox: deque[tuple[str, Any]] = deque(maxlen=256)
        self._changes: deque[dict[str, tuple[Any, Any]]] = deque()
        self.subs = [
            self.create_subscription(ContactContour, "contact/contour", self._on_contour,
                                     for_topic("contact/contour")),
            self.create_subscription(DotField, "contact/dots", self._on_dots, for_topic("contact/dots")),
        ]
        self.stages = StageStats(STAGES)
        # bounded rings: the executor thread's percentiles hold the GIL the reader thread needs
        self.alerts = 0
        self._alive = {"ft": False, "psecr": False}
        self._rx_ns = 0          # arrival of the datagram being handled (reader thread)
        self.scheduling = "starting"
        self.diag = Diagnostics(self, self.cfg.diagnostics_period_s, hardware_id=f"shoe_{foot}")
        self.diag.add("alert chain", self._diagnose)
        for proc in self.core.processors:
            self.diag.add(proc.diag_name, functools.partial(self._diagnose_processor, proc))
        # everything allocated so far out of the collector's reach: a full collection no longer
        # walks it (and stalls the reader thread)
        gc.collect()
        gc.freeze()
        # a thread waiting for the GIL asks for it after this long (CPython default 5 ms): the
        # reader thread then waits at most about this for the executor thread
        sys.setswitchinterval(GIL_SWITCH_S)
        self._stop = threading.Event()
        self._started = threading.Event()
        # this (the executor's) thread, then the reader thread it starts
        self.executor_scheduling = set_thread_realtime(self.cfg.executor_rt_priority,
                                                       self.cfg.rt_cpus, self.get_logger())
        self._thread = threading.Thread(target=self._run, name="alert_chain", daemon=True)
        self._thread.start()
        self._started.wait(5.0)
        print(f"[alert_chain] {self.get_fully_qualified_name()} foot={foot} ft on "
              f"{self.ft_ep.address[0]}:{self.ft_ep.port}, psecr on {self.psecr_ep.address[0]}:"
              f"{self.psecr_ep.port}, model_rate_hz={self.cfg.chain.model_rate_hz:g}, "
              f"models: {self.models_state}, "
              f"reader thread: {self.scheduling}; executor thread: {self.executor_scheduling}",
              flush=True)

    # --- executor thread: camera inputs, live parameters ----------------------------------------
    def _reconfigure(self, changed: dict) -> None:
        self._changes.append(changed)

    def _start_models(self) -> None:
        """Start the model process and wait for it; on failure the models stay inline."""
        log = self.get_logger()
        mine, theirs = socket_pair()
        helper = f"{self.get_name()}_models"
        cmd = [sys.executable, "-m", "shoe_floor_ros.nodes.alert_chain_models",
               "--fd", str(theirs.fileno()), "--name", helper, "--namespace", self.get_namespace(),
               *helper_ros_args(sys.argv, self.get_name(), helper,   # this node's remaps
                                self.get_fully_qualified_name())]
        try:     # its own session: a Ctrl-C of the graph reaches it through its input's end only
            proc = subprocess.Popen(cmd, pass_fds=(theirs.fileno(),), start_new_session=True)
        except OSError as exc:
            theirs.close()
            mine.close()
            self.models_state = f"inline (model process did not start: {exc})"
            log.error(self.models_state)
            return
        theirs.close()
        feed = ModelFeed(mine)
        executor_rt = helper_executor_priority(self.cfg.executor_rt_priority,
                                               self.cfg.model_rt_priority)
        feed.send_control(ModelsInit(self.cfg.chain, self.foot, self._layout,
                                     self.cfg.model_rt_priority, tuple(self.cfg.model_cpus),
                                     self.cfg.diagnostics_period_s, executor_rt))
        deadline = time.monotonic() + self.cfg.model_start_timeout_s
        ready = b""
        with selectors.DefaultSelector() as sel:
            sel.register(mine, selectors.EVENT_READ)
            while (not ready and proc.poll() is None and time.monotonic() < deadline
                   and rclpy.ok()):
                feed.flush()
                if sel.select(0.1):
                    try:
                        ready = mine.recv(1)
                    except BlockingIOError:
                        continue
                    if not ready:
                        break                      # closed: it exited
        if ready != READY:
            why = (f"exited with code {proc.poll()}" if proc.poll() is not None
                   else f"not up in {self.cfg.model_start_timeout_s:g} s")
            feed.close()
            proc.kill()
            proc.wait()
            self.models_state = f"inline (model process {why})"
            log.error(self.models_state)
            return
        self.models, self.models_proc = feed, proc
        self.models_state = f"process {proc.pid}"

    def _close_models(self) -> None:
        """Close the link (the model process exits at the end of its input) and reap it; kill
        it if it lingers. Called once the reader thread is gone (or never started)."""
        if self.models is not None:
            self.models.close()
            self.models = None
        procs = [p for p in (self.models_proc, *(p for p, _ in self._exited)) if p is not None]
        self.models_proc, self._exited = None, []
        for proc in procs:
            try:
                proc.wait(5.0)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()

    def _models_gone(self, why: str | None = None) -> None:
        """(Reader thread) The model process exited, closed its end or hung (``why``): the
        models run in the reader thread from now on, starting cold (the model process's stance
        state is lost; its alerts' sequence numbers start again). Never waits: a hung process
        is killed at once; one that closed its link is given :data:`EXIT_GRACE_S` to exit, its
        exit code reported when it is reaped (:meth:`_reap`), and killed after that."""
        assert self.models is not None and self.models_proc is not None
        proc = self.models_proc
        code = proc.poll()
        self.models.close()
        self.models, self.models_proc = None, None
        if code is None and why is not None:
            proc.kill()
        self._exited.append((proc, time.monotonic() + EXIT_GRACE_S))
        if code is not None:
            self.models_state = f"inline (model process exited with code {code})"
        else:
            self.models_state = f"inline (model process {why or CLOSED_LINK})"
        self.get_logger().error(f"{self.models_state}; models in the reader thread from now on")
        self.diag.publish()

    def _reap(self) -> None:
        """(Reader thread) Reap the exited model processes without waiting; a process that
        closed its link is reported with its exit code, or killed once its grace is over."""
        now = time.monotonic()
        left = []
        for proc, kill_at in self._exited:
            code = proc.poll()
            if code is None:
                if now > kill_at:
                    proc.kill()
                    kill_at = math.inf          # killed: reported as such once reaped
                left.append((proc, kill_at))
            elif self.models_state.endswith(f"{CLOSED_LINK})"):
                end = (f"killed after {EXIT_GRACE_S:g} s" if kill_at == math.inf
                       else f"exited with code {code}")
                self.models_state = f"inline (model process {CLOSED_LINK}, {end})"
                self.get_logger().error(self.models_state)
        self._exited = left

    def _on_contour(self, msg: ContactContour) -> None:
        value = self.core.pressure.decode("contact/contour", msg)   # malformed: counted there
        if value is not None:
            self._inbox.append(("contour", value))

    def _on_dots(self, msg: DotField) -> None:
        value = self.core.slip.decode("contact/dots", msg)
        if value is not None:
            self._inbox.append(("dots", value))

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
        while self._changes:
            self._inbox_change(self._changes.popleft())
        while self._inbox:
            kind, value = self._inbox.popleft()
            now = time.time_ns()
            models = self.models
            if models is not None:
                models.send(self._rx_ns, [(kind, value)])
            else:
                self._emit(self.core.add_dots(value, now) if kind == "dots"
                           else self.core.add_contour(value, now))

    def _inbox_change(self, changed: dict[str, tuple[Any, Any]]) -> None:
        """A live parameter change: to the processors it concerns (and the model process's)."""
        for prefix, floor in self.floors.items():
            rel = {k[len(prefix):]: v for k, v in changed.items() if k.startswith(prefix)}
            if rel:
                (self.core.slip if "slip" in prefix else self.core.rcof).reconfigure(rel)
                models = self.models
                if models is not None and "slip" in prefix:
                    models.send_control((self._rx_ns, [("reconfigure", rel)]))
                floor.changed(rel)

    def _on_ft(self, data: bytes, receive_ns: int) -> None:
        reading, total = self.ft.process(data, receive_ns)
        if reading is None:
            return
        now = time.time_ns()
        self.stages.add_ns("decode", now - receive_ns)
        sensor = (SENSOR_STREAM[reading.sensor], StampedWrench(reading.stamp_ns, *reading.wrench))
        models = self.models
        handed: list[Item] = []
        if models is not None:
            handed.append(("sensor", *sensor))
        else:
            self._emit(self.core.add_sensor(*sensor, now))
        t0 = time.perf_counter_ns()
        self.ft_topics.publish(reading)
        self.stages.add_ns("publish_rest", time.perf_counter_ns() - t0)
        if total is not None:
            w = StampedWrench(total.stamp_ns, *total.wrench)
            # RCOF first (cheap), then the models this sample may complete
            self._emit(self.core.add_total_alerts(w, time.time_ns()))
            if models is not None:
                handed.append(("total", w))
            else:
                self._emit(self.core.add_total_models(w, time.time_ns()))
        if models is not None:
            models.send(receive_ns, handed)
        if total is not None:
            self.ft_topics.publish_total(total)

    def _on_psecr(self, data: bytes, receive_ns: int) -> None:
        o = self.psecr.process(data, receive_ns)
        if o is None:
            return
        now = time.time_ns()
        self.stages.add_ns("decode", now - receive_ns)
        if self.models is None:
            frame = CalibratedPsecrFrame(o.force_n, o.status, *self._layout)
            self._emit(self.core.add_psecr(Stamped(o.stamp_ns, frame), now))
        elif self.core.psecr_due(o.stamp_ns):     # the layout went once, at start-up
            self.models.send(receive_ns, [("psecr", o.stamp_ns, o.force_n, o.status)])
        t0 = time.perf_counter_ns()
        self.psecr_topic.publish(o)
        self.stages.add_ns("publish_rest", time.perf_counter_ns() - t0)

    def _publish(self, topic: str, value: Any, proc: Processor) -> int:
        return publish_output(self.pubs[topic], proc, topic, value, "alert_chain")

    def _emit(self, out: ChainOutput) -> None:
        """Alerts first, then the rest of what one input produced."""
        for topic, value, proc in out.alerts:
            t0 = time.perf_counter_ns()
            now = self._publish(topic, value, proc)
            self.stages.add_ns("alert_publish", time.perf_counter_ns() - t0)
            self.stages.add_ns("arrival_to_alert", now - self._rx_ns)
            self.alerts += 1
        if not out.rest:
            return
        t0 = time.perf_counter_ns()
        for topic, value, proc in out.rest:
            now = self._publish(topic, value, proc)
            if topic in ARRIVAL_STAGES:
                self.stages.add_ns(ARRIVAL_STAGES[topic], time.time_ns() - self._rx_ns)
        self.stages.add_ns("publish_rest", time.perf_counter_ns() - t0)

    def _housekeeping(self, now_ns: int) -> None:
        if self.models is not None:
            self.models.flush()
            if self.models.closed or (self.models_proc is not None
                                      and self.models_proc.poll() is not None):
                self._models_gone()
            elif self.models.oldest_age_s() > STALLED_S:     # alive but no longer reading
                self._models_gone(f"stopped reading its input for {STALLED_S:g} s; killed")
        if self._exited:
            self._reap()
        alive = {"ft": not all(self.ft.stale(s, now_ns) for s in self.ft.sensors),
                 "psecr": not self.psecr.stale(now_ns)}
        if alive != self._alive:
            self._alive = alive
            self.diag.publish()

    # --- diagnostics -----------------------------------------------------------------------------
    def _diagnose(self, st: Status) -> None:
        for s, ss in self.ft.sensors.items():
            st.set(f"ft_{s}_published", ss.published)
            st.set(f"ft_{s}_lost", ss.seq.lost)
        st.set("ft_malformed", sum(self.ft.malformed.values()))
        st.set("psecr_published", self.psecr.published)
        st.set("psecr_lost", self.psecr.seq.lost)
        st.set("psecr_malformed", sum(self.psecr.malformed.values()))
        st.set("decimated_frames", self.core.decimated)
        st.set("model_process", self.models_state)
        models = self.models            # the reader thread may drop it meanwhile
        if models is not None:
            st.set("model_inputs_sent", models.sent)
            st.set("model_inputs_dropped", models.dropped)
            st.set("model_link_pending_bytes", models.pending_bytes)
            if models.dropped:
                st.worst(WARN, f"{models.dropped} model inputs dropped: the model process "
                               "does not keep up")
        elif self.cfg.model_process:
            st.worst(WARN, f"models {self.models_state}")
        st.set("alerts", self.alerts)
        st.set("scheduling", self.scheduling)
        st.set("executor_scheduling", self.executor_scheduling)
        for stage_stats in (self.stages, self.core.stages):
            for k, v in stage_stats.summary().items():
                st.set(k, v)
        now = time.time_ns()
        stale = [n for n, ok in (("ft", not all(self.ft.stale(s, now) for s in self.ft.sensors)),
                                 ("psecr", not self.psecr.stale(now))) if not ok]
        if stale:
            st.worst(ERROR, f"no data from {', '.join(stale)}")
        elif st.level == OK:
            st.message = f"streaming; reader thread {self.scheduling}; models {self.models_state}"

    def _diagnose_processor(self, proc: Processor, st: Status) -> None:
        if self.models is not None and proc is self.core.pressure:
            st.message = "in the model process (alert_chain_models)"
            return
        if self.models is not None and proc is self.core.slip:
            # the friction model's counters come from the model process; here, the fused
            # detector (not a row of zeros for a model that does not run here)
            st.message = "friction model in the model process (alert_chain_models); fused here"
            report_health(st, self.core.slip.fused_health())
            return
        report_health(st, proc.health())

    def close(self) -> None:
        self._stop.set()
        self._thread.join(2.0)
        if self._thread.is_alive():     # the model process ends with this process (its input)
            self.get_logger().warning("reader thread did not stop in 2 s")
            return
        self._close_models()
        self.ft_ep.close()
        self.psecr_ep.close()


NODE_CLASS = AlertChain


def main() -> int:
    return run_node(AlertChain)


if __name__ == "__main__":
    raise SystemExit(main())
