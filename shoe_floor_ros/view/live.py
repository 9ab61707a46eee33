"""Live mode: an rclpy node subscribes (raw CDR, no decode) to every topic of the contract
(:mod:`shoe_floor_ros.topics`) for the given feet and hands each message to the hub; a timer
ticks the hub's frame renderer. QoS per topic from the contract, so the viewer matches every
publisher as any node of the graph does. Logs each subscription's matched-publisher count when it
changes (``[view] /left/rcof/state matched 1 publisher(s)``: tools and tests wait on it before
streaming, since a best-effort or volatile sample sent before the viewer matched is lost to it).
"""

from __future__ import annotations

import functools
import sys
import time

from rclpy.node import Node

from shoe_floor_ros.ros.msgtypes import message_class
from shoe_floor_ros.ros.qos import profile
from shoe_floor_ros.topics import all_resolved
from shoe_floor_ros.view.hub import ViewHub


class ViewNode(Node):
    def __init__(self, hub: ViewHub, feet: tuple[str, ...], node_name: str = "shoe_floor_view") -> None:
        super().__init__(node_name)
        self.hub = hub
        self.subs: dict[str, object] = {}
        for name, t in all_resolved(feet).items():
            try:
                cls = message_class(t.msgtype)
            except ValueError as exc:   # e.g. an interface not built into this install
                print(f"[view] not subscribing {name}: {exc}", file=sys.stderr, flush=True)
                continue
            self.subs[name] = self.create_subscription(
                cls, name, functools.partial(self._on_raw, name, t.msgtype), profile(t.qos), raw=True)
        self.timer = self.create_timer(hub.period_s / 2, self.hub.tick)
        self._matched = {name: 0 for name in self.subs}
        self._match_timer = self.create_timer(0.1, self._report_matches)

    def _report_matches(self) -> None:
        for name, sub in self.subs.items():
            n = sub.get_publisher_count()  # type: ignore[attr-defined]
            if n != self._matched[name]:
                self._matched[name] = n
                print(f"[view] {name} matched {n} publisher(s)", flush=True)

    def _on_raw(self, topic: str, msgtype: str, data: bytes) -> None:
        self.hub.on_message(topic, msgtype, data, time.time_ns())
