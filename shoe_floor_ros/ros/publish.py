"""Publishing a processor's core output as its message (the fused alert chain's two processes)."""

from __future__ import annotations

import time
from typing import Any

from rclpy.publisher import Publisher

from shoe_floor_ros.processors.base import Processor


def publish_output(pub: Publisher, proc: Processor, topic: str, value: Any, tag: str) -> int:
    """Encode ``value`` with ``proc`` (stamped now, host clock) and publish it; print its
    one-line description, if it has one, prefixed ``[tag]``. Returns the publish time [ns]."""
    now = time.time_ns()
    pub.publish(proc.encode(topic, value, now))
    line = proc.describe(topic, value)
    if line:
        print(f"[{tag}] {line}", flush=True)
    return now
