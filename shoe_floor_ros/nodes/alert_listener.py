"""alert_listener: example assistive-device subscriber. Prints each slip alert and its latency.

Two latencies (host clock): ``latency_ms`` = receive time - ``decision_stamp`` (the sample whose
arrival made the alert: sensing-to-decision as an exoskeleton sees it) and ``since_trigger_ms`` =
receive time - ``trigger_stamp`` (the first sample of the evidence, so it includes the debounce). Subscribes
to ``slip/alerts`` and ``rcof/alerts`` of each configured foot on the alert QoS (reliable,
transient local, deep history) so no alert is lost.
"""

from __future__ import annotations

from dataclasses import dataclass

from rclpy.node import Node
from shoe_floor_msgs.msg import SlipAlert

from shoe_floor_ros.core.timebase import format_stamp_s, stamp_to_ns
from shoe_floor_ros.ros.params import declare_config
from shoe_floor_ros.ros.qos import for_topic
from shoe_floor_ros.ros.runner import run_node

TYPE_NAMES = {SlipAlert.TYPE_PARTIAL_SLIP: "partial_slip", SlipAlert.TYPE_ONSET: "onset",
              SlipAlert.TYPE_TERMINATION: "termination"}
SOURCE_NAMES = {SlipAlert.SOURCE_MODEL: "model", SlipAlert.SOURCE_RCOF: "rcof",
                SlipAlert.SOURCE_VISION: "vision", SlipAlert.SOURCE_FUSED: "fused"}


@dataclass
class AlertListenerConfig:
    feet: tuple[str, ...] = ("left", "right")
    topics: tuple[str, ...] = ("slip/alerts", "rcof/alerts")


class AlertListener(Node):
    def __init__(self, node_name: str = "alert_listener", namespace: str = "") -> None:
        super().__init__(node_name, namespace=namespace)
        self.cfg = declare_config(self, AlertListenerConfig)
        self.count = 0
        self._subs = [
            self.create_subscription(SlipAlert, f"/{foot}/{t}", self._on_alert, for_topic(t))
            for foot in self.cfg.feet for t in self.cfg.topics
        ]

    def _on_alert(self, msg: SlipAlert) -> None:
        now_ns = self.get_clock().now().nanoseconds
        decided = stamp_to_ns(msg.decision_stamp) or stamp_to_ns(msg.trigger_stamp)
        latency_ms = (now_ns - decided) / 1e6
        since_trigger_ms = (now_ns - stamp_to_ns(msg.trigger_stamp)) / 1e6
        self.count += 1
        print(f"[alert] {msg.foot} {TYPE_NAMES.get(msg.type, msg.type)} "
              f"source={SOURCE_NAMES.get(msg.source, msg.source)} seq={msg.sequence} "
              f"trigger={format_stamp_s(stamp_to_ns(msg.trigger_stamp))} latency_ms={latency_ms:.3f} "
              f"since_trigger_ms={since_trigger_ms:.3f} "
              f"rcof={msg.rcof:.3f} slip_fraction={msg.slip_fraction:.2f}", flush=True)


NODE_CLASS = AlertListener


def main() -> int:
    return run_node(AlertListener)


if __name__ == "__main__":
    raise SystemExit(main())
