"""A real DDS stream for the recorder fault tests: ``std_msgs/String`` "SEQ SEND_NS PAD" on
``/seq`` (reliable, deep queue) at a fixed rate; once a subscriber matched, for ``--duration`` s.
Writes every (seq, send_ns) to ``--log`` at the end (so a test can count what was published
before a given moment)."""

from __future__ import annotations

import argparse
import sys
import time

import rclpy
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from shoe_floor_ros.ros.discovery import wait_matched


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rate", type=float, default=500.0)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--pad", type=int, default=0, help="bytes of padding per message")
    ap.add_argument("--log", required=True)
    a = ap.parse_args()
    rclpy.init(args=sys.argv[:1])
    node = rclpy.create_node("seq_publisher")
    pub = node.create_publisher(String, "/seq", QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=10000, reliability=ReliabilityPolicy.RELIABLE))
    if not wait_matched(lambda: [pub.get_subscription_count()], 1, 30.0):
        print("[pub] no subscriber", flush=True)
        return 1
    print("[pub] streaming", flush=True)
    sent: list[tuple[int, int]] = []
    pad = "x" * a.pad
    t0 = time.monotonic()
    i = 0
    try:
        while (now := time.monotonic()) - t0 < a.duration:
            due = t0 + i / a.rate
            if now < due:
                time.sleep(due - now)
            t_ns = time.time_ns()
            pub.publish(String(data=f"{i} {t_ns} {pad}"))
            sent.append((i, t_ns))
            i += 1
    except KeyboardInterrupt:  # SIGINT ends the stream early; the log is still written
        pass
    with open(a.log, "w") as fh:
        fh.writelines(f"{s} {t}\n" for s, t in sent)
    print(f"[pub] published {len(sent)}", flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
