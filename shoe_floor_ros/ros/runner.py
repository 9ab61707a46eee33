"""Run node classes in this process: init, spin, clean shutdown on SIGINT/SIGTERM, exit code."""

from __future__ import annotations

import signal
import sys
from collections.abc import Callable, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

from shoe_floor_ros.config import ConfigError
from shoe_floor_ros.ros.fastdds_profile import ensure_profile


def spin_nodes(factories: Sequence[Callable[[], Node]], args: list[str] | None = None) -> int:
    """Create nodes from ``factories`` and spin them on one SingleThreadedExecutor.

    Returns a process exit code: 0 after SIGINT/SIGTERM, 2 for a configuration error.
    A node may define ``close()``; it is called before the node is destroyed.
    """
    ensure_profile()  # 16 MiB SHM segments for camera frames, before the first participant
    rclpy.init(args=sys.argv if args is None else args)
    signal.signal(signal.SIGTERM, lambda *_: rclpy.try_shutdown())
    nodes: list[Node] = []
    try:
        executor = SingleThreadedExecutor()
        for factory in factories:
            node = factory()
            nodes.append(node)
            executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr, flush=True)
        return 2
    finally:
        for node in nodes:
            close = getattr(node, "close", None)
            if callable(close):
                close()
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


def run_node(factory: Callable[[], Node]) -> int:
    """``main()`` of a node module: one node, arguments from the command line."""
    return spin_nodes([factory])
