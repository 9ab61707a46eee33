"""The offline pipeline's stages in a chain of worker threads, in exactly the serial run's order.

:meth:`Pipeline.dispatch <shoe_floor_ros.offline.pipeline.Pipeline.dispatch>` runs depth-first:
a stage's outputs reach the stages after it before the next input does. So each stage's input
sequence is fixed, and a linear chain reproduces it: worker ``k`` owns a contiguous slice of
the stages; for each incoming envelope it runs its routed stages on it (their outputs go, in the
same depth-first way, to its own later stages), appending every output and then the envelope
itself to a forward list, which the next worker receives in chunks (bounded queues). Every
stage thus sees the serial sequence of envelopes; the stages' state is touched by one thread
only. ``finish`` stays serial, after every worker has drained.

The gain is what releases the GIL: numba kernels compiled ``nogil=True``, OpenCV, NumPy on
large arrays; Python between them runs one thread at a time. The contract this needs of a stage:
a core output it emits is not changed afterwards (a later stage, or the lazy message encode of
:class:`~shoe_floor_ros.offline.pipeline.Envelope`, may read it in another thread while the
emitter goes on); ``test/test_threaded_pipeline.py`` checks threaded == serial on every bag.

A stage raising in a worker stops every thread (no queue is waited on forever: waits poll a
stop flag) and the caller gets one :class:`StageError` naming the stage, chained to the cause;
an error of the feed (a corrupt bag) is re-raised as it is, after the workers stopped.
"""

from __future__ import annotations

import queue
import sys
import threading
import time
from collections.abc import Iterable, Mapping, Sequence
from itertools import combinations, pairwise
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from shoe_floor_ros.offline.pipeline import Envelope, Pipeline, Stage

#: envelopes per chunk handed from one thread to the next (few queue operations per pass)
CHUNK = 32
#: chunks a queue holds before its producer waits (bounds memory on a slow consumer)
QUEUE_CHUNKS = 64
#: how often a waiting thread looks at the stop flag [s] (only matters once one has failed)
POLL_S = 0.05
#: the interpreter's GIL switch interval during a run [s] (CPython's default 5 ms): a worker back
#: from a GIL-free kernel waits at most about this long for one running Python (the convoy
#: effect); restored after the run. As the live alert chain's (``nodes/alert_chain.py``).
SWITCH_INTERVAL_S = 0.0005

#: cost of the heavy stages per message of their busiest bag input [ms] (``bench throughput``
#: per-stage times per pass / messages; only the ratios matter): the plan balances with them
STAGE_COST: dict[str, float] = {"VisionStage": 3.1, "PressureStage": 0.15, "SlipStage": 0.16,
                                "RcofFootStage": 0.017}
#: a split into threads is used only if it is predicted this much faster than one thread (the
#: serial cost / the costliest thread's): the hand-over and the GIL waits of the threads stretch
#: each stage's time (38-127 % in the idle runs of docs/benchmarks.md), so a lopsided split (one
#: stage carrying nearly all the work, as the vision stage does on a camera bag) measured slower
#: than serial
MIN_GAIN = 1.25


class StageError(RuntimeError):
    """A stage raised in a worker thread: names the stage, the envelope; ``__cause__`` = why."""

    def __init__(self, stage: str, topic: str, log_time_ns: int, exc: BaseException) -> None:
        super().__init__(f"offline stage {stage!r} failed on {topic} (log time {log_time_ns} ns): "
                         f"{type(exc).__name__}: {exc}")
        self.stage = stage


class _StoppedError(Exception):
    """Another thread failed (or the feed ended early): unwind without a second error."""


def plan_groups(stages: Sequence[Stage], threads: int,
                counts: Mapping[str, int] | None = None) -> list[tuple[int, int]]:
    """Contiguous ``[lo, hi)`` slices of ``stages``, at most ``threads``, balancing the estimated
    cost (:data:`STAGE_COST` x the messages of a stage's busiest bag input, ``counts``: topic ->
    messages; without counts every heavy stage weighs its cost once). A slice starts at a heavy
    stage. With counts, one slice (serial) unless the split gains :data:`MIN_GAIN`."""
    n = len(stages)
    cost = [_cost(st, counts) for st in stages]
    cuts = [i for i in range(1, n) if cost[i] > 0]            # a slice may start there
    best: tuple[float, list[int]] = (sum(cost), [])
    k = min(max(threads, 1), len(cuts) + 1) - 1
    # few stages, few threads: try every choice of k cut points (C(cuts, k) is small)
    for chosen in combinations(cuts, k):
        bounds = [0, *chosen, n]
        worst = max(sum(cost[a:b]) for a, b in pairwise(bounds))
        if worst < best[0] - 1e-12:
            best = (worst, list(chosen))
    if counts is not None and best[0] > 0 and sum(cost) / best[0] < MIN_GAIN:
        return [(0, n)]
    bounds = [0, *best[1], n]
    return list(pairwise(bounds))


def describe_plan(stages: Sequence[Stage], groups: list[tuple[int, int]]) -> str:
    """``rcof_left+rcof+vision | pressure_left | ...``: the threads of a plan."""
    return " | ".join("+".join(st.name for st in stages[lo:hi]) for lo, hi in groups)


def _cost(st: Stage, counts: Mapping[str, int] | None) -> float:
    per = STAGE_COST.get(type(st).__name__, 0.0)
    if per == 0.0:
        return 0.0
    if counts is None:
        return per
    return per * max((counts.get(t, 0) for t in st.inputs), default=0)


