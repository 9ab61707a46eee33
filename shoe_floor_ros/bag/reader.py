"""Read rosbag2 bags with rosbags ``AnyReader`` (custom types come from the definitions stored
in the bag, falling back to the shoe_floor_msgs typestore)."""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rosbags.highlevel import AnyReader

from shoe_floor_ros.bag.typestore import typestore
from shoe_floor_ros.bag.writer import BagError


@dataclass(frozen=True)
class BagMessage:
    topic: str
    msgtype: str
    log_time_ns: int
    rawdata: bytes


class BagReader:
    """Iterate a bag in log-time order; ``decode`` turns raw CDR into a rosbags message."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if not self.path.exists():
            raise BagError(f"{self.path}: bag not found")
        try:
            self._reader = AnyReader([self.path], default_typestore=typestore())
            self._reader.open()
        except Exception as exc:  # noqa: BLE001 - rosbags raises several unrelated types
            raise BagError(f"{self.path}: not a readable rosbag2 bag ({exc})") from None

    @property
    def topics(self) -> dict[str, str]:
        """Topic -> message type."""
        return {c.topic: c.msgtype for c in self._reader.connections}

    @property
    def custom_data(self) -> dict[str, str]:
        """rosbag2 ``metadata.yaml`` ``custom_data`` (empty if the bag has none)."""
        out: dict[str, str] = {}
        for r in self._reader.readers:
            custom = getattr(getattr(r, "storage", None), "metadata", None)
            custom = getattr(custom, "custom", None) or {}
            out.update({str(k): str(v) for k, v in custom.items()})
        return out

    @property
    def message_counts(self) -> dict[str, int]:
        """Topic -> number of messages."""
        out: dict[str, int] = {}
        for c in self._reader.connections:
            out[c.topic] = out.get(c.topic, 0) + c.msgcount
        return out

    @property
    def message_count(self) -> int:
        return sum(self.message_counts.values())

    @property
    def duration_ns(self) -> int:
        return int(self._reader.duration)

    @property
    def start_time_ns(self) -> int:
        return int(self._reader.start_time)

    def messages(self, topics: Iterable[str] | None = None) -> Iterator[BagMessage]:
        wanted = None if topics is None else set(topics)
        conns = [c for c in self._reader.connections if wanted is None or c.topic in wanted]
        try:
            for conn, t_ns, raw in self._reader.messages(connections=conns):
                yield BagMessage(conn.topic, conn.msgtype, int(t_ns), bytes(raw))
        except BagError:
            raise
        except Exception as exc:  # noqa: BLE001
            raise BagError(f"{self.path}: corrupt or truncated bag ({exc})") from None

    def decode(self, msg: BagMessage) -> Any:
        try:
            return self._reader.deserialize(msg.rawdata, msg.msgtype)
        except Exception as exc:  # noqa: BLE001
            raise BagError(f"{self.path}: cannot decode a {msg.msgtype} on {msg.topic} ({exc})") from None

    def close(self) -> None:
        self._reader.close()

    def __enter__(self) -> BagReader:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
