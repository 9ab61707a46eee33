"""6-DOF force/torque sensor core: wire protocols, calibration, trigger pairing, wrench
transforms (SFI Sec. 2); clock sync and sequence tracking in :mod:`shoe_floor_ros.core.stream`.
No rclpy here."""
