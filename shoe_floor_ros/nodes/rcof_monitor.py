"""rcof_monitor: gated RCOF, heel strike / toe-off, stance %, step summaries and RCOF alerts.

The rclpy face of :class:`~shoe_floor_ros.processors.rcof.RcofProcessor` (SFI Sec. 1, 4;
generic adapter: :class:`~shoe_floor_ros.ros.processor_node.ProcessorNode`). Subscribes
``ft/total_wrench`` (WrenchStamped, shoe frame, force on the shoe, F_z up; a deeper local queue
of 200 samples) in its foot namespace; publishes per sample ``rcof/state`` (stamp = input stamp),
``gait/events`` (stamp = the interpolated threshold crossing), ``gait/steps`` at each toe-off,
and ``rcof/alerts`` (SlipAlert, TYPE_ONSET, SOURCE_RCOF, alert QoS) when RCOF exceeds
``available_cof``. Logs each output's matched-subscriber count when it changes (tools wait on
it). Parameters: :class:`~shoe_floor_ros.core.rcof.monitor.RcofMonitorConfig` (defaults in
docs/rcof.md). The foot is the last namespace token (``/left`` -> ``left``) unless ``foot`` is set.
"""

from __future__ import annotations

from shoe_floor_ros.core.rcof.monitor import RcofMonitorConfig
from shoe_floor_ros.processors.rcof import RcofProcessor
from shoe_floor_ros.ros.processor_node import ProcessorNode
from shoe_floor_ros.ros.runner import run_node


class RcofMonitorNode(ProcessorNode):
    processor_class = RcofProcessor
    config_class = RcofMonitorConfig
    report_matches = True

    def __init__(self, node_name: str = "rcof_monitor", namespace: str = "") -> None:
        super().__init__(node_name, namespace)


NODE_CLASS = RcofMonitorNode


def main() -> int:
    return run_node(RcofMonitorNode)


if __name__ == "__main__":
    raise SystemExit(main())
