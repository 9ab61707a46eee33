"""RCOF monitor core: gated RCOF, gait events, stance %, per-step summaries, filters (no rclpy)."""
