"""Write rosbag2 MCAP bags that survive a crash (``mcap`` library writer, rosbag2 layout).

Layout as ``ros2 bag record -s mcap`` writes it: ``NAME/NAME_0.mcap`` (``NAME_1.mcap``, ... when
split) and one ``NAME/metadata.yaml`` (version 9) listing every file. Each MCAP file has profile
``ros2``, one ``ros2msg`` schema per type (the full definition, as ``rosbags`` generates it), one
``cdr`` channel per topic with ``offered_qos_profiles`` / ``topic_type_hash``, and at its close a
``rosbag2`` metadata record and the summary (indexes, statistics): readable on its own.

Crash safety (``flush_interval_s``): no message waits longer than that for the disk (the chunk
in progress is closed, written and ``fsync``-ed when its oldest message is that old), and
``metadata.yaml`` is rewritten (atomically) after each flush, so a SIGKILL, OOM kill or power
loss loses at most the last interval; ``BagReader`` reads such a bag with a warning and
``shoe-floor bag recover`` repairs it. ``None`` (offline writers) flushes by size only, which
keeps generated bags byte-for-byte reproducible.

Splitting (rosbag2 semantics): before a message is written, a new file starts when the current
one has reached ``max_bag_size`` bytes, or when the message is more than ``max_bag_duration_s``
after the current file's first message; 0 disables either.

A full disk (``ENOSPC``/``EDQUOT``) raises one ``BagError``; the file is cut back to its last
flushed chunk, so the bag stays readable up to there.
"""

from __future__ import annotations

import errno
import os
import time
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import IO, Any

from mcap.writer import LIBRARY_IDENTIFIER, CompressionType
from mcap.writer import Writer as McapWriter

from shoe_floor_ros.bag import metadata as meta
from shoe_floor_ros.bag.mcap_scan import CUSTOM_DATA_RECORD, WRITER_LIBRARY
from shoe_floor_ros.bag.typestore import typestore

#: chunks close at this uncompressed size even between flushes (rosbags' and mcap's default)
CHUNK_SIZE = 1 << 20
DISK_FULL = (errno.ENOSPC, errno.EDQUOT)


class BagError(RuntimeError):
    """A bag could not be written or read; the message names the bag and the problem."""


def storage_name(bag_dir: Path, index: int) -> str:
    """rosbag2's storage file name: ``<bag name>_<index>.mcap``."""
    return f"{bag_dir.name}_{index}.mcap"


@dataclass
class TopicDef:
    info: meta.TopicInfo
    msgdef: str


class McapFile:
    """One open MCAP storage file; ``good_size`` = bytes known to be on disk and intact."""

    def __init__(self, path: Path, topics: list[TopicDef], custom_data: dict[str, str]) -> None:
        self.path = path
        self.fh: IO[bytes] = open(path, "xb")  # closed in finish() / abandon()
        self.mcap = McapWriter(self.fh, chunk_size=CHUNK_SIZE, compression=CompressionType.NONE)
        self.mcap.start(profile="ros2", library=f"{WRITER_LIBRARY}{LIBRARY_IDENTIFIER}")
        if custom_data:
            self.mcap.add_metadata(CUSTOM_DATA_RECORD, dict(custom_data))
        self.schemas: dict[str, int] = {}
        self.channels: dict[str, int] = {}
        self.pending_bytes = 0
        self.good_size = 0
        for t in topics:
            self.add(t)

    def add(self, t: TopicDef) -> None:
        if t.info.msgtype not in self.schemas:
            self.schemas[t.info.msgtype] = self.mcap.register_schema(
                t.info.msgtype, "ros2msg", t.msgdef.encode())
        self.channels[t.info.name] = self.mcap.register_channel(
            t.info.name, "cdr", self.schemas[t.info.msgtype],
            {"offered_qos_profiles": "[]", "topic_type_hash": t.info.type_hash})

    def size(self) -> int:
        return self.fh.tell() + self.pending_bytes

    def flush(self, fsync: bool) -> None:
        self.mcap.flush()
        if fsync:
            os.fsync(self.fh.fileno())
        self.pending_bytes = 0
        self.good_size = self.fh.tell()

    def finish(self, serialized_metadata: str, fsync: bool) -> None:
        self.mcap.add_metadata("rosbag2", {"serialized_metadata": serialized_metadata,
                                           "ros_distro": "jazzy"})
        self.mcap.finish()
        self.fh.flush()
        if fsync:
            os.fsync(self.fh.fileno())
        self.fh.close()

    def abandon(self) -> None:
        """After a write error: drop what is not known good, so the file ends on a whole chunk."""
        try:
            self.fh.close()
        except OSError:
            pass
        try:
            os.truncate(self.path, self.good_size)
        except OSError:
            pass


