"""``shoe-floor view``: the Foxglove WebSocket server, live (the DDS graph) or over a bag.

Runs in its own process at a lower CPU priority than the graph (nice +10 and SCHED_IDLE by
default, :mod:`shoe_floor_ros.view.priority`), so the alert chain is always scheduled first;
frames are rendered on a timer from the newest message only (:mod:`shoe_floor_ros.view.hub`).
Binds to loopback unless ``--host`` says otherwise (docs/view.md: the Foxglove protocol has no
authentication).
"""

from __future__ import annotations

import json
import signal
import sys
import time
from pathlib import Path
from typing import Any

import foxglove
from foxglove.websocket import Capability, ChannelView, Client, ServerListener

from shoe_floor_ros.config import ConfigError, load_params_file, node_params
from shoe_floor_ros.core.friction.floors import condition_of
from shoe_floor_ros.view.hub import FloorCof, ViewHub
from shoe_floor_ros.view.render import FieldRenderer, RenderScale

SUBPROTOCOL = "foxglove.sdk.v1"


class Listener(ServerListener):
    """Server callbacks (on the server's thread): record subscriptions, queue resends."""

    def __init__(self, hub: ViewHub) -> None:
        self.hub = hub
        self.subscribed: set[int] = set()

    def on_subscribe(self, client: Client, channel: ChannelView) -> None:
        self.subscribed.add(channel.id)
        self.hub.on_subscribe(channel.id)

    def on_unsubscribe(self, client: Client, channel: ChannelView) -> None:
        return None


def floor_from_params(params_file: str | None, foot: str) -> FloorCof:
    """The floor of ``foot``'s slip predictor (``mu_static`` / ``mu_dynamic``) in a params file."""
    if not params_file:
        return FloorCof()
    p = node_params(load_params_file(params_file), f"/{foot}/slip_predictor")
    try:
        fc = condition_of("slip_predictor", p, f"{Path(params_file).name} /{foot}/slip_predictor")
    except (KeyError, TypeError, ValueError):
        return FloorCof()
    return FloorCof.of(fc)


def _announce(server: Any, host: str, hub: ViewHub, mode: str, priority: str) -> None:
    print(f"[view] serving ws://{host}:{server.port} ({SUBPROTOCOL}), {mode}; "
          f"frames at {1 / hub.period_s:g} Hz; {priority}", flush=True)


def run(args: Any) -> int:
    scale = RenderScale(pressure_max_kpa=args.pressure_max_kpa, friction_max_kpa=args.friction_max_kpa)
    ctx = foxglove.Context()
    hub = ViewHub(ctx, FieldRenderer(scale), args.render_hz,
                  floor_from_params(args.params_file, args.feet[0]))
    listener = Listener(hub)
    stopping = {"now": False}
    signal.signal(signal.SIGTERM, lambda *_: stopping.update(now=True))
    if args.bag:
        return _serve_bag(args, ctx, hub, listener, stopping)
    return _serve_live(args, ctx, hub, listener)


def _start(args: Any, ctx: foxglove.Context, listener: Listener, caps: list[Capability]) -> Any:
    try:
        return foxglove.start_server(name="shoe_floor_ros", host=args.host, port=args.port,
                                     capabilities=caps, server_listener=listener, context=ctx,
                                     message_backlog_size=args.backlog)
    except Exception as exc:  # noqa: BLE001 - the SDK raises one error type per platform
        raise ConfigError(f"cannot serve on {args.host}:{args.port}: {exc}") from None


def _serve_live(args: Any, ctx: foxglove.Context, hub: ViewHub, listener: Listener) -> int:
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    from shoe_floor_ros.view.live import ViewNode

    rclpy.init(args=sys.argv[:1])
    signal.signal(signal.SIGTERM, lambda *_: rclpy.try_shutdown())
    server = _start(args, ctx, listener, [])
    node = ViewNode(hub, tuple(args.feet))
    hub.advertise_events(tuple(args.feet))
    hub.set_floor(hub.floor)
    _announce(server, args.host, hub, f"live: {len(node.subs)} topics of feet {','.join(args.feet)}",
              args.priority)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        print(f"[view] stopped: {json.dumps(hub.stats)}", flush=True)
        node.destroy_node()
        rclpy.try_shutdown()
        server.stop()
    return 0


def _serve_bag(args: Any, ctx: foxglove.Context, hub: ViewHub, listener: Listener,
               stopping: dict[str, bool]) -> int:
    from shoe_floor_ros.view.playback import BagSource, floor_from_metadata, play

    params = load_params_file(args.params_file) if args.analyze and args.params_file else None
    src = BagSource(args.bag, ({} if params is None else params) if args.analyze else None, args.feet)
    floor = floor_from_metadata(src.custom_data, src.path)
    if floor is not None:
        hub.floor = floor
    server = _start(args, ctx, listener, [Capability.Time])
    for topic, msgtype in sorted(src.topics.items()):
        hub.advertise(topic, msgtype)
    hub.set_floor(hub.floor)
    _announce(server, args.host, hub, f"bag {src.path} ({len(hub.channels)} channels, "
                                      f"rate {args.rate:g}{', analysed' if args.analyze else ''})",
              args.priority)
    last_log = {"ns": 0}

    def idle() -> None:
        if hub.tick() and last_log["ns"]:
            server.broadcast_time(last_log["ns"])

    def feed(it: tuple[int, str, str, bytes]) -> None:
        last_log["ns"] = it[0]
        hub.on_message(it[1], it[2], it[3], it[0])

    try:
        if not _wait_subscribed(args, hub, listener, stopping):
            return 1
        hub.tick(force=True)        # subscriptions so far are served from the start, not resent
        while True:
            n = play(src.items(), feed, idle, args.rate, hub.period_s / 2, lambda: stopping["now"])
            hub.tick(force=True)
            print(f"[view] played {n} messages of {src.path}: {json.dumps(hub.stats)}", flush=True)
            if not args.loop or stopping["now"]:
                break
        while not args.exit_at_end and not stopping["now"]:
            hub.tick()                                     # keep serving; resends to late clients
            time.sleep(hub.period_s / 2)
    except KeyboardInterrupt:
        pass
    finally:
        src.close()
        server.stop()
    return 0


def _wait_subscribed(args: Any, hub: ViewHub, listener: Listener, stopping: dict[str, bool]) -> bool:
    """Hold playback until a client subscribes (``any``), to every channel (``all``), or not."""
    if args.wait_subscribed == "none":
        return True
    want = {c.id() for c in hub.channels.values()}
    deadline = time.monotonic() + args.wait_timeout
    print(f"[view] waiting for a client to subscribe to {args.wait_subscribed} channel(s)", flush=True)
    while not stopping["now"]:
        got = listener.subscribed & want
        if (got and args.wait_subscribed == "any") or got == want:
            return True
        if time.monotonic() > deadline:
            print(f"[view] ERROR: {len(got)} of {len(want)} channels subscribed after "
                  f"{args.wait_timeout:g} s", file=sys.stderr, flush=True)
            return False
        hub.tick()
        time.sleep(0.02)
    return False
