"""``shoe-floor replay``: publish a bag into the live graph at 1x or a rate factor.

Messages are published as the raw CDR bytes stored in the bag, so header stamps are preserved
exactly. QoS per topic comes from the topic contract (reliable for topics outside it). With
``wait_subscribers`` the replay starts only once every topic has that many matched subscribers
(discovery is waited for, never slept through).
"""

from __future__ import annotations

import sys
import time

from rclpy.node import Node

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.ros.discovery import wait_matched
from shoe_floor_ros.ros.msgtypes import message_class
from shoe_floor_ros.ros.qos import for_topic, profile

LINGER_S = 0.5


class Replayer(Node):
    def __init__(self, bag: str, topics: list[str] | None = None,
                 node_name: str = "shoe_floor_replay") -> None:
        super().__init__(node_name)
        self.reader = BagReader(bag)
        bag_topics = self.reader.topics
        self.topics = {t: m for t, m in bag_topics.items() if not topics or t in topics}
        self.pubs = {}
        for topic, msgtype in self.topics.items():
            try:
                qos = for_topic(topic)
            except KeyError:
                qos = profile("reliable")
            self.pubs[topic] = self.create_publisher(message_class(msgtype), topic, qos)

    def wait_for_subscribers(self, count: int, timeout_s: float,
                             per_topic: dict[str, int] | None = None) -> bool:
        """Wait until every topic has ``count`` matched subscribers (``per_topic`` overrides)."""
        topics = list(self.pubs)
        need = [(per_topic or {}).get(t, count) for t in topics]
        return wait_matched(lambda: [self.pubs[t].get_subscription_count() for t in topics],
                            lambda i: need[i], timeout_s)

    def play(self, rate: float = 1.0) -> int:
        """Publish every message; ``rate`` <= 0 publishes as fast as possible."""
        n = 0
        t0_wall = time.perf_counter()
        t0_bag: int | None = None
        for msg in self.reader.messages(self.topics):
            if t0_bag is None:
                t0_bag = msg.log_time_ns
            if rate > 0:
                due = t0_wall + (msg.log_time_ns - t0_bag) * 1e-9 / rate
                delay = due - time.perf_counter()
                if delay > 0:
                    time.sleep(delay)
            self.pubs[msg.topic].publish(msg.rawdata)
            n += 1
        return n


def replay(bag: str, rate: float, topics: list[str] | None, wait_subscribers: int,
           wait_timeout_s: float, expect: dict[str, int] | None = None) -> int:
    import rclpy

    rclpy.init(args=sys.argv[:1])
    node = Replayer(bag, topics)
    try:
        if (wait_subscribers > 0 or expect) and not node.wait_for_subscribers(
                wait_subscribers, wait_timeout_s, expect):
            print(f"[replay] ERROR: not every topic reached {wait_subscribers} subscriber(s) "
                  f"in {wait_timeout_s} s", file=sys.stderr)
            return 1
        n = node.play(rate)
        print(f"[replay] published {n} messages from {bag}", flush=True)
        # keep reliable / transient-local history available until subscribers have it
        deadline = time.monotonic() + 2.0
        while time.monotonic() < deadline and not all(
                p.wait_for_all_acked(rclpy.duration.Duration(seconds=0.1)) for p in node.pubs.values()):
            pass
        # Fast DDS sends asynchronously and best-effort samples are never acknowledged: a process
        # that ends right after its last publish could lose the last samples in flight (seen
        # under CI load: the bag's final sample missing). Linger before tearing the writers down.
        time.sleep(LINGER_S)
    except KeyboardInterrupt:
        pass
    finally:
        node.reader.close()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
