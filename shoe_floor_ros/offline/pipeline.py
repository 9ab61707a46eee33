"""Offline pipeline: run the numerical core over a bag directly, without DDS.

A :class:`Stage` is the offline twin of a node: it consumes topics and may emit outputs on
topics of its own, dispatched at once, in order, to the stages after it (an in-process bus).
Bag messages arrive decoded by rosbags; they have the same field names as rclpy messages, so
one converter (``shoe_floor_ros.msgconv``) serves both a live node and its stage, and the same
core code runs on the same inputs. A stage's outputs replace any recorded copy of those topics in
the bag (when the pressure stage runs, the bag's pressure fields are ignored), so a bag
recorded from the live graph can be recomputed and compared.

``threads`` > 1 (:meth:`Pipeline.run_bag`, ``shoe-floor analyze --threads N``): the stages run
in a chain of worker threads with the serial run's order exactly
(:mod:`shoe_floor_ros.offline.threaded`); ``threads=1``, the default, is the serial depth-first
dispatch (on this project's 2-core machine the threaded chain measured no faster: ``bench
throughput``, docs/benchmarks.md).
"""

from __future__ import annotations

from collections import Counter, defaultdict
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from shoe_floor_ros.bag.reader import BagReader

if TYPE_CHECKING:
    from shoe_floor_ros.offline.threaded import ThreadedRun


def default_threads() -> int:
    """Threads of the offline analysis by default: 1 (serial). The stages' Python between their
    GIL-free kernels runs one thread at a time, and on the 2-core machine the threaded chain
    measured 0.73-1.20x of serial when idle and 0.84-1.15x under load (``bench throughput``,
    docs/benchmarks.md), for about 1.3-1.5 cores of CPU instead of one; ``--threads 2`` runs it."""
    return 1


class Envelope:
    """One item on the bus: an absolute topic, its log time and the payload (a message).

    A processor stage hands on its core output instead (``value``, what the consumer's decoder
    would make of the message, :mod:`shoe_floor_ros.processors.values`); the message is then
    built only if a stage reads ``payload`` (once, on first access: read it in ``on_message``).
    A threaded run may build it in a later stage's thread: an emitted output is never changed.
    """

    __slots__ = ("_encode", "_payload", "log_time_ns", "topic", "value")

    def __init__(self, topic: str, log_time_ns: int, payload: Any = None, *,
                 value: Any = None, encode: Callable[[], Any] | None = None) -> None:
        self.topic = topic
        self.log_time_ns = log_time_ns
        self._payload = payload
        self.value = value
        self._encode = encode

    @property
    def payload(self) -> Any:
        if self._payload is None and self._encode is not None:
            self._payload = self._encode()
            self._encode = None
        return self._payload


class Stage:
    """Base class of an offline stage. Subclasses set ``name``, ``inputs`` and ``outputs``.

    ``inputs`` and ``outputs`` are absolute topic names (``/left/ft/total_wrench``).
    """

    name: str = "stage"
    inputs: tuple[str, ...] = ()
    outputs: tuple[str, ...] = ()

    def __init__(self) -> None:
        self._bus: Pipeline | None = None

    def bind(self, bus: Pipeline) -> None:
        self._bus = bus

    def emit(self, topic: str, log_time_ns: int, payload: Any) -> None:
        assert self._bus is not None, "stage not bound to a pipeline"
        self._bus.dispatch(Envelope(topic, log_time_ns, payload), after=self)

    def on_message(self, env: Envelope) -> None:  # pragma: no cover - interface
        raise NotImplementedError

    def finish(self, out_dir: Path | None) -> dict[str, Any]:
        """Flush state, write files into ``out_dir`` (if given), return summary figures."""
        return {}


#: bag messages per column-decoded chunk in a threaded run (the workers start on the first
#: chunk while the feed decodes the next; serial runs take the column feed's default)
THREADED_FEED_CHUNK = 2_000


