"""Lab gait recordings (OpenSim .mot, C3D, CSV force-plate data) -> bags of total-wrench messages."""
