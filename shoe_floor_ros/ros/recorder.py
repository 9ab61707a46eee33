"""``shoe-floor record``: the graph's topics into a rosbag2 MCAP bag (rosbag2 has no wheel).

Subscriptions are raw (CDR bytes are written as received, no decode). Topics are discovered
every 0.1 s; each subscription takes the publishers' reliability and durability (a reliable
subscriber would not match a best-effort publisher) with a deep keep-last queue so bursts are
not dropped. Log time = host receive time; header stamps inside the messages are untouched.

Crash safety, splitting and a full disk: see ``shoe_floor_ros.bag.writer`` and docs/recording.md.
The writer flushes on the message path and on the 0.1 s discovery timer (a quiet stream still
reaches the disk within ``flush_interval_s``); a write error (disk full) stops the recording
with one message and a bag readable up to its last flushed chunk.
"""

from __future__ import annotations

import functools
import sys
import time
from pathlib import Path

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from shoe_floor_ros.bag.writer import BagError, BagWriter
from shoe_floor_ros.ros.msgtypes import message_class

SKIPPED_BY_DEFAULT = ("/rosout", "/parameter_events")
RECORD_DEPTH = 10000


class Recorder(Node):
    def __init__(self, out: str | Path, topics: list[str] | None = None,
                 max_messages: int | None = None, node_name: str = "shoe_floor_recorder",
                 namespace: str = "", custom_data: dict[str, str] | None = None,
                 flush_interval_s: float = 1.0, max_bag_size: int = 0,
                 max_bag_duration_s: float = 0.0) -> None:
        super().__init__(node_name, namespace=namespace)
        self.writer = BagWriter(out, custom_data, flush_interval_s=flush_interval_s,
                                max_bag_size=max_bag_size, max_bag_duration_s=max_bag_duration_s)
        self.wanted = None if not topics else set(topics)
        self.max_messages = max_messages
        self._subs: dict[str, object] = {}
        self.done = False
        self._discover()
        self._timer = self.create_timer(0.1, self._tick)

    def _tick(self) -> None:
        self.writer.flush_if_due()
        self._discover()

    def _qos_for(self, topic: str) -> QoSProfile | None:
        infos = self.get_publishers_info_by_topic(topic)
        if not infos:
            return None
        best_effort = any(i.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT for i in infos)
        latched = all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos)
        return QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=RECORD_DEPTH,
            reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)

    def _discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self._subs:
                continue
            if self.wanted is None and topic in SKIPPED_BY_DEFAULT:
                continue
            if self.wanted is not None and topic not in self.wanted:
                continue
            qos = self._qos_for(topic)
            if qos is None:
                continue
            msgtype = types[0]
            try:
                cls = message_class(msgtype)
                self.writer.add_topic(topic, msgtype)
            except (ValueError, RuntimeError) as exc:
                self.get_logger().warning(f"not recording {topic}: {exc}")
                self._subs[topic] = None
                continue
            self._subs[topic] = self.create_subscription(
                cls, topic, functools.partial(self._on_message, topic), qos, raw=True)
            print(f"[record] subscribed {topic} ({msgtype})", flush=True)

    def _on_message(self, topic: str, data: bytes) -> None:
        if self.done:
            return
        self.writer.write_raw(topic, time.time_ns(), data)
        if self.max_messages is not None and self.writer.count >= self.max_messages:
            self.done = True

    def close(self) -> None:
        self.writer.close()
        w = self.writer
        if w.failed is not None and w.flushed < w.count:
            print(f"[record] kept {w.flushed} of {w.count} messages in {w.path}", flush=True)
        else:
            print(f"[record] wrote {w.count} messages to {w.path} ({len(w.files)} file(s))",
                  flush=True)


def record(out: str, topics: list[str] | None, max_messages: int | None,
           duration_s: float | None, custom_data: dict[str, str] | None = None,
           flush_interval_s: float = 1.0, max_bag_size: int = 0,
           max_bag_duration_s: float = 0.0) -> int:
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    rclpy.init(args=sys.argv[:1])
    try:
        node = Recorder(out, topics, max_messages, custom_data=custom_data,
                        flush_interval_s=flush_interval_s, max_bag_size=max_bag_size,
                        max_bag_duration_s=max_bag_duration_s)
    except BagError:
        rclpy.try_shutdown()
        raise
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    t_end = None if duration_s is None else time.monotonic() + duration_s
    status = 0
    try:
        while rclpy.ok() and not node.done:
            executor.spin_once(timeout_sec=0.05)
            if t_end is not None and time.monotonic() >= t_end:
                break
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except BagError as exc:
        print(f"shoe-floor record: {exc}", file=sys.stderr, flush=True)
        status = 1
    finally:
        node.close()
        node.destroy_node()
        rclpy.try_shutdown()
    return status