class ThreadedRun:
    """One pass of a pipeline's stages in ``groups`` (worker threads, :func:`plan_groups`).

    Built by :meth:`Pipeline.run_chunks <shoe_floor_ros.offline.pipeline.Pipeline.run_chunks>`;
    :meth:`run` feeds the chunks from the calling thread and returns once every worker drained.
    """

    def __init__(self, pipe: Pipeline, groups: list[tuple[int, int]]) -> None:
        self.pipe = pipe
        self.stop = threading.Event()
        self.error: BaseException | None = None
        self._lock = threading.Lock()
        self.queues = [queue.Queue[list["Envelope"] | None](maxsize=QUEUE_CHUNKS) for _ in groups]
        self.workers = [_Worker(self, lo, hi, self.queues[k],
                                self.queues[k + 1] if k + 1 < len(groups) else None)
                        for k, (lo, hi) in enumerate(groups)]
        #: stage index -> its worker (the pipeline routes a stage's emits through it)
        self.owner: list[_Worker] = [w for w in self.workers for _ in range(w.lo, w.hi)]
        #: CPU time of each thread in the run [s]: ``feed`` (the caller's) and each worker's
        self.cpu_s: dict[str, float] = {}

    # ------------------------------------------------------------------ queues
    def put(self, q: queue.Queue[list[Envelope] | None], item: list[Envelope] | None) -> None:
        while True:
            if self.stop.is_set():
                raise _StoppedError
            try:
                q.put(item, timeout=POLL_S)
                return
            except queue.Full:
                continue

    def get(self, q: queue.Queue[list[Envelope] | None]) -> list[Envelope] | None:
        while True:
            if self.stop.is_set():
                raise _StoppedError
            try:
                return q.get(timeout=POLL_S)
            except queue.Empty:
                continue

    def fail(self, exc: BaseException) -> None:
        with self._lock:
            if self.error is None:
                self.error = exc
        self.stop.set()

    # ------------------------------------------------------------------ run
    def run(self, chunks: Iterable[list[Envelope]]) -> int:
        """Feed ``chunks`` (lists of bag envelopes, in order) through the chain; the number fed."""
        threads = [threading.Thread(target=w.loop, name=f"offline-{w.name}", daemon=True)
                   for w in self.workers]
        switch = sys.getswitchinterval()
        sys.setswitchinterval(min(switch, SWITCH_INTERVAL_S))
        cpu0 = time.thread_time()
        started: list[threading.Thread] = []
        n = 0
        try:
            for t in threads:
                t.start()
                started.append(t)
            first = self.queues[0]
            for chunk in chunks:
                for i in range(0, len(chunk), CHUNK):
                    self.put(first, chunk[i:i + CHUNK])
                n += len(chunk)
            self.put(first, None)
            for t in threads:
                while t.is_alive() and not self.stop.is_set():
                    t.join(POLL_S)
        except _StoppedError:
            pass
        except BaseException as exc:  # noqa: BLE001 - the feed failed (bad bag), or ^C: re-raised
            self.fail(exc)
        finally:
            self.stop.set()                # every worker unwinds: none waits on a queue forever
            for t in started:
                t.join()
            sys.setswitchinterval(switch)
        self.cpu_s = {"feed": time.thread_time() - cpu0, **{w.name: w.cpu_s for w in self.workers}}
        if self.error is not None:
            raise self.error
        return n


class _Worker:
    """One thread: the stages ``[lo, hi)`` over what the thread before it forwards."""

    def __init__(self, run: ThreadedRun, lo: int, hi: int,
                 inbox: queue.Queue[list[Envelope] | None],
                 outbox: queue.Queue[list[Envelope] | None] | None) -> None:
        self.run, self.lo, self.hi, self.inbox, self.outbox = run, lo, hi, inbox, outbox
        stages = run.pipe.stages
        self.stages = stages
        self.name = "+".join(st.name for st in stages[lo:hi])
        routes = run.pipe.routes
        #: topic -> this worker's routed stage indices
        self.local = {t: [i for i in idx if lo <= i < hi] for t, idx in routes.items()}
        #: topics a later worker consumes (others are not forwarded)
        self.forward = {t for t, idx in routes.items() if any(i >= hi for i in idx)}
        self.out: list[Envelope] = []
        self.cpu_s = 0.0

    def dispatch(self, env: Envelope, start: int) -> None:
        """``env`` to this worker's routed stages after ``start`` (depth-first), then onward."""
        for i in self.local.get(env.topic, ()):
            if i > start:
                st = self.stages[i]
                try:
                    st.on_message(env)
                except (StageError, _StoppedError):
                    raise
                except Exception as exc:
                    raise StageError(st.name, env.topic, env.log_time_ns, exc) from exc
        if env.topic in self.forward:
            self.out.append(env)

    def loop(self) -> None:
        run = self.run
        cpu0 = time.thread_time()
        try:
            while True:
                chunk = run.get(self.inbox)
                if chunk is None:
                    break
                for env in chunk:
                    self.dispatch(env, -1)
                if self.out and self.outbox is not None:
                    out, self.out = self.out, []
                    for i in range(0, len(out), CHUNK):
                        run.put(self.outbox, out[i:i + CHUNK])
                self.out = []
            if self.outbox is not None:
                run.put(self.outbox, None)
        except _StoppedError:
            pass
        except BaseException as exc:  # noqa: BLE001 - re-raised in the calling thread
            run.fail(exc)
        finally:
            self.cpu_s = time.thread_time() - cpu0

