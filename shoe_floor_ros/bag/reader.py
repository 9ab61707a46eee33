"""Read rosbag2 bags with rosbags ``AnyReader`` (custom types come from the definitions stored
in the bag, falling back to the shoe_floor_msgs typestore).

A bag whose ``metadata.yaml`` is missing, unreadable or stale (it does not match the MCAP data,
e.g. after a crash of the recorder) or whose MCAP files were never closed is still opened: with
one warning, from a tolerant scan of the MCAP data itself (``mcap_scan``: every intact chunk; a
truncated or damaged chunk is skipped). ``shoe-floor bag recover`` makes the repair permanent.
"""

from __future__ import annotations

import heapq
import logging
import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rosbags.highlevel import AnyReader

from shoe_floor_ros.bag import mcap_scan
from shoe_floor_ros.bag import metadata as meta
from shoe_floor_ros.bag.typestore import typestore
from shoe_floor_ros.bag.writer import BagError

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class BagMessage:
    topic: str
    msgtype: str
    log_time_ns: int
    rawdata: bytes


def mcap_files(path: Path) -> list[Path]:
    """The MCAP files of a bag directory in split order (``NAME_0.mcap``, ``NAME_1.mcap``, ...)."""
    if path.is_file():
        return [path]

    def key(p: Path) -> tuple[int, str]:
        m = re.search(r"_(\d+)$", p.stem)
        return (int(m.group(1)) if m else -1, p.name)

    return sorted((p for p in path.glob("*.mcap") if p.is_file()), key=key)


def scan_files(path: Path) -> list[mcap_scan.McapScan]:
    """Tolerant scans of every MCAP file of the bag; channels lost with a damaged chunk are
    rebuilt from ``metadata.yaml`` where that is sound (``mcap_scan.fill_missing_channels``)."""
    scans = [mcap_scan.scan(p) for p in mcap_files(path)]
    info = meta.read(path) if path.is_dir() else None
    topics = [(t["topic_metadata"]["name"], t["topic_metadata"]["type"])
              for t in (info or {}).get("topics_with_message_count", [])
              if isinstance(t, dict) and isinstance(t.get("topic_metadata"), dict)]
    if topics:
        store = typestore()
        for s in scans:
            mcap_scan.fill_missing_channels(
                s, topics, lambda msgtype: store.generate_msgdef(msgtype, ros_version=2)[0])
    return scans


class _Scanned:
    """The bag as found in its MCAP data (no metadata.yaml, no MCAP summary needed)."""

    def __init__(self, scans: list[mcap_scan.McapScan]) -> None:
        self.scans = scans

    def topics(self) -> dict[str, str]:
        out: dict[str, str] = {}
        for s in self.scans:
            for cid, ch in s.channels.items():
                out.setdefault(ch.topic, s.msgtype(cid) or "")
        return out

    def counts(self) -> dict[str, int]:
        out = dict.fromkeys(self.topics(), 0)
        for s in self.scans:
            for topic, n in s.topic_counts().items():
                out[topic] = out.get(topic, 0) + n
        return out

    def span(self) -> tuple[int, int]:
        refs = [c for s in self.scans for c in s.chunks if c.counts]
        if not refs:
            return 2**63 - 1, 0
        start = min(c.start_ns for c in refs)
        return start, max(c.end_ns for c in refs) - start + 1

    def messages(self, wanted: set[str] | None) -> Iterator[BagMessage]:
        def one(scan: mcap_scan.McapScan, ref: mcap_scan.ChunkRef) -> Iterator[tuple]:
            yield (ref.start_ns, -1, None)  # sentinel: chunks are decoded only when reached
            rows = []
            for i, m in enumerate(mcap_scan.chunk_messages(scan.path, ref)):
                ch = scan.channels.get(m.channel_id)
                if ch is None or (wanted is not None and ch.topic not in wanted):
                    continue
                rows.append((m.log_time, i, BagMessage(ch.topic, scan.msgtype(m.channel_id) or "",
                                                        m.log_time, m.data)))
            yield from sorted(rows, key=lambda r: (r[0], r[1]))

        sources = [one(s, c) for s in self.scans for c in s.chunks
                   if wanted is None or any(s.channels[cid].topic in wanted
                                            for cid in c.counts if cid in s.channels)]
        for _, _, msg in heapq.merge(*sources, key=lambda r: (r[0], r[1])):
            if msg is not None:
                yield msg


