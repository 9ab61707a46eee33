"""Write rosbag2 MCAP bags (rosbags ``Writer``, format version 9, definitions stored)."""

from __future__ import annotations

from pathlib import Path
from types import TracebackType
from typing import Any

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.writer import WriterError

from shoe_floor_ros.bag.typestore import typestore


class BagError(RuntimeError):
    """A bag could not be written or read; the message names the bag and the problem."""


class BagWriter:
    """A rosbag2 MCAP bag open for writing; connections are added on first use of a topic.

    ``custom_data`` (string -> string) goes to ``metadata.yaml`` ``custom_data`` (rosbag2 >= v6).
    """

    def __init__(self, path: str | Path, custom_data: dict[str, str] | None = None) -> None:
        self.path = Path(path)
        if self.path.exists():
            raise BagError(f"{self.path}: already exists (a bag is never overwritten)")
        self._store = typestore()
        self._writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
        for key, value in (custom_data or {}).items():
            if not isinstance(key, str) or not isinstance(value, str):
                raise BagError(f"{self.path}: custom_data must map str to str, got {key!r}: {value!r}")
            self._writer.set_custom_data(key, value)
        self._conns: dict[str, Any] = {}
        self.count = 0
        self._writer.open()

    def has_topic(self, topic: str) -> bool:
        return topic in self._conns

    def add_topic(self, topic: str, msgtype: str) -> None:
        if topic in self._conns:
            return
        if msgtype not in self._store.fielddefs:
            raise BagError(f"{self.path}: message type {msgtype!r} of {topic} is unknown")
        try:
            self._conns[topic] = self._writer.add_connection(topic, msgtype, typestore=self._store)
        except WriterError as exc:
            raise BagError(f"{self.path}: cannot add {topic}: {exc}") from None

    def write_raw(self, topic: str, log_time_ns: int, data: bytes | memoryview) -> None:
        """Write CDR bytes (as received by a raw rclpy subscription)."""
        self._writer.write(self._conns[topic], int(log_time_ns), bytes(data))
        self.count += 1

    def write(self, topic: str, msgtype: str, log_time_ns: int, msg: object) -> None:
        """Serialise a rosbags message object and write it."""
        self.add_topic(topic, msgtype)
        self.write_raw(topic, log_time_ns, self._store.serialize_cdr(msg, msgtype))

    def close(self) -> None:
        self._writer.close()

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, et: type[BaseException] | None, ev: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()
