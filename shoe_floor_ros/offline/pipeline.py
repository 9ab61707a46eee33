"""Offline pipeline: run the numerical core over a bag directly, without DDS.

A :class:`Stage` is the offline twin of a node: it consumes topics and may emit outputs on
topics of its own, dispatched at once, in order, to the stages after it (an in-process bus).
Bag messages arrive decoded by rosbags; they have the same field names as rclpy messages, so
one converter (``shoe_floor_ros.msgconv``) serves both a live node and its stage, and the same
core code runs on the same inputs. A stage's outputs replace any recorded copy of those topics in
the bag (when the pressure stage runs, the bag's pressure fields are ignored), so a bag
recorded from the live graph can be recomputed and compared.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from shoe_floor_ros.bag.reader import BagReader


class Envelope:
    """One item on the bus: an absolute topic, its log time and the payload (a message).

    A processor stage hands on its core output instead (``value``, what the consumer's decoder
    would make of the message, :mod:`shoe_floor_ros.processors.values`); the message is then
    built only if a stage reads ``payload`` (once, on first access: read it in ``on_message``).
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


@dataclass
class Pipeline:
    stages: Sequence[Stage]
    _routes: dict[str, list[int]] = field(default_factory=lambda: defaultdict(list))

    def __post_init__(self) -> None:
        for i, st in enumerate(self.stages):
            st.bind(self)
            for t in st.inputs:
                self._routes[t].append(i)

    @property
    def produced(self) -> set[str]:
        return {t for st in self.stages for t in st.outputs}

    def dispatch(self, env: Envelope, after: Stage | None = None) -> None:
        start = -1 if after is None else self.stages.index(after)
        for i in self._routes.get(env.topic, ()):
            if i > start:
                self.stages[i].on_message(env)

    def run_bag(self, bag: str | Path, progress: bool = True, feed: str = "columns") -> int:
        """Feed every bag message that a stage consumes (and no stage produces). Returns count.

        ``feed="columns"`` (default): the sensor topics decoded as NumPy columns into the core
        values their decoders make (:mod:`shoe_floor_ros.offline.column_feed`), no Python
        message per sample; ``"messages"``: every message decoded by rosbags. Same outputs."""
        from shoe_floor_ros.offline.column_feed import iter_column_envelopes

        if feed not in ("columns", "messages"):
            raise ValueError(f"feed must be columns or messages, got {feed!r}")
        produced = self.produced
        wanted = [t for t in self._routes if t not in produced]
        n = 0
        with BagReader(bag) as reader:
            topics = [t for t in wanted if t in reader.topics]
            total = sum(n for t, n in reader.message_counts.items() if t in topics)
            bar = _progress(total, f"analyze {Path(bag).name}", progress)
            if feed == "columns":
                for chunk in iter_column_envelopes(reader, topics):
                    for env in chunk:
                        self.dispatch(env)
                    n += len(chunk)
                    bar.update(len(chunk))
            else:
                for msg in reader.messages(topics):
                    self.dispatch(Envelope(msg.topic, msg.log_time_ns, reader.decode(msg)))
                    n += 1
                    bar.update(1)
            bar.close()
        return n

    def run_envelopes(self, items: Iterable[Envelope]) -> int:
        n = 0
        for env in items:
            self.dispatch(env)
            n += 1
        return n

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


def _progress(total: int, desc: str, enabled: bool) -> Any:
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="msg", disable=not enabled, leave=False)
