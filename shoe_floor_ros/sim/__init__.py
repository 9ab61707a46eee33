"""Scene simulator: scenes (config/scenes/*.yaml) -> bags with every sensor and ground-truth topic.

No rclpy here. Only the effects a scene declares are imported and run
(:mod:`shoe_floor_ros.sim.effects`). docs/simulator.md documents scenes, effects and calibration.
"""
