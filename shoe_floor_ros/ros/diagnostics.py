"""A small diagnostic_updater equivalent (diagnostic_updater has no wheel).

Each node registers named tasks; a timer calls them and publishes one ``DiagnosticArray`` on
``/diagnostics``. A task fills a :class:`Status` (level, message, key/values).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node

from shoe_floor_ros.processors.base import Health
from shoe_floor_ros.ros.qos import for_topic

# the rclpy constants are 1-byte ``bytes`` (b'\x02'); plain ints compare and pack cleanly
OK = int.from_bytes(DiagnosticStatus.OK, "little")
WARN = int.from_bytes(DiagnosticStatus.WARN, "little")
ERROR = int.from_bytes(DiagnosticStatus.ERROR, "little")
STALE = int.from_bytes(DiagnosticStatus.STALE, "little")


@dataclass
class Status:
    level: int = OK
    message: str = "ok"
    values: dict[str, str] = field(default_factory=dict)

    def set(self, key: str, value: object) -> None:
        self.values[key] = f"{value:.6g}" if isinstance(value, float) else str(value)

    def worst(self, level: int, message: str) -> None:
        """Raise the level to ``level`` (keeping the worst message)."""
        if level > self.level:
            self.level, self.message = level, message


Task = Callable[[Status], None]


def report_health(st: Status, h: Health) -> None:
    """A processor's health into a status: its values, and WARN with its warning if degraded."""
    for k, v in h.values.items():
        st.set(k, v)
    if h.warning:
        st.worst(WARN, h.warning)


class Diagnostics:
    """Publishes the registered tasks' statuses every ``period_s`` seconds."""

    def __init__(self, node: Node, period_s: float = 0.5, hardware_id: str = "") -> None:
        self._node = node
        self._tasks: list[tuple[str, Task]] = []
        self._hardware_id = hardware_id
        self._pub = node.create_publisher(DiagnosticArray, "/diagnostics", for_topic("/diagnostics"))
        self._timer = node.create_timer(period_s, self.publish)

    def add(self, name: str, task: Task) -> None:
        self._tasks.append((name, task))

    def publish(self) -> None:
        arr = DiagnosticArray()
        arr.header.stamp = self._node.get_clock().now().to_msg()
        prefix = self._node.get_fully_qualified_name().lstrip("/")
        for name, task in self._tasks:
            st = Status()
            try:
                task(st)
            except Exception as exc:  # noqa: BLE001 - a failing task is itself a diagnostic
                st = Status(ERROR, f"diagnostic task failed: {exc!r}")
            arr.status.append(DiagnosticStatus(
                level=bytes([st.level]), name=f"{prefix}: {name}", message=st.message,
                hardware_id=self._hardware_id,
                values=[KeyValue(key=k, value=v) for k, v in st.values.items()]))
        self._pub.publish(arr)
