"""slip_predictor: beam-spring friction field and slip alerts per foot (SFI Sec. 3.2, 4).

The rclpy face of :class:`~shoe_floor_ros.processors.slip.SlipProcessor` (generic adapter:
:class:`~shoe_floor_ros.ros.processor_node.ProcessorNode`). Subscribes in its foot namespace:
``pressure/field`` (PressureField, Pa, contact frame), ``ft/total_wrench`` (WrenchStamped, shoe
frame, force on the shoe: friction demand = (F_x, F_y), RCOF from F_z) and, optionally,
``contact/dots`` (DotField: its slip-area fraction is vision evidence). A pressure field is
paired with the wrench of the same stamp (it was computed from it). Publishes ``friction/field``
(FrictionField, stamp = the input sample's) and ``slip/alerts`` (SlipAlert on the alert QoS:
reliable, transient local, depth 1000; ``trigger_stamp`` = triggering sample, ``header.stamp`` =
publish time). Bad input is counted, dropped, reported on ``/diagnostics``. Logs each output's
matched-subscriber count when it changes (tools wait on it).
Parameters: :class:`~shoe_floor_ros.core.friction.predictor.SlipPredictorConfig` (``sole.*``,
``solver.*``, ``alerts.*``); docs/friction.md.
"""

from __future__ import annotations

from shoe_floor_ros.core.friction.predictor import SlipPredictorConfig
from shoe_floor_ros.processors.slip import SlipProcessor
from shoe_floor_ros.ros.processor_node import ProcessorNode
from shoe_floor_ros.ros.runner import run_node


class SlipPredictorNode(ProcessorNode):
    processor_class = SlipProcessor
    config_class = SlipPredictorConfig
    report_matches = True

    def __init__(self, node_name: str = "slip_predictor", namespace: str = "") -> None:
        super().__init__(node_name, namespace)


NODE_CLASS = SlipPredictorNode


def main() -> int:
    return run_node(SlipPredictorNode)


if __name__ == "__main__":
    raise SystemExit(main())
