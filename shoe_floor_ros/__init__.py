"""shoe_floor_ros: real-time node graph for an instrumented smart shoe.

Layout: ``core`` is the numerical core (never imports rclpy); ``nodes`` are thin rclpy adapters
over it; ``ros`` holds rclpy helpers (QoS, diagnostics, launcher, bag record/replay); ``offline``
runs the core over a bag without DDS; ``cli`` is the ``shoe-floor`` command.
"""

__version__ = "0.1.0"
