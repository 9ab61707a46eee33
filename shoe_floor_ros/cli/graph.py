"""``shoe-floor graph --config FILE``."""

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("graph", help="start the node graph from a ROS 2 params file",
                       description=__import__("shoe_floor_ros.ros.launcher", fromlist=["x"]).__doc__,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", required=True, help="params file with a /shoe_floor_graph entry")
    p.add_argument("--single-process", action="store_true",
                   help="all nodes in one process on a SingleThreadedExecutor")
    p.add_argument("--duration", type=float, default=None, help="stop after this many seconds")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from shoe_floor_ros.ros.launcher import run_graph

    return run_graph(args.config, single_process=args.single_process, duration_s=args.duration)