class BagWriter:
    """A rosbag2 MCAP bag open for writing; connections are added on first use of a topic.

    ``custom_data`` (string -> string) goes to ``metadata.yaml`` ``custom_data`` (rosbag2 >= v6)
    and, for recovery without a metadata.yaml, to a metadata record at the start of each file.
    """

    def __init__(self, path: str | Path, custom_data: dict[str, str] | None = None, *,
                 flush_interval_s: float | None = None, max_bag_size: int = 0,
                 max_bag_duration_s: float = 0.0, fsync: bool = True) -> None:
        self.path = Path(path)
        if self.path.exists():
            raise BagError(f"{self.path}: already exists (a bag is never overwritten)")
        self.custom_data: dict[str, str] = {}
        for key, value in (custom_data or {}).items():
            if not isinstance(key, str) or not isinstance(value, str):
                raise BagError(f"{self.path}: custom_data must map str to str, got {key!r}: {value!r}")
            self.custom_data[key] = value
        if flush_interval_s is not None and not flush_interval_s > 0:
            raise BagError(f"{self.path}: flush interval must be > 0 s, got {flush_interval_s}")
        if max_bag_size < 0 or max_bag_duration_s < 0:
            raise BagError(f"{self.path}: split limits must be >= 0 "
                           f"(size {max_bag_size} B, duration {max_bag_duration_s} s)")
        self.flush_interval_s = flush_interval_s
        self.max_bag_size = int(max_bag_size)
        self.max_bag_duration_ns = int(max_bag_duration_s * 1e9)
        self.fsync = fsync
        self._store = typestore()
        self._topics: dict[str, TopicDef] = {}
        self.files: list[meta.FileInfo] = []
        self.count = 0
        #: messages known to be on disk (at the last flush)
        self.flushed = 0
        self.failed: BagError | None = None
        self._pending_since = 0.0  # monotonic time of the oldest message not yet on disk
        try:
            self.path.mkdir(parents=True)
        except OSError as exc:
            raise BagError(f"{self.path}: cannot create the bag directory ({exc.strerror})") from None
        self._guard(self._open_file)
        self._guard(self._write_metadata)

    # -- topics and messages ---------------------------------------------------------------
    def has_topic(self, topic: str) -> bool:
        return topic in self._topics

    def add_topic(self, topic: str, msgtype: str) -> None:
        if topic in self._topics:
            return
        if msgtype not in self._store.fielddefs:
            raise BagError(f"{self.path}: message type {msgtype!r} of {topic} is unknown")
        msgdef, _ = self._store.generate_msgdef(msgtype, ros_version=2)
        t = TopicDef(meta.TopicInfo(topic, msgtype, self._store.hash_rihs01(msgtype)), msgdef)
        self._topics[topic] = t
        self._guard(lambda: self._file.add(t))

    def write_raw(self, topic: str, log_time_ns: int, data: bytes | memoryview) -> None:
        """Write CDR bytes (as received by a raw rclpy subscription)."""
        if self.failed is not None:
            raise self.failed
        if topic not in self._topics:
            raise BagError(f"{self.path}: write to {topic} before add_topic")
        t_ns = int(log_time_ns)
        if self._should_split(t_ns):
            self._guard(self._split)
        f = self._file
        raw = bytes(data)
        if not f.pending_bytes:
            self._pending_since = time.monotonic()
        self._guard(lambda: f.mcap.add_message(f.channels[topic], t_ns, raw, t_ns))
        f.pending_bytes += len(raw) + 31
        self.files[-1].add(topic, t_ns)
        self._topics[topic].info.count += 1
        self.count += 1
        self.flush_if_due()

    def write(self, topic: str, msgtype: str, log_time_ns: int, msg: object) -> None:
        """Serialise a rosbags message object and write it."""
        self.add_topic(topic, msgtype)
        self.write_raw(topic, log_time_ns, self._store.serialize_cdr(msg, msgtype))

    # -- durability --------------------------------------------------------------------------
    def flush_if_due(self) -> None:
        """Flush if a message has waited ``flush_interval_s`` for the disk (call it when idle too)."""
        if self.flush_interval_s is None or self.failed is not None or not self._file.pending_bytes:
            return
        if time.monotonic() - self._pending_since >= self.flush_interval_s:
            self.flush()

    def flush(self) -> None:
        """Close the chunk in progress, put it on disk, bring ``metadata.yaml`` up to date."""
        if self.failed is not None:
            raise self.failed
        if self._file.pending_bytes:
            self._guard(lambda: self._file.flush(self.fsync))
            self.flushed = self.count
            self._guard(self._write_metadata)

    def close(self) -> None:
        if self.failed is not None:
            return
        self._guard(self._finish_file)
        self.flushed = self.count
        self._guard(lambda: meta.write(self.path, self._metadata(), self.fsync))
        self.failed = BagError(f"{self.path}: closed")

    # -- internals ---------------------------------------------------------------------------
    def _open_file(self) -> None:
        name = storage_name(self.path, len(self.files))
        self.files.append(meta.FileInfo(name))
        self._file = McapFile(self.path / name, list(self._topics.values()), self.custom_data)
        if self.fsync:  # the new directory entry itself must survive a power loss
            fd = os.open(self.path, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)

    def _should_split(self, t_ns: int) -> bool:
        cur = self.files[-1]
        if not cur.count:
            return False
        if self.max_bag_size and self._file.size() >= self.max_bag_size:
            return True
        return bool(self.max_bag_duration_ns and cur.start_ns is not None
                    and t_ns - cur.start_ns > self.max_bag_duration_ns)

    def _split(self) -> None:
        self._finish_file()
        self.flushed = self.count
        self._open_file()
        self._write_metadata()

    def _finish_file(self) -> None:
        info = meta.build([self.files[-1]], self._topic_infos(self.files[-1]), self.custom_data)
        self._file.finish(meta.dump(info), self.fsync)
        self._file.good_size = self._file.path.stat().st_size

    def _topic_infos(self, only: meta.FileInfo | None = None) -> list[meta.TopicInfo]:
        if only is None:
            return [t.info for t in self._topics.values()]
        return [meta.TopicInfo(t.info.name, t.info.msgtype, t.info.type_hash,
                               only.counts.get(t.info.name, 0)) for t in self._topics.values()]

    def _metadata(self) -> dict:
        return meta.build(self.files, self._topic_infos(), self.custom_data)

    def _write_metadata(self) -> None:
        meta.write(self.path, self._metadata(), fsync=False)

    def _guard(self, action: Any) -> None:
        """Run a disk action; turn ``OSError`` into one clear ``BagError`` (and stop writing)."""
        try:
            action()
        except OSError as exc:
            if exc.errno in DISK_FULL:
                why = "disk full" if exc.errno == errno.ENOSPC else "disk quota exceeded"
            else:
                why = exc.strerror or str(exc)
            f = getattr(self, "_file", None)
            if f is not None:
                f.abandon()
            self.failed = BagError(
                f"{self.path}: {why} while writing; stopped. The bag is readable up to its last "
                f"flushed chunk ({self.flushed} of {self.count} messages); "
                f"`shoe-floor bag recover {self.path}` rebuilds its index when there is space")
            raise self.failed from None

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, et: type[BaseException] | None, ev: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()