@dataclass
class Pipeline:
    stages: Sequence[Stage]
    _routes: dict[str, list[int]] = field(default_factory=lambda: defaultdict(list))
    _index: dict[int, int] = field(default_factory=dict)
    _threaded: ThreadedRun | None = None
    #: CPU time per thread of the last threaded run [s] (``feed``: the calling thread's)
    thread_cpu_s: dict[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for i, st in enumerate(self.stages):
            st.bind(self)
            self._index[id(st)] = i
            for t in st.inputs:
                self._routes[t].append(i)

    @property
    def produced(self) -> set[str]:
        return {t for st in self.stages for t in st.outputs}

    @property
    def routes(self) -> Mapping[str, list[int]]:
        """Topic -> indices of the stages that consume it, in stage order."""
        return self._routes

    def dispatch(self, env: Envelope, after: Stage | None = None) -> None:
        start = -1 if after is None else self._index[id(after)]
        if self._threaded is not None:     # a stage's emit in a worker: its own thread goes on
            self._threaded.owner[start].dispatch(env, start)
            return
        for i in self._routes.get(env.topic, ()):
            if i > start:
                self.stages[i].on_message(env)

    def run_bag(self, bag: str | Path, progress: bool = True, feed: str = "columns",
                threads: int | None = None) -> int:
        """Feed every bag message that a stage consumes (and no stage produces). Returns count.

        ``feed="columns"`` (default): the sensor topics decoded as NumPy columns into the core
        values their decoders make (:mod:`shoe_floor_ros.offline.column_feed`), no Python
        message per sample; ``"messages"``: every message decoded by rosbags. Same outputs.
        ``threads``: worker threads (default :func:`default_threads`; 1 = serial dispatch in the
        calling thread); threaded, the calling thread reads and decodes the bag. Same outputs."""
        from shoe_floor_ros.offline.column_feed import CHUNK_MESSAGES, iter_column_envelopes

        if feed not in ("columns", "messages"):
            raise ValueError(f"feed must be columns or messages, got {feed!r}")
        produced = self.produced
        wanted = [t for t in self._routes if t not in produced]
        with BagReader(bag) as reader:
            topics = [t for t in wanted if t in reader.topics]
            counts = {t: n for t, n in reader.message_counts.items() if t in topics}
            groups = self.plan(default_threads() if threads is None else threads, counts)
            bar = _progress(sum(counts.values()), f"analyze {Path(bag).name}", progress)
            chunks: Iterable[list[Envelope]]
            if feed == "columns":
                chunks = iter_column_envelopes(
                    reader, topics, CHUNK_MESSAGES if len(groups) == 1 else THREADED_FEED_CHUNK)
            else:
                chunks = _batched((Envelope(m.topic, m.log_time_ns, reader.decode(m))
                                   for m in reader.messages(topics)), THREADED_FEED_CHUNK)
            n = self._run_chunks(_counted(chunks, bar), groups)
            bar.close()
        return n

    def run_envelopes(self, items: Iterable[Envelope], threads: int = 1) -> int:
        """Dispatch ``items`` (bag envelopes, in order); ``threads`` > 1: in worker threads
        (:mod:`shoe_floor_ros.offline.threaded`). Returns the count."""
        if threads <= 1:
            n = 0
            for env in items:
                self.dispatch(env)
                n += 1
            return n
        items = items if isinstance(items, list) else list(items)
        return self.run_chunks([items], threads, Counter(e.topic for e in items))

    def run_chunks(self, chunks: Iterable[list[Envelope]], threads: int = 1,
                   counts: Mapping[str, int] | None = None) -> int:
        """Dispatch lists of bag envelopes (in order) in ``threads`` threads, the plan balanced
        with ``counts`` (topic -> messages, :meth:`plan`). Returns the count."""
        return self._run_chunks(chunks, self.plan(threads, counts))

    def plan(self, threads: int, counts: Mapping[str, int] | None = None) -> list[tuple[int, int]]:
        """The stages' slices per worker thread for ``threads`` (one slice: serial)."""
        from shoe_floor_ros.offline.threaded import plan_groups

        return plan_groups(self.stages, threads, counts) if threads > 1 else [(0, len(self.stages))]

    def _run_chunks(self, chunks: Iterable[list[Envelope]], groups: list[tuple[int, int]]) -> int:
        if len(groups) == 1:
            n = 0
            for chunk in chunks:
                for env in chunk:
                    self.dispatch(env)
                n += len(chunk)
            return n
        from shoe_floor_ros.offline.threaded import ThreadedRun

        self._threaded = run = ThreadedRun(self, groups)
        try:
            return run.run(chunks)
        finally:
            self._threaded = None
            self.thread_cpu_s = run.cpu_s

    def finish(self, out_dir: Path | None) -> dict[str, Any]:
        if out_dir is not None:
            out_dir.mkdir(parents=True, exist_ok=True)
        summary: dict[str, Any] = {}
        for st in self.stages:
            key = st.name
            while key in summary:  # several stages of one kind (one per foot)
                key += "'"
            summary[key] = st.finish(out_dir)
        return summary


def _batched(items: Iterable[Envelope], size: int) -> Iterable[list[Envelope]]:
    batch: list[Envelope] = []
    for env in items:
        batch.append(env)
        if len(batch) >= size:
            yield batch
            batch = []
    if batch:
        yield batch


def _counted(chunks: Iterable[list[Envelope]], bar: Any) -> Iterable[list[Envelope]]:
    for chunk in chunks:
        yield chunk
        bar.update(len(chunk))


def _progress(total: int, desc: str, enabled: bool) -> Any:
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="msg", disable=not enabled, leave=False)
