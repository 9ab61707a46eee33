"""Message <-> core conversions (attribute access only: the same functions convert rclpy messages
live and rosbags messages offline; builders take the message classes as arguments)."""
