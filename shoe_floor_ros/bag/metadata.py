"""rosbag2 ``metadata.yaml`` (format version 9): built from per-file and per-topic counts, written
atomically (temporary file + rename, so a crash leaves the old or the new one, never half), read
back leniently (``None`` when missing or unreadable: the MCAP data is the truth)."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

METADATA = "metadata.yaml"
VERSION = 9


@dataclass
class TopicInfo:
    """One topic of the bag: rosbag2 ``topic_metadata`` and its message count."""

    name: str
    msgtype: str
    type_hash: str = ""
    count: int = 0


@dataclass
class FileInfo:
    """One storage file of the bag (``NAME_<i>.mcap``) and the span of its messages."""

    name: str
    count: int = 0
    start_ns: int | None = None
    end_ns: int | None = None
    counts: dict[str, int] = field(default_factory=dict)

    def add(self, topic: str, t_ns: int) -> None:
        self.count += 1
        self.counts[topic] = self.counts.get(topic, 0) + 1
        self.start_ns = t_ns if self.start_ns is None else min(self.start_ns, t_ns)
        self.end_ns = t_ns if self.end_ns is None else max(self.end_ns, t_ns)


def _span(start: int | None, end: int | None) -> tuple[int, int]:
    if start is None or end is None:
        return 0, 0
    return start, end - start


def build(files: list[FileInfo], topics: list[TopicInfo], custom_data: dict[str, str]) -> dict:
    """The ``rosbag2_bagfile_information`` mapping (same layout as rosbag2 / rosbags write)."""
    starts = [f.start_ns for f in files if f.start_ns is not None]
    ends = [f.end_ns for f in files if f.end_ns is not None]
    start, duration = _span(min(starts) if starts else None, max(ends) if ends else None)
    total = sum(f.count for f in files)
    file_entries = []
    for f in files:
        fs, fd = _span(f.start_ns, f.end_ns)
        file_entries.append({"path": f.name, "starting_time": {"nanoseconds_since_epoch": fs},
                             "duration": {"nanoseconds": fd}, "message_count": f.count})
    info: dict[str, Any] = {
        "version": VERSION,
        "storage_identifier": "mcap",
        "relative_file_paths": [f.name for f in files],
        "duration": {"nanoseconds": duration},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": total,
        "topics_with_message_count": [
            {"topic_metadata": {"name": t.name, "type": t.msgtype, "serialization_format": "cdr",
                                "offered_qos_profiles": [], "type_description_hash": t.type_hash},
             "message_count": t.count}
            for t in topics],
        "compression_format": "",
        "compression_mode": "",
        "files": file_entries,
        "custom_data": dict(custom_data) or None,
        "ros_distro": "jazzy",
    }
    return {"rosbag2_bagfile_information": info}


def dump(meta: dict) -> str:
    return yaml.safe_dump(meta, default_flow_style=False, sort_keys=False)


def write(bag_dir: Path, meta: dict, fsync: bool = False) -> None:
    """Replace ``bag_dir/metadata.yaml`` atomically; ``OSError`` (e.g. disk full) propagates."""
    dst = bag_dir / METADATA
    tmp = bag_dir / (METADATA + ".tmp")
    try:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(dump(meta))
            fh.flush()
            if fsync:
                os.fsync(fh.fileno())
        os.replace(tmp, dst)
    except OSError:
        tmp.unlink(missing_ok=True)
        raise


def read(bag_dir: Path) -> dict | None:
    """``rosbag2_bagfile_information`` of ``bag_dir``, or ``None`` if missing or not parseable."""
    try:
        data = yaml.safe_load((bag_dir / METADATA).read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError, UnicodeDecodeError):
        return None
    info = data.get("rosbag2_bagfile_information") if isinstance(data, dict) else None
    return info if isinstance(info, dict) else None


def custom_data_of(info: dict | None) -> dict[str, str]:
    custom = (info or {}).get("custom_data") or {}
    return {str(k): str(v) for k, v in custom.items()} if isinstance(custom, dict) else {}
