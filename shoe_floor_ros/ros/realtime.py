"""Real-time scheduling of a hot thread: SCHED_FIFO priority and CPU affinity.

Called by the thread itself (Linux applies both to the calling thread only, so the rest of the
process, its executor and DDS threads, keeps normal scheduling and cannot starve it, nor be
starved by it beyond the thread's own work). SCHED_FIFO needs root or CAP_SYS_NICE; without it
a warning names the reason and the thread keeps the normal policy.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any


def set_normal_scheduling() -> None:
    """SCHED_OTHER on every CPU for the calling thread (a new process's main thread: the threads
    it then starts inherit it), whatever the thread that started the process ran under."""
    if hasattr(os, "sched_setscheduler"):
        try:
            os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
        except OSError:
            pass
    if hasattr(os, "sched_setaffinity"):
        try:
            os.sched_setaffinity(0, range(os.cpu_count() or 1))
        except OSError:
            pass


def helper_executor_priority(executor_priority: int, worker_priority: int) -> int:
    """SCHED_FIFO priority of a helper process's executor thread beside its worker thread at
    ``worker_priority``: the node's ``executor_priority``, kept below the worker's (0 = normal
    scheduling when the worker runs at normal scheduling, or at priority 1)."""
    return max(min(executor_priority, worker_priority - 1), 0)


def set_thread_realtime(priority: int, cpus: Sequence[int], logger: Any) -> str:
    """SCHED_FIFO ``priority`` (0 = leave the policy alone) and affinity to ``cpus`` (empty =
    any CPU) for the calling thread. Returns what was applied, for the node's startup line."""
    done: list[str] = []
    wanted = sorted({int(c) for c in cpus if int(c) >= 0})
    if wanted and hasattr(os, "sched_setaffinity"):
        avail = os.sched_getaffinity(0)
        use = [c for c in wanted if c in avail]
        if not use:
            logger.warning(f"cpu affinity {wanted}: none of them is available ({sorted(avail)}); "
                           "the thread may run on any CPU")
        else:
            if len(use) < len(wanted):
                logger.warning(f"cpu affinity {wanted}: only {use} available")
            os.sched_setaffinity(0, use)
            done.append(f"cpus {use}")
    if priority > 0 and hasattr(os, "sched_setscheduler"):
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
            done.append(f"SCHED_FIFO {priority}")
        except (OSError, ValueError) as exc:
            logger.warning(f"thread stays at normal priority (SCHED_FIFO {priority} needs root or "
                           f"CAP_SYS_NICE: {exc})")
    return ", ".join(done) or "normal scheduling"
