"""``shoe-floor replay BAG``."""

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("replay", help="publish a bag into the live graph (header stamps preserved)")
    p.add_argument("bag")
    p.add_argument("--rate", type=float, default=1.0, help="rate factor (1 = real time, 0 = max)")
    p.add_argument("--topics", nargs="*", default=None, help="topics to replay (default: all)")
    p.add_argument("--wait-subscribers", type=int, default=0,
                   help="start once every topic has this many matched subscribers")
    p.add_argument("--expect", action="append", default=[], metavar="TOPIC=N",
                   help="wait for N matched subscribers on TOPIC (repeatable)")
    p.add_argument("--wait-timeout", type=float, default=30.0, help="seconds to wait for them")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from shoe_floor_ros.ros.replayer import replay

    expect = {}
    for item in args.expect:
        topic, _, n = item.rpartition("=")
        if not topic or not n.isdigit():
            raise SystemExit(f"--expect wants TOPIC=N, got {item!r}")
        expect[topic] = int(n)
    return replay(args.bag, args.rate, args.topics, args.wait_subscribers, args.wait_timeout, expect)
