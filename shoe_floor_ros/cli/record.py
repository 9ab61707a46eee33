"""``shoe-floor record OUT``."""

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("record", help="record topics into a rosbag2 MCAP bag (crash-safe, "
                                      "docs/recording.md)")
    p.add_argument("out", help="bag directory to create (must not exist)")
    p.add_argument("--topics", nargs="*", default=None, help="topics to record (default: all)")
    p.add_argument("--max-messages", type=int, default=None, help="stop after N messages")
    p.add_argument("--duration", type=float, default=None, help="stop after this many seconds")
    p.add_argument("--trial", default=None, help="trial name (bag metadata custom_data 'trial')")
    p.add_argument("--subject", default=None,
                   help="subject id (bag metadata custom_data 'subject')")
    p.add_argument("--flush-interval-s", type=float, default=1.0,
                   help="put the recording on disk at least this often: a crash loses at most "
                        "this much (default 1 s)")
    p.add_argument("--max-bag-size", type=int, default=0,
                   help="split into a new file NAME_<i>.mcap at this many bytes (0 = no split)")
    p.add_argument("--max-bag-duration", type=float, default=0.0,
                   help="split into a new file when a message is this many seconds after the "
                        "file's first (0 = no split)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from shoe_floor_ros.ros.recorder import record

    custom = {k: v for k, v in (("trial", args.trial), ("subject", args.subject)) if v is not None}
    return record(args.out, args.topics, args.max_messages, args.duration, custom,
                  args.flush_interval_s, args.max_bag_size, args.max_bag_duration)
