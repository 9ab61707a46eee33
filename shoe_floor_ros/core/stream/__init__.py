"""Helpers every UDP sensor stream shares (F/T and PSECR, SFI Sec. 2): device -> host clock
mapping, sequence tracking, the decoders' error type. No rclpy here."""
