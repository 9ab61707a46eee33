"""rosbag2 (MCAP) reading and writing with rosbags: no rclpy, no DDS."""
