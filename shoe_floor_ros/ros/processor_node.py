"""The one rclpy adapter of every model processor (:mod:`shoe_floor_ros.processors`).

A model node is ``class XNode(ProcessorNode): processor_class = XProcessor``. This class declares
the processor's config dataclass as ROS parameters (:func:`~shoe_floor_ros.ros.params.declare_config`),
works out the foot (``foot`` parameter, else the namespace's last token, else ``left``), creates a
publisher per declared output and a subscription per declared input (names, types and QoS from
:mod:`shoe_floor_ros.topics`), and per message: decode (malformed: counted, the first few logged,
dropped) -> step -> encode with the publish time -> publish. Counters go to ``/diagnostics``.
Live parameter changes (the config class's ``LIVE_PARAMETERS``, :mod:`shoe_floor_ros.ros.params`)
reach :meth:`Processor.reconfigure`; a node whose config holds the floor's COF publishes it on
``/floor/condition`` at start-up and after a change (:mod:`shoe_floor_ros.ros.floor`).
"""

from __future__ import annotations

import dataclasses
import functools
import time
from typing import Any, ClassVar

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import QoSProfile

from shoe_floor_ros.core.friction.floors import FLOOR_PARAMETERS
from shoe_floor_ros.core.latency import StageStats
from shoe_floor_ros.processors.base import Processor, resolve_foot
from shoe_floor_ros.ros.diagnostics import Diagnostics, Status, report_health
from shoe_floor_ros.ros.floor import FloorPublisher
from shoe_floor_ros.ros.msgtypes import message_class
from shoe_floor_ros.ros.params import READ_ONLY_TEXT, declare_config
from shoe_floor_ros.ros.qos import for_topic
from shoe_floor_ros.topics import topic as contract_topic

LOG_FIRST_MALFORMED = 5


def _short(topic: str) -> str:
    """``ft/total_wrench`` -> ``ft_total_wrench`` (stage names)."""
    return topic.strip("/").replace("/", "_")


