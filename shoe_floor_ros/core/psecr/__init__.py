"""PSECR pressure-array core: frame protocol, calibration curve, unit layout (SFI Sec. 2,
Sec. 3.1). No rclpy here."""
