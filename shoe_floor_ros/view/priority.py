"""Lower the viewer's CPU priority below the alert chain's, for every thread of the process.

``nice`` (1..19) weighs the viewer against the graph (nice +10: about a tenth of a core's share
against a node at 0); ``SCHED_IDLE`` (Linux) goes further: the viewer then runs only on CPU time
no other task wants. Both apply to the threads that exist (``/proc/self/task``) and are inherited
by threads started later (the WebSocket server's, rclpy's).
"""

from __future__ import annotations

import os
from pathlib import Path


def lower_priority(nice: int, sched_idle: bool) -> str:
    """Apply to every thread; returns a description ("nice 10, SCHED_IDLE")."""
    tids = [int(t) for t in os.listdir("/proc/self/task")] if Path("/proc/self/task").is_dir() else [0]
    done = []
    if nice:
        for tid in tids:
            try:
                os.setpriority(os.PRIO_PROCESS, tid, max(os.getpriority(os.PRIO_PROCESS, tid), nice))
            except OSError:
                pass            # a thread that has ended meanwhile
        done.append(f"nice {os.getpriority(os.PRIO_PROCESS, 0)}")
    if sched_idle and hasattr(os, "SCHED_IDLE"):
        for tid in tids:
            try:
                os.sched_setscheduler(tid, os.SCHED_IDLE, os.sched_param(0))
            except OSError:
                pass
        done.append("SCHED_IDLE")
    return ", ".join(done) or "normal priority"
