"""Benchmark plumbing: the node under test in its own process, and this process's own rclpy
context (one node, one SingleThreadedExecutor) that listens to it."""

from __future__ import annotations

import signal
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any


class NodeProcess:
    """``python -m shoe_floor_ros.nodes.<module>`` with ``-p key:=value`` parameters; its output
    goes to a temporary file (never a pipe nobody reads: a full pipe would block the node)."""

    def __init__(self, module: str, params: dict[str, object], env: dict[str, str],
                 namespace: str = "/bench") -> None:
        args = [sys.executable, "-m", f"shoe_floor_ros.nodes.{module}", "--ros-args",
                "-r", f"__ns:={namespace}"]
        for key, value in params.items():
            args += ["-p", f"{key}:={value}"]
        self.log = tempfile.TemporaryFile()
        self.proc = subprocess.Popen(args, env=env, stdout=self.log, stderr=subprocess.STDOUT)

    def stop(self, timeout_s: float = 10.0) -> None:
        """Ctrl-C, then kill if it does not end within ``timeout_s``."""
        self.proc.send_signal(signal.SIGINT)
        try:
            self.proc.wait(timeout_s)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        self.log.close()

    def __enter__(self) -> NodeProcess:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


@contextmanager
def private_node(name: str) -> Iterator[tuple[Any, Any]]:
    """(node, executor) on a fresh rclpy context, shut down on exit."""
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor

    ctx = Context()
    rclpy.init(context=ctx, args=[sys.argv[0]])
    node = rclpy.create_node(name, context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    try:
        yield node, ex
    finally:
        ex.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