class ProcessorNode(Node):
    """Generic node over one processor. Subclasses set ``processor_class`` (and may set
    ``config_class``: default the processor's)."""

    processor_class: ClassVar[type[Processor]]
    config_class: ClassVar[type | None] = None
    hardware_id: ClassVar[str] = "shoe_{foot}"
    diagnostics_period_s: ClassVar[float] = 0.5
    report_matches: ClassVar[bool] = False

    def __init__(self, node_name: str, namespace: str = "") -> None:
        super().__init__(node_name, namespace=namespace)
        cls = self.config_class or self.processor_class.config_class
        names = {f.name for f in dataclasses.fields(cls)}
        foot_param = "" if "foot" in names else self.declare_parameter("foot", "", ParameterDescriptor(
            read_only=True, description=READ_ONLY_TEXT)).value
        self.cfg: Any = declare_config(self, cls, on_change=self._reconfigure)
        foot = resolve_foot(str(getattr(self.cfg, "foot", "") or foot_param or ""),
                            self.get_namespace())
        self.proc = self.processor_class(self.cfg, foot, live=True)
        kind = self.proc.node_name
        self.floor = FloorPublisher(self, kind, self.cfg) if kind in FLOOR_PARAMETERS else None
        self.foot = self.proc.foot
        self.proc.on_malformed = self._log_malformed  # type: ignore[method-assign]
        self.proc.log = self._print
        self.pubs: dict[str, Publisher] = {
            t: self.create_publisher(message_class(contract_topic(t).msgtype), t, for_topic(t))
            for t in self.proc.outputs}
        # per-stage timing (/diagnostics stage_<name>_*): dds_hop_<input> = take time -
        # the writer's source timestamp (a two-argument callback gets rclpy's message info);
        # conversion_in / _out = decode / encode; compute = a processor step that produced
        # outputs (the model run: pressure estimate, friction solve, RCOF); input_wait =
        # the first input taken since the previous output -> the inputs complete (the pressure
        # synchroniser's and the slip pairer's wait); publish_<output>
        self.stages = StageStats((*(f"dds_hop_{_short(t)}" for t in self.proc.inputs),
                                  "conversion_in", "input_wait", "compute", "conversion_out",
                                  *(f"publish_{_short(t)}" for t in self.proc.outputs)))
        self._first_taken_ns: int | None = None
        self.subs = [self.create_subscription(
            message_class(contract_topic(t).msgtype), t, functools.partial(self._on_message, t),
            self._qos(t), raw=t in self.proc.raw_inputs) for t in self.proc.inputs]
        period = float(getattr(self.cfg, "diagnostics_period_s", self.diagnostics_period_s))
        self.diag = Diagnostics(self, period, hardware_id=self.hardware_id.format(foot=self.foot))
        self.diag.add(self.proc.diag_name, self._diagnose)
        if self.report_matches:
            self._matched = {t: 0 for t in self.pubs}
            self._match_timer = self.create_timer(0.1, self._report_matches)
        self._print(f"{self.get_fully_qualified_name()} {self.proc.banner()}")

    def _reconfigure(self, changed: dict[str, tuple[Any, Any]]) -> None:
        """After a live parameter change (``ros.params``): the processor takes it up, and the
        floor is republished if it changed."""
        self.proc.reconfigure(changed)
        if self.floor is not None:
            self.floor.changed(changed)

    def _qos(self, name: str) -> QoSProfile:
        qos = for_topic(name)
        depth = self.proc.queue_depth.get(name)
        if depth is None:
            return qos
        # contract QoS with a deeper local queue: a short stall then delays samples instead of
        # dropping them (depth does not affect matching)
        return QoSProfile(history=qos.history, depth=depth, reliability=qos.reliability,
                          durability=qos.durability)

    def _print(self, text: str) -> None:
        print(f"[{self.proc.node_name}] {text}", flush=True)

    def _log_malformed(self, topic: str, exc: Exception) -> None:
        if self.proc.malformed.count <= LOG_FIRST_MALFORMED:
            self.get_logger().warning(f"malformed {topic} message dropped: {exc}")

    def _on_message(self, topic: str, msg: Any, info: dict[str, int]) -> None:
        taken = time.time_ns()
        st = self.stages
        st.add_ns(f"dds_hop_{_short(topic)}", taken - info["source_timestamp"])
        limit = self.proc.max_queue_wait_s.get(topic)
        received = info["received_timestamp"]    # 0: not set by the transport, never stale
        if limit is not None and received > 0 and taken - received > limit * 1e9:
            self.proc.skip_stale(topic, (taken - received) / 1e9)
            return
        if self._first_taken_ns is None:
            self._first_taken_ns = taken
        value = self.proc.decode(topic, msg)
        st.add_ns("conversion_in", time.time_ns() - taken)
        t1 = time.perf_counter_ns()
        if value is None:
            return
        outputs = self.proc.step(topic, value, self._now_ns())
        t2 = time.perf_counter_ns()
        if not outputs:      # filed, waiting for its partners: no model run to time
            return
        st.add_ns("compute", t2 - t1)
        # the first input taken since the previous output waited this long for the others
        st.add_ns("input_wait", time.time_ns() - self._first_taken_ns - (t2 - t1))
        self._first_taken_ns = None
        for t, out in outputs:
            t3 = time.perf_counter_ns()
            m = self.proc.encode(t, out, self._now_ns())
            t4 = time.perf_counter_ns()
            self.pubs[t].publish(m)
            st.add_ns("conversion_out", t4 - t3)
            st.add_ns(f"publish_{_short(t)}", time.perf_counter_ns() - t4)
            line = self.proc.describe(t, out)
            if line:
                self._print(line)

    def _now_ns(self) -> int:
        return int(self.get_clock().now().nanoseconds)

    def _report_matches(self) -> None:
        """Log when the number of matched subscribers of an output changes (tools wait on it)."""
        for t, p in self.pubs.items():
            n = p.get_subscription_count()
            if n != self._matched[t]:
                self._matched[t] = n
                self._print(f"{p.topic_name} matched {n} subscriber(s)")

    def _diagnose(self, st: Status) -> None:
        report_health(st, self.proc.health())
        for k, v in self.stages.summary().items():
            st.set(k, v)

    def close(self) -> None:
        line = self.proc.close()
        if line:
            self._print(line)


__all__ = ["ProcessorNode"]
