"""Bag mode: the messages of a recorded bag, read with the project's :class:`BagReader`, fed to
the hub with the bag's timing (log-time gaps divided by ``rate``); the hub's timer runs between
messages, so frames are rendered at the same rate as live.

With ``analyze``, the offline twins of the nodes (``shoe-floor analyze``'s stages, the same core
code) compute the graph's outputs (pressure and friction fields, RCOF, alerts, gait events) from a
bag that holds only the sensor topics; they are served at the log times the pipeline gives them,
in place of any recorded copy.
"""

from __future__ import annotations

import heapq
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.bag.typestore import typestore
from shoe_floor_ros.core.friction.floors import from_custom_data
from shoe_floor_ros.offline.pipeline import Envelope, Pipeline, Stage
from shoe_floor_ros.topics import topic as contract_topic
from shoe_floor_ros.view.hub import FloorCof

Item = tuple[int, str, str, bytes]          # log time [ns], topic, msgtype, CDR


def floor_from_metadata(custom: dict[str, str], bag: Path) -> FloorCof | None:
    """The floor recorded in the bag's ``custom_data`` (``floor_name``, ``floor_mu_static``,
    ``floor_mu_kinetic``), or None; unreadable entries are named on stderr and ignored."""
    try:
        fc = from_custom_data(custom, f"{bag.name} metadata")
    except ValueError as exc:
        print(f"[view] WARNING: {bag}: {exc}; the floor's COF is not taken from the bag",
              file=sys.stderr, flush=True)
        return None
    return None if fc is None else FloorCof.of(fc)


class _Collect(Stage):
    """Serialises every output of the stages before it."""

    name = "view_collect"

    def __init__(self, topics: tuple[str, ...]) -> None:
        super().__init__()
        self.inputs = topics
        self.items: list[Item] = []
        self._store = typestore()

    def on_message(self, env: Envelope) -> None:
        msgtype = contract_topic(env.topic).msgtype
        self.items.append((env.log_time_ns, env.topic, msgtype,
                           bytes(self._store.serialize_cdr(env.payload, msgtype))))


def analyzed(bag: Path, params: dict[str, Any], feet: list[str]) -> tuple[list[Item], set[str]]:
    """The outputs of the offline stages over ``bag`` (sorted by log time) and their topics."""
    from shoe_floor_ros.cli.analyze import build_stages

    stages = [s for s in build_stages(params, feet) if s.outputs]
    produced = tuple(sorted({t for s in stages for t in s.outputs}))
    collect = _Collect(produced)
    pipe = Pipeline([*stages, collect])
    pipe.run_bag(bag, progress=False)
    pipe.finish(None)
    collect.items.sort(key=lambda it: it[0])
    return collect.items, set(produced)


class BagSource:
    """The items of one bag (optionally with the analysed outputs) in log-time order."""

    def __init__(self, bag: str | Path, analyze_params: dict[str, Any] | None = None,
                 feet: list[str] | None = None) -> None:
        self.path = Path(bag)
        self.reader = BagReader(self.path)
        self.extra: list[Item] = []
        self.replaced: set[str] = set()
        if analyze_params is not None:
            self.extra, self.replaced = analyzed(self.path, analyze_params, feet or ["left"])
        self.topics = {t: m for t, m in self.reader.topics.items() if t not in self.replaced}
        self.topics.update({t: m for _, t, m, _ in self.extra})
        self.custom_data: dict[str, str] = dict(getattr(self.reader, "custom_data", {}) or {})

    def items(self) -> Iterator[Item]:
        recorded = ((m.log_time_ns, m.topic, m.msgtype, m.rawdata)
                    for m in self.reader.messages([t for t in self.reader.topics
                                                   if t not in self.replaced]))
        return heapq.merge(recorded, iter(self.extra), key=lambda it: it[0])

    def close(self) -> None:
        self.reader.close()


def play(items: Iterator[Item], on_item: Callable[[Item], None], idle: Callable[[], None],
         rate: float, tick_s: float, stop: Callable[[], bool] = lambda: False) -> int:
    """Feed items with their log-time gaps / ``rate`` (``rate`` <= 0: as fast as possible);
    ``idle`` runs at least every ``tick_s`` while waiting. Returns the items fed."""
    n = 0
    t0_wall = time.perf_counter()
    t0_log: int | None = None
    for it in items:
        if stop():
            break
        if t0_log is None:
            t0_log = it[0]
        if rate > 0:
            due = t0_wall + (it[0] - t0_log) * 1e-9 / rate
            while (left := due - time.perf_counter()) > 0:
                idle()
                time.sleep(min(left, tick_s))
        on_item(it)
        n += 1
        idle()
    return n
