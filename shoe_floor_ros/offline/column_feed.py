"""The offline pipeline's input without a Python message per sample.

The sensor topics of a bag (``WrenchStamped``, ``PsecrReadings``) are decoded as NumPy columns
(:mod:`shoe_floor_ros.bag.columns`) and handed to the processor stages as the core values their
decoders would make of each message (``Envelope.value``, :mod:`shoe_floor_ros.processors.values`),
in the bag's order; any other topic, or a sensor topic whose layout varies, is decoded per
message as before. The analysis is the same (``test/test_column_feed.py``: equal outputs).
:meth:`~shoe_floor_ros.offline.pipeline.Pipeline.run_bag` (``shoe-floor analyze``) feeds this, in
chunks of :data:`CHUNK_MESSAGES` messages.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from shoe_floor_ros.bag.columns import ColumnError, columns, stamps_ns
from shoe_floor_ros.bag.reader import BagMessage, BagReader
from shoe_floor_ros.core.interfaces import CalibratedPsecrFrame, Stamped, StampedWrench
from shoe_floor_ros.offline.pipeline import Envelope


def _wrenches(c: dict[str, np.ndarray]) -> list[Any]:
    cols = [stamps_ns(c).tolist()] + [c[f"wrench.{k}.{a}"].tolist()
                                      for k in ("force", "torque") for a in "xyz"]
    return [StampedWrench(*row) for row in zip(*cols, strict=True)]


def _psecr(c: dict[str, np.ndarray]) -> list[Any]:
    def per_unit(name: str, dtype: Any) -> np.ndarray:     # (n, units), also for one unit
        a = c[name].astype(dtype)
        return a.reshape(a.shape[0], -1)

    force, status = per_unit("force_n", float), per_unit("status", np.uint8)
    ux, uy = per_unit("unit_x_m", float), per_unit("unit_y_m", float)
    sec = per_unit("section_index", np.int64)
    widths = {a.shape[1] for a in (force, status, ux, uy, sec)}
    if len(widths) != 1:        # every message malformed: the per-message decoder counts them
        raise ColumnError(f"PsecrReadings arrays disagree in length: {sorted(widths)}")
    return [Stamped(s, CalibratedPsecrFrame(force[i], status[i], ux[i], uy[i], sec[i]))
            for i, s in enumerate(stamps_ns(c).tolist())]


#: message type -> columns -> the core value of each message (the topic's decoder's output)
VALUES: dict[str, Callable[[dict[str, np.ndarray]], list[Any]]] = {
    "geometry_msgs/msg/WrenchStamped": _wrenches,
    "shoe_floor_msgs/msg/PsecrReadings": _psecr,
}


#: messages read before a chunk is converted (bounds memory on long recordings)
CHUNK_MESSAGES = 50_000


def iter_column_envelopes(reader: BagReader, topics: list[str],
                          chunk_messages: int = CHUNK_MESSAGES) -> Iterator[list[Envelope]]:
    """The messages of an open bag on ``topics``, in order, as lists of envelopes of at most
    ``chunk_messages``: column-decoded values where :data:`VALUES` knows the type (per chunk, so
    a chunk whose layout varies falls back alone), decoded messages otherwise."""
    order: list[tuple[str, int]] = []
    raw: dict[str, list[bytes]] = defaultdict(list)
    msgtype: dict[str, str] = {}
    for m in reader.messages([t for t in topics if t in reader.topics]):
        order.append((m.topic, m.log_time_ns))
        raw[m.topic].append(m.rawdata)
        msgtype[m.topic] = m.msgtype
        if len(order) >= chunk_messages:
            yield _envelopes(reader, order, raw, msgtype)
            order, raw = [], defaultdict(list)
    if order:
        yield _envelopes(reader, order, raw, msgtype)


def _envelopes(reader: BagReader, order: list[tuple[str, int]], raw: dict[str, list[bytes]],
               msgtype: dict[str, str]) -> list[Envelope]:
    values: dict[str, list[Any]] = {}
    as_values: set[str] = set()
    for topic, data in raw.items():
        conv = VALUES.get(msgtype[topic])
        if conv is not None:
            try:
                values[topic] = conv(columns(data, msgtype[topic]))
                as_values.add(topic)
                continue
            except ColumnError:
                pass
        values[topic] = [reader.decode(BagMessage(topic, msgtype[topic], 0, d)) for d in data]
    index: dict[str, int] = defaultdict(int)
    out: list[Envelope] = []
    for topic, log_ns in order:
        v = values[topic][index[topic]]
        index[topic] += 1
        out.append(Envelope(topic, log_ns, value=v) if topic in as_values
                   else Envelope(topic, log_ns, v))
    return out


def column_envelopes(bag: str | Path, topics: list[str]) -> list[Envelope]:
    """The bag's messages on ``topics``, in order, as envelopes (:func:`iter_column_envelopes`)."""
    with BagReader(bag) as reader:
        return [e for chunk in iter_column_envelopes(reader, topics) for e in chunk]
