"""Waiting for discovery before streaming (used by ``shoe-floor replay`` and ``camera_source``).

DDS matches the two ends of a topic independently: a publisher may count a subscription a few
milliseconds (on a loaded machine, tens) before that subscriber has matched the publisher, and a
best-effort sample sent in between is lost. So after every publisher sees its subscribers we wait
``settle_s`` more before the first sample; measured on this project's 2-vCPU VM, 0.3 s removed
the first-sample losses that showed up under CI load.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

MATCH_SETTLE_S = 0.3


def wait_matched(counts: Callable[[], list[int]], need: Callable[[int], int] | int, timeout_s: float,
                 stop: threading.Event | None = None, settle_s: float = MATCH_SETTLE_S) -> bool:
    """Wait until ``counts()[i] >= need(i)`` for every publisher i, then ``settle_s``."""
    want = (lambda i: need) if isinstance(need, int) else need
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and not (stop is not None and stop.is_set()):
        if all(c >= want(i) for i, c in enumerate(counts())):
            (stop.wait if stop is not None else time.sleep)(settle_s)
            return True
        time.sleep(0.01)
    return False
