"""QoS profiles for the topic classes of :mod:`shoe_floor_ros.topics`.

- ``sensor``: ``qos_profile_sensor_data``'s policies (best effort, volatile, keep last) with a
  depth of 100 instead of 5: it matches every SensorDataQoS peer, and a subscriber busy for up
  to a second at 100 Hz (first-call numba loading, a GC pause) still processes every sample
  rather than dropping all but the newest 5.
- ``image``: SensorDataQoS policies with depth 30: camera frames are 1 MiB each, so a depth of
  100 could hold 100 MiB per endpoint; 30 frames (270 ms at 112 fps) ride out the scheduling stalls
  of this machine (up to ~250 ms measured) without loss, where depth 5 lost frames under CI load.
- ``reliable``: reliable, keep-last 100 (events, steps, diagnostics, markers).
- ``alert``: reliable, transient-local, keep-last 1000 so a late-joining or briefly busy
  assistive device loses no alert.
- ``latched``: reliable, transient-local, depth 1 (camera_info).
"""

from __future__ import annotations

from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_sensor_data,
)

from shoe_floor_ros.topics import QosClass, topic

ALERT_DEPTH = 1000
SENSOR_DEPTH = 100
IMAGE_DEPTH = 30


def profile(qos: QosClass) -> QoSProfile:
    if qos == "sensor":
        return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=SENSOR_DEPTH,
                          reliability=qos_profile_sensor_data.reliability,
                          durability=qos_profile_sensor_data.durability)
    if qos == "image":
        return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=IMAGE_DEPTH,
                          reliability=qos_profile_sensor_data.reliability,
                          durability=qos_profile_sensor_data.durability)
    if qos == "reliable":
        return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)
    if qos == "alert":
        return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=ALERT_DEPTH,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
    if qos == "latched":
        return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
    raise ValueError(f"unknown QoS class {qos!r}")


def for_topic(name: str) -> QoSProfile:
    """QoS of a contract topic, by relative or absolute name."""
    return profile(topic(name).qos)
