"""Test isolation: every test session gets its own random ROS_DOMAIN_ID, discovery on loopback only.

Processes started by tests inherit the environment. Helpers wait on conditions (a line on a
child's stdout, matched subscriptions), never on fixed sleeps.
"""

from __future__ import annotations

import os
import random
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

os.environ["ROS_DOMAIN_ID"] = str(random.SystemRandom().randint(1, 101))
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.pop("ROS_STATIC_PEERS", None)
os.environ["PYTHONUNBUFFERED"] = "1"


class Proc:
    """A child process whose stdout+stderr lines are collected by a thread."""

    def __init__(self, args: list[str], cwd: Path = ROOT, env: dict | None = None) -> None:
        self.args = args
        self.lines: list[str] = []
        self._cv = threading.Condition()
        self.p = subprocess.Popen(args, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                  text=True, env={**os.environ, **(env or {})})
        self._t = threading.Thread(target=self._pump, daemon=True)
        self._t.start()

    def _pump(self) -> None:
        assert self.p.stdout is not None
        for line in self.p.stdout:
            with self._cv:
                self.lines.append(line.rstrip("\n"))
                self._cv.notify_all()
        with self._cv:
            self._cv.notify_all()

    def wait_for(self, text: str, timeout_s: float = 30.0, count: int = 1) -> list[str]:
        """Block until ``count`` output lines contain ``text``; fail with the output otherwise."""
        deadline = time.monotonic() + timeout_s
        with self._cv:
            while True:
                hits = [ln for ln in self.lines if text in ln]
                if len(hits) >= count:
                    return hits
                left = deadline - time.monotonic()
                if left <= 0 or (self.p.poll() is not None and not self._t.is_alive()):
                    raise AssertionError(f"{text!r} x{count} not seen from {self.args}; output:\n"
                                         + "\n".join(self.lines[-60:]))
                self._cv.wait(min(left, 0.2))

    def wait(self, timeout_s: float = 30.0) -> int:
        """Wait for the process to exit by itself; return its exit code."""
        try:
            return self.p.wait(timeout_s)
        except subprocess.TimeoutExpired:
            raise AssertionError(f"{self.args} did not exit; output:\n" + self.output) from None

    def stop(self, timeout_s: float = 10.0) -> int:
        if self.p.poll() is None:
            self.p.send_signal(2)
            try:
                self.p.wait(timeout_s)
            except subprocess.TimeoutExpired:
                self.p.kill()
                self.p.wait()
        self._t.join(2)
        return self.p.returncode

    @property
    def output(self) -> str:
        return "\n".join(self.lines)


@pytest.fixture
def spawn() -> Iterator:
    procs: list[Proc] = []

    def _spawn(*args: str, env: dict | None = None) -> Proc:
        pr = Proc([*args], env=env)
        procs.append(pr)
        return pr

    yield _spawn
    for pr in procs:
        pr.stop()


@pytest.fixture
def shoe_floor() -> list[str]:
    """Command prefix that runs the CLI with this interpreter."""
    return [sys.executable, "-m", "shoe_floor_ros.cli.main"]
