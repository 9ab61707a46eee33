"""The floor condition a node uses, on ``/floor/condition`` (latched: reliable, transient local).

A node whose config holds the floor's COF (``core.friction.floors.FLOOR_PARAMETERS``: the slip
predictor's ``mu_static`` / ``mu_dynamic``, the RCOF monitor's ``available_cof``) publishes its
condition at start-up and after every live change of those parameters (``ros.params``), so a
recording carries the floor next to the data; ``source`` = the node's FQN and how it was set.
"""

from __future__ import annotations

from typing import Any

from rclpy.node import Node

from shoe_floor_ros.core.friction.floors import FLOOR_PARAMETERS, FloorCondition, condition_of
from shoe_floor_ros.msgconv.floor import build_floor_condition, rclpy_floor_types
from shoe_floor_ros.ros.qos import for_topic

TOPIC = "/floor/condition"


class FloorPublisher:
    """Publishes the floor of ``cfg`` (a node of ``kind``) now and whenever :meth:`changed` says."""

    def __init__(self, node: Node, kind: str, cfg: Any) -> None:
        self.node, self.kind, self.cfg = node, kind, cfg
        self.params = FLOOR_PARAMETERS[kind]
        self.types = rclpy_floor_types()
        self.pub = node.create_publisher(self.types.FloorCondition, TOPIC, for_topic(TOPIC))
        self.publish("start-up parameters")

    def current(self, how: str = "") -> FloorCondition:
        src = self.node.get_fully_qualified_name() + (f": {how}" if how else "")
        return condition_of(self.kind, {p: getattr(self.cfg, p) for p in self.params}, src)

    def publish(self, how: str) -> FloorCondition:
        fc = self.current(how)
        self.pub.publish(build_floor_condition(self.types, fc, self.node.get_clock().now().nanoseconds))
        print(f"[floor] {fc.source} uses floor {fc.describe()}", flush=True)
        return fc

    def changed(self, names: dict[str, Any]) -> None:
        """After a live parameter change: publish if a floor parameter is among ``names``."""
        if any(n in self.params for n in names):
            self.publish("parameter set")
