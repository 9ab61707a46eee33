"""6-DOF force/torque sensor core: wire protocols, calibration, clock sync, sequence tracking,
wrench transforms (SFI Sec. 2). No rclpy here."""
