"""A measuring subscriber: records the host receive time of every message on chosen topics.

Used by the latency benchmark and the demo; receive time is ``time.time_ns()`` (the host clock
the stamps are on, docs/topics.md "Clocks"), read first thing in the callback.
"""

from __future__ import annotations

import functools
import time
from collections import defaultdict
from collections.abc import Callable
from typing import Any

from rclpy.node import Node

from shoe_floor_ros.ros.msgtypes import message_class
from shoe_floor_ros.ros.qos import for_topic
from shoe_floor_ros.topics import topic as contract


class Probe(Node):
    """Subscribes to ``topics`` (contract names); ``records[topic]`` = [(recv_ns, extract(msg))]."""

    def __init__(self, topics: dict[str, Callable[[Any], Any]], node_name: str = "shoe_floor_probe") -> None:
        super().__init__(node_name)
        self.records: dict[str, list[tuple[int, Any]]] = defaultdict(list)
        self.last_ns = time.time_ns()
        self._subs = []
        for name, extract in topics.items():
            cls = message_class(contract(name).msgtype)
            self._subs.append(self.create_subscription(
                cls, name, functools.partial(self._on, name, extract), for_topic(name)))

    def _on(self, name: str, extract: Callable[[Any], Any], msg: Any) -> None:
        now = time.time_ns()
        self.records[name].append((now, extract(msg)))
        self.last_ns = now

    def matched(self) -> bool:
        """Every subscribed topic has at least one publisher."""
        return all(self.count_publishers(s.topic_name) > 0 for s in self._subs)
