"""pressure_estimator: normal-load distribution f_n(x, y) per PSECR sample (SFI Sec. 3.1).

The rclpy face of :class:`~shoe_floor_ros.processors.pressure.PressureProcessor` (generic
adapter: :class:`~shoe_floor_ros.ros.processor_node.ProcessorNode`). Subscribes in its foot
namespace: ``psecr/readings`` (PsecrReadings, layout carried per frame), ``ft/total_wrench``
(shoe frame, force on the shoe, F_z > 0 in contact: F_z and the COP), ``ft/forefoot/wrench`` and
``ft/hindfoot/wrench`` (their F_z give s_T and s_H) and, optionally, ``contact/contour``. Inputs
are matched by header stamp within ``sync.window_s`` (policy: :mod:`shoe_floor_ros.core.pressure.sync`,
docs/pressure.md); one ``pressure/field`` (PressureField, frame ``<foot>_contact``, stamp = the
PSECR stamp) is published per matched PSECR frame. Without a vision contour the configured sole
outline clipped by the stance phase is used (``contour_source`` = STANCE_MODEL). Bad frames are
published with ``valid = false``, ``FLAG_BAD_INPUT`` and zeros; malformed messages are counted
and dropped. Logs its output's matched-subscriber count when it changes (tools wait on it).
Parameters: :class:`~shoe_floor_ros.core.pressure.stream.PressureStreamConfig` (``estimator.*``,
``sync.*``, ``outline.*``, ``stance.*``) and ``foot``.
"""

from __future__ import annotations

from shoe_floor_ros.core.pressure.stream import PressureStreamConfig
from shoe_floor_ros.processors.pressure import PressureProcessor
from shoe_floor_ros.ros.processor_node import ProcessorNode
from shoe_floor_ros.ros.runner import run_node


class PressureEstimatorNode(ProcessorNode):
    processor_class = PressureProcessor
    config_class = PressureStreamConfig
    report_matches = True

    def __init__(self, node_name: str = "pressure_estimator", namespace: str = "") -> None:
        super().__init__(node_name, namespace)


NODE_CLASS = PressureEstimatorNode


def main() -> int:
    return run_node(PressureEstimatorNode)


if __name__ == "__main__":
    raise SystemExit(main())
