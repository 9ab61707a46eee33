"""``shoe-floor view [BAG]``: Foxglove WebSocket server, live or over a recorded bag."""

from __future__ import annotations

import argparse

from shoe_floor_ros.resources import config_file


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("view", help="Foxglove WebSocket server: the live graph, or a bag (docs/view.md)")
    p.add_argument("bag", nargs="?", default=None,
                   help="serve this bag with its timing instead of the live graph")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to bind (default loopback; 0.0.0.0 exposes the viewer to the lab "
                        "network, unauthenticated: docs/view.md)")
    p.add_argument("--port", type=int, default=8765, help="TCP port (0 = any free port, printed)")
    p.add_argument("--feet", nargs="+", default=["left", "right"], choices=["left", "right"])
    p.add_argument("--params-file", default=str(config_file("graph.yaml")),
                   help="graph params: the floor's COF until a /floor/condition arrives; the "
                        "models' parameters for --analyze")
    p.add_argument("--render-hz", type=float, default=15.0,
                   help="rate of rendered frames (newest field only; samples are all relayed)")
    p.add_argument("--nice", type=int, default=10, choices=range(20), metavar="0..19",
                   help="niceness of the viewer process (the alert chain runs first)")
    p.add_argument("--no-sched-idle", dest="sched_idle", action="store_false",
                   help="keep the normal scheduling class (default: SCHED_IDLE, the viewer runs "
                        "only on CPU time nothing else wants)")
    p.add_argument("--backlog", type=int, default=8192,
                   help="messages queued per client; a client further behind loses the oldest")
    p.add_argument("--pressure-max-kpa", type=float, default=500.0, help="top of the pressure scale")
    p.add_argument("--friction-max-kpa", type=float, default=50.0, help="top of the traction scale")
    g = p.add_argument_group("bag mode")
    g.add_argument("--rate", type=float, default=1.0, help="playback rate (1 = bag timing, 0 = max)")
    g.add_argument("--loop", action="store_true", help="play the bag again and again")
    g.add_argument("--analyze", action="store_true",
                   help="compute the graph's outputs with the offline pipeline (a bag of sensor "
                        "topics only, e.g. bags/*)")
    g.add_argument("--wait-subscribed", choices=["any", "all", "none"], default="any",
                   help="start playback once a client subscribed to any / every channel, or at once")
    g.add_argument("--wait-timeout", type=float, default=3600.0, help="seconds to wait for that")
    g.add_argument("--exit-at-end", action="store_true", help="exit when playback ends")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from shoe_floor_ros.view.priority import lower_priority

    args.priority = lower_priority(args.nice, args.sched_idle)    # before the server's imports
    from shoe_floor_ros.view.server import run as serve

    return serve(args)