class BagReader:
    """Iterate a bag in log-time order; ``decode`` turns raw CDR into a rosbags message."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if not self.path.exists():
            raise BagError(f"{self.path}: bag not found")
        self._reader: Any = None
        self._scanned: _Scanned | None = None
        #: why the bag is read from its MCAP data (None: metadata and MCAP summary are sound)
        self.repaired: str | None = None
        try:
            self._reader = AnyReader([self.path], default_typestore=typestore())
            self._reader.open()
            reason = self._stale()
        except Exception as exc:  # noqa: BLE001 - rosbags raises several unrelated types
            reason = f"not a readable rosbag2 bag ({exc})"
        if reason is not None:
            self._open_scanned(reason)

    def _stale(self) -> str | None:
        """Why metadata.yaml does not describe the MCAP data (None: it does)."""
        if self.path.is_file():
            return None
        info = meta.read(self.path) or {}
        listed = {Path(p).name for p in info.get("relative_file_paths", [])}
        unlisted = [p.name for p in mcap_files(self.path) if p.name not in listed]
        if unlisted:
            return f"metadata.yaml is stale (it does not list {', '.join(unlisted)})"
        stored = 0
        for r in self._reader.readers:
            for storage in getattr(getattr(r, "storage", None), "storages", []):
                stats = getattr(storage, "statistics", None)
                stored += stats.message_count if stats is not None else 0
        said = int(info.get("message_count", 0))
        if stored != said:
            return f"metadata.yaml is stale (it says {said} messages, the MCAP data holds {stored})"
        return None

    def _open_scanned(self, reason: str) -> None:
        if self._reader is not None:
            try:
                self._reader.close()
            except Exception:  # noqa: BLE001
                pass
            self._reader = None
        scans = scan_files(self.path)
        if not any(s.channels for s in scans):
            found = "; ".join(f"{s.path.name}: {', '.join(s.problems)}" for s in scans)
            raise BagError(f"{self.path}: {reason}" + (f"; no MCAP data to read ({found})"
                                                       if found else "; no MCAP file"))
        self._scanned = _Scanned(scans)
        unclosed = [s.path.name for s in scans if not s.complete]
        if self.path.is_dir() and meta.read(self.path) is None:
            reason = "metadata.yaml missing or unreadable"
        elif unclosed and not reason.startswith("damaged"):
            reason = f"{', '.join(unclosed)} never closed (the recorder was killed?)"
        dropped = [f"{s.path.name}: {p}" for s in scans for p in s.problems
                   if "no summary" not in p]
        self.repaired = reason
        log.warning("%s: %s; read from the MCAP data itself (%d messages%s); "
                    "`shoe-floor bag recover %s` repairs it",
                    self.path, reason, self.message_count,
                    f"; {'; '.join(dropped)}" if dropped else "", self.path)

    @property
    def topics(self) -> dict[str, str]:
        """Topic -> message type."""
        if self._scanned is not None:
            return self._scanned.topics()
        return {c.topic: c.msgtype for c in self._reader.connections}

    @property
    def custom_data(self) -> dict[str, str]:
        """rosbag2 ``metadata.yaml`` ``custom_data`` (empty if the bag has none); without a
        readable metadata.yaml, the copy the writer stores at the start of each MCAP file."""
        info = meta.read(self.path) if self.path.is_dir() else None
        if info is not None:
            return meta.custom_data_of(info)
        if self._scanned is not None:
            for s in self._scanned.scans:
                if mcap_scan.CUSTOM_DATA_RECORD in s.metadata:
                    return dict(s.metadata[mcap_scan.CUSTOM_DATA_RECORD])
        return {}

    @property
    def message_counts(self) -> dict[str, int]:
        """Topic -> number of messages."""
        if self._scanned is not None:
            return self._scanned.counts()
        out: dict[str, int] = {}
        for c in self._reader.connections:
            out[c.topic] = out.get(c.topic, 0) + c.msgcount
        return out

    @property
    def message_count(self) -> int:
        return sum(self.message_counts.values())

    @property
    def duration_ns(self) -> int:
        if self._scanned is not None:
            return self._scanned.span()[1]
        return int(self._reader.duration)

    @property
    def start_time_ns(self) -> int:
        if self._scanned is not None:
            return self._scanned.span()[0]
        return int(self._reader.start_time)

    def messages(self, topics: Iterable[str] | None = None) -> Iterator[BagMessage]:
        wanted = None if topics is None else set(topics)
        if self._scanned is not None:
            yield from self._scanned.messages(wanted)
            return
        conns = [c for c in self._reader.connections if wanted is None or c.topic in wanted]
        t_last, at_last = -1, set[tuple[str, bytes]]()
        try:
            for conn, t_ns, raw in self._reader.messages(connections=conns):
                msg = BagMessage(conn.topic, conn.msgtype, int(t_ns), bytes(raw))
                if msg.log_time_ns != t_last:
                    t_last, at_last = msg.log_time_ns, set()
                at_last.add((msg.topic, msg.rawdata))
                yield msg
        except Exception as exc:  # noqa: BLE001 - a damaged chunk met mid-way (rosbags checks
            # CRCs only when it reads a chunk): go on from the intact chunks after it
            self._open_scanned(f"damaged MCAP data ({exc})")
            assert self._scanned is not None
            for msg in self._scanned.messages(wanted):
                if msg.log_time_ns > t_last or (msg.log_time_ns == t_last
                                                 and (msg.topic, msg.rawdata) not in at_last):
                    yield msg

    def decode(self, msg: BagMessage) -> Any:
        try:
            if self._scanned is not None:
                return typestore().deserialize_cdr(msg.rawdata, msg.msgtype)
            return self._reader.deserialize(msg.rawdata, msg.msgtype)
        except Exception as exc:  # noqa: BLE001
            raise BagError(f"{self.path}: cannot decode a {msg.msgtype} on {msg.topic} ({exc})") from None

    def close(self) -> None:
        if self._reader is not None:
            self._reader.close()

    def __enter__(self) -> BagReader:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
