"""The topic contract between nodes: every topic's name, type, QoS class, frame and unit.

This table is the single source of truth: nodes, the recorder, the replayer and the offline
pipeline take names, types and QoS from here, and ``docs/topics.md`` documents it (a test checks
that every topic here is documented). Names are relative to the foot namespace (``/left``,
``/right``) unless they start with ``/``. No rclpy here: QoS is named by class and mapped to an
rclpy profile in :mod:`shoe_floor_ros.ros.qos`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

QosClass = Literal["sensor", "image", "reliable", "alert", "latched"]
FEET: tuple[str, ...] = ("left", "right")


@dataclass(frozen=True)
class Topic:
    """One topic of the graph."""

    name: str
    msgtype: str
    qos: QosClass
    frame: str
    unit: str
    publisher: str
    description: str

    def resolved(self, foot: str | None) -> str:
        """Absolute topic name for ``foot`` (global topics are returned unchanged)."""
        if self.name.startswith("/"):
            return self.name
        if foot is None:
            raise ValueError(f"topic {self.name!r} is per foot: a foot is needed")
        return f"/{foot}/{self.name}"


_T = Topic
TOPICS: tuple[Topic, ...] = (
    _T("ft/forefoot/wrench", "geometry_msgs/msg/WrenchStamped", "sensor", "<foot>_forefoot_ft",
       "N, N m", "ft_driver", "calibrated, tared forefoot F/T wrench, sensor frame"),
    _T("ft/hindfoot/wrench", "geometry_msgs/msg/WrenchStamped", "sensor", "<foot>_hindfoot_ft",
       "N, N m", "ft_driver", "calibrated, tared hindfoot F/T wrench, sensor frame"),
    _T("ft/forefoot/sample", "shoe_floor_msgs/msg/FtSample", "sensor", "<foot>_forefoot_ft",
       "N, N m, s", "ft_driver", "forefoot datagram with receive time, device time, sequence, status"),
    _T("ft/hindfoot/sample", "shoe_floor_msgs/msg/FtSample", "sensor", "<foot>_hindfoot_ft",
       "N, N m, s", "ft_driver", "hindfoot datagram with receive time, device time, sequence, status"),
    _T("ft/total_wrench", "geometry_msgs/msg/WrenchStamped", "sensor", "shoe_<foot>",
       "N, N m", "ft_driver", "sum of both sensors in the shoe frame: the ground reaction on the shoe"),
    _T("psecr/readings", "shoe_floor_msgs/msg/PsecrReadings", "sensor", "shoe_<foot>",
       "N", "psecr_reader", "32 PSECR units: force, raw value, status, layout"),
    _T("contact/contour", "shoe_floor_msgs/msg/ContactContour", "sensor", "<foot>_contact",
       "m, m^2", "contour_extractor", "contact contour polygon from the laser lines"),
    _T("contact/dots", "shoe_floor_msgs/msg/DotField", "sensor", "floor",
       "m", "contour_extractor", "dot reference/current positions, deformation, stick/slip/lost"),
    _T("contact/markers", "visualization_msgs/msg/MarkerArray", "reliable", "floor",
       "m", "contour_extractor", "contour and dots as markers for RViz / Foxglove"),
    _T("pressure/field", "shoe_floor_msgs/msg/PressureField", "sensor", "<foot>_contact",
       "Pa, N, m", "pressure_estimator", "normal-load distribution (log-normal x Legendre)"),
    _T("friction/field", "shoe_floor_msgs/msg/FrictionField", "sensor", "<foot>_contact",
       "N, m", "slip_predictor", "beam-spring friction, deflection, stick/slip per beam"),
    _T("slip/alerts", "shoe_floor_msgs/msg/SlipAlert", "alert", "shoe_<foot>",
       "-", "slip_predictor", "partial-slip warning, slip onset, slip termination"),
    _T("rcof/state", "shoe_floor_msgs/msg/RcofState", "sensor", "shoe_<foot>",
       "-, N, %", "rcof_monitor", "gated RCOF, normal force, stance %, gait phase"),
    _T("rcof/alerts", "shoe_floor_msgs/msg/SlipAlert", "alert", "shoe_<foot>",
       "-", "rcof_monitor", "RCOF above the available COF"),
    _T("gait/events", "shoe_floor_msgs/msg/GaitEvent", "reliable", "shoe_<foot>",
       "N", "rcof_monitor", "heel strike and toe-off"),
    _T("gait/steps", "shoe_floor_msgs/msg/StepSummary", "reliable", "shoe_<foot>",
       "-, s", "rcof_monitor", "per-step peaks, margin, slip probability (at toe-off)"),
    _T("truth/slip", "shoe_floor_msgs/msg/SlipTruth", "reliable", "shoe_<foot>",
       "m, m/s", "simulator", "ground truth slip state per sample (bags only)"),
    _T("truth/pressure", "shoe_floor_msgs/msg/PressureField", "reliable", "<foot>_contact",
       "Pa", "simulator", "ground truth pressure field (bags only)"),
    _T("truth/friction", "shoe_floor_msgs/msg/FrictionField", "reliable", "<foot>_contact",
       "N, m", "simulator", "ground truth friction field (bags only)"),
    _T("/camera/image_raw", "sensor_msgs/msg/Image", "image", "camera_optical",
       "px", "camera_source", "floor camera, mono8 1024x1024 at 112 fps"),
    _T("/camera/image_compressed", "sensor_msgs/msg/CompressedImage", "image", "camera_optical",
       "px", "simulator", "floor camera frames PNG-compressed (bags)"),
    _T("/camera/camera_info", "sensor_msgs/msg/CameraInfo", "latched", "camera_optical",
       "px", "camera_source", "intrinsics and distortion"),
    _T("/floor/condition", "shoe_floor_msgs/msg/FloorCondition", "latched", "-",
       "-", "slip_predictor, rcof_monitor, simulator",
       "floor name and available COF (mu_s, mu_k) each node uses; on start-up and on change"),
    _T("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", "reliable", "-",
       "-", "every node", "rate, loss, malformed counts, clock offset, solver health"),
)


def topic(name: str) -> Topic:
    """The contract entry for a relative or absolute topic name (``/left/ft/total_wrench`` too)."""
    rel = strip_foot(name)[1]
    for t in TOPICS:
        if t.name == rel:
            return t
    raise KeyError(f"topic {name!r} is not in the contract (shoe_floor_ros.topics.TOPICS)")


def strip_foot(name: str) -> tuple[str | None, str]:
    """Split ``/left/ft/total_wrench`` into ``("left", "ft/total_wrench")``."""
    if not name.startswith("/"):
        return None, name
    parts = name.strip("/").split("/", 1)
    if len(parts) == 2 and parts[0] in FEET:
        return parts[0], parts[1]
    return None, name


def all_resolved(feet: tuple[str, ...] = FEET) -> dict[str, Topic]:
    """Every absolute topic name of a graph with ``feet``."""
    out: dict[str, Topic] = {}
    for t in TOPICS:
        if t.name.startswith("/"):
            out[t.name] = t
        else:
            for f in feet:
                out[t.resolved(f)] = t
    return out
