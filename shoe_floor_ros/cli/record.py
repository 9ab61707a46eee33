"""``shoe-floor record OUT``."""

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("record", help="record topics into a rosbag2 MCAP bag")
    p.add_argument("out", help="bag directory to create (must not exist)")
    p.add_argument("--topics", nargs="*", default=None, help="topics to record (default: all)")
    p.add_argument("--max-messages", type=int, default=None, help="stop after N messages")
    p.add_argument("--duration", type=float, default=None, help="stop after this many seconds")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from shoe_floor_ros.ros.recorder import record

    return record(args.out, args.topics, args.max_messages, args.duration)
