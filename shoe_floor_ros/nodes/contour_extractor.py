"""contour_extractor: ``/camera/image_raw`` -> contact contour, dot field and markers of a foot.

The rclpy face of :class:`~shoe_floor_ros.processors.vision.VisionProcessor` (SFI Sec. 2,
Figs. 2(d), 6, 10; generic adapter: :class:`~shoe_floor_ros.ros.processor_node.ProcessorNode`).
Publishes, relative to the node's namespace (the foot, e.g. ``/left``):

- ``contact/contour`` (ContactContour, frame ``<foot>_contact``) every frame,
- ``contact/dots`` (DotField, frame ``floor``) every frame,
- ``contact/markers`` (MarkerArray, frame ``floor``) at ``markers_rate_hz`` (RViz / Foxglove).

Stamps = the image's stamp (exposure time). ``/camera/camera_info``, when received, replaces the
configured intrinsics and distortion (the floor scale follows from the configured floor distance
D = ``camera.scale_m_per_px`` x ``camera.fx_px`` as D / fx). A
malformed image (encoding, size) is counted and dropped; an unmeasurable frame (blank, no laser,
landmarks not found) is published with ``valid = false`` and zeros. /diagnostics: frames,
dropped, invalid, frame gaps (lost images by stamp), processing time. Parameters:
ContourExtractorConfig (``vision.contour.*``, ``vision.dots.*``, ``camera.*``, ``layout.*``).
"""

from __future__ import annotations

from shoe_floor_ros.core.vision.pipeline import ContourExtractorConfig
from shoe_floor_ros.processors.vision import VisionProcessor
from shoe_floor_ros.ros.fastdds_profile import ensure_profile
from shoe_floor_ros.ros.processor_node import ProcessorNode
from shoe_floor_ros.ros.runner import run_node


class ContourExtractor(ProcessorNode):
    processor_class = VisionProcessor
    config_class = ContourExtractorConfig
    hardware_id = "floor camera"

    def __init__(self, node_name: str = "contour_extractor", namespace: str = "") -> None:
        super().__init__(node_name, namespace)


NODE_CLASS = ContourExtractor


def main() -> int:
    ensure_profile()
    return run_node(ContourExtractor)


if __name__ == "__main__":
    raise SystemExit(main())
