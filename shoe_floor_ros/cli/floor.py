"""``shoe-floor floor set soap|dry|MU_S,MU_K`` / ``shoe-floor floor get``: the floor of a running graph."""

from __future__ import annotations

import argparse
import sys


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "floor", help="set or show the floor (available COF) every node of a running graph uses",
        description=__import__("shoe_floor_ros.ros.floorctl", fromlist=["x"]).__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("action", choices=["set", "get"])
    p.add_argument("floor", nargs="?", default=None,
                   help="set: dry, soap (core/friction/floors.py) or MU_S,MU_K, e.g. 0.4,0.3")
    p.add_argument("--node", action="append", default=None,
                   help="only this node (fully qualified name; repeatable)")
    p.add_argument("--wait", type=float, default=3.0,
                   help="seconds to look for the graph's nodes (discovery has no end)")
    p.add_argument("--expect", type=int, default=None,
                   help="stop looking once this many floor nodes are found")
    p.set_defaults(func=run)


def _row(fqn: str, kind: str, values: dict[str, float]) -> str:
    from shoe_floor_ros.core.friction.floors import FLOOR_PARAMETERS, condition_of

    params = " ".join(f"{p}={values[p]:g}" for p in FLOOR_PARAMETERS[kind] if p in values)
    fc = condition_of(kind, values)
    return f"{fqn:32s} {params:34s} floor {fc.name}"


def run(args: argparse.Namespace) -> int:
    from shoe_floor_ros.core.friction.floors import parse_floor
    from shoe_floor_ros.ros.floorctl import FloorClient, FloorCtlError, no_graph_message

    prog = "shoe-floor floor"
    fc = None
    if args.action == "set":
        if args.floor is None:
            print(f"{prog} set: give a floor: dry, soap or MU_S,MU_K", file=sys.stderr)
            return 2
        try:
            fc = parse_floor(args.floor, "shoe-floor floor set")
        except ValueError as exc:
            print(f"{prog} set: {exc}", file=sys.stderr)
            return 2
    elif args.floor is not None:
        print(f"{prog} get: takes no floor argument", file=sys.stderr)
        return 2
    with FloorClient() as client:
        try:
            nodes = client.floor_nodes(args.wait, args.node, args.expect)
        except FloorCtlError as exc:
            print(f"{prog}: {exc}", file=sys.stderr)
            return 1
        if not nodes:
            print(f"{prog}: {no_graph_message(args.wait)}", file=sys.stderr)
            return 1
        rc = 0
        if fc is not None:
            print(f"setting floor {fc.describe()} on {len(nodes)} node(s)")
        for fn in nodes:
            if fc is not None:
                try:
                    fn = client.set_floor(fn, fc)
                except FloorCtlError as exc:
                    print(f"{prog}: {exc}", file=sys.stderr)
                    rc = 1
                    continue
            for kind in fn.kinds:
                print(_row(fn.fqn, kind, fn.values))
        return rc
