"""Live mode: an rclpy node subscribes (raw CDR, no decode) to every topic of the contract
(:mod:`shoe_floor_ros.topics`) for the given feet and hands each message to the hub; a timer
ticks the hub's frame renderer. QoS per topic from the contract, so the viewer matches every
publisher as any node of the graph does.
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

    def _on_raw(self, topic: str, msgtype: str, data: bytes) -> None:
        self.hub.on_message(topic, msgtype, data, time.time_ns())
