"""PSECR pressure-array core: frame protocol, calibration curve, unit layout (seed 000 Sec. 2,
Sec. 3.1). No rclpy here."""
