"""``shoe-floor bag recover DIR``: make a crashed or damaged bag whole again (``ros2 bag reindex``
plus repair).

Each MCAP file is scanned (``mcap_scan``). An intact, closed file is left as it is. A file that was
never closed (SIGKILL, power loss, full disk) or is damaged is rewritten from its intact chunks
into a closed MCAP file with a summary; a truncated last chunk and any chunk whose CRC fails are
skipped; the original is kept next to it as ``NAME_<i>.mcap.orig``. Then ``metadata.yaml`` is
rebuilt from what the files hold (custom_data kept from the old metadata.yaml, or from the copy
at the start of each MCAP file).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from shoe_floor_ros.bag import mcap_scan
from shoe_floor_ros.bag import metadata as meta
from shoe_floor_ros.bag.reader import mcap_files, scan_files
from shoe_floor_ros.bag.writer import BagError, McapFile, TopicDef


@dataclass
class FileReport:
    name: str
    kept: int
    rewritten: bool
    problems: list[str]
    lost_unknown_channel: int = 0


@dataclass
class RecoverReport:
    path: Path
    files: list[FileReport] = field(default_factory=list)
    topics: dict[str, int] = field(default_factory=dict)

    @property
    def kept(self) -> int:
        return sum(f.kept for f in self.files)


def _topic_defs(scan: mcap_scan.McapScan) -> list[TopicDef]:
    out = []
    for cid in sorted(scan.channels):
        ch = scan.channels[cid]
        sc = scan.schemas.get(ch.schema_id)
        if sc is None:
            continue
        out.append(TopicDef(meta.TopicInfo(ch.topic, sc.name, ch.metadata.get("topic_type_hash", "")),
                            sc.data.decode("utf-8", "replace")))
    return out


def _backup_name(path: Path) -> Path:
    dst = path.with_name(path.name + ".orig")
    i = 1
    while dst.exists():
        dst = path.with_name(f"{path.name}.orig{i}")
        i += 1
    return dst


def _rewrite(scan: mcap_scan.McapScan, custom_data: dict[str, str], info: meta.FileInfo) -> int:
    """Rewrite the intact chunks of ``scan`` into a closed MCAP file; messages of a channel whose
    definition was lost are dropped (returned count)."""
    defs = _topic_defs(scan)
    known = {t.info.name for t in defs}
    tmp = scan.path.with_name(scan.path.name + ".recovering")
    tmp.unlink(missing_ok=True)
    out = McapFile(tmp, defs, custom_data)
    lost = 0
    for m in mcap_scan.iter_messages(scan):
        ch = scan.channels.get(m.channel_id)
        if ch is None or ch.topic not in known:
            lost += 1
            continue
        out.mcap.add_message(out.channels[ch.topic], m.log_time, m.data, m.publish_time)
        info.add(ch.topic, m.log_time)
    file_meta = meta.build([info], [meta.TopicInfo(t.info.name, t.info.msgtype, t.info.type_hash,
                                                   info.counts.get(t.info.name, 0)) for t in defs],
                           custom_data)
    out.finish(meta.dump(file_meta), fsync=True)
    os.replace(scan.path, _backup_name(scan.path))
    os.replace(tmp, scan.path)
    return lost


def _file_info(scan: mcap_scan.McapScan) -> meta.FileInfo:
    info = meta.FileInfo(scan.path.name)
    for ref in scan.chunks:
        for cid, n in ref.counts.items():
            topic = scan.channels[cid].topic if cid in scan.channels else f"<channel {cid}>"
            info.counts[topic] = info.counts.get(topic, 0) + n
            info.count += n
        info.start_ns = ref.start_ns if info.start_ns is None else min(info.start_ns, ref.start_ns)
        info.end_ns = ref.end_ns if info.end_ns is None else max(info.end_ns, ref.end_ns)
    return info


def recover(path: str | Path) -> RecoverReport:
    bag = Path(path)
    if not bag.is_dir():
        raise BagError(f"{bag}: not a bag directory")
    if not mcap_files(bag):
        raise BagError(f"{bag}: no MCAP file to recover from")
    scans = scan_files(bag)
    old = meta.read(bag)
    custom = meta.custom_data_of(old)
    if not custom:
        for s in scans:
            custom = dict(s.metadata.get(mcap_scan.CUSTOM_DATA_RECORD, {}))
            if custom:
                break
    report = RecoverReport(bag)
    infos: list[meta.FileInfo] = []
    topics: dict[str, meta.TopicInfo] = {}
    for s in scans:
        intact = s.complete and not s.problems
        if intact:
            info = _file_info(s)
            lost = 0
        else:
            info = meta.FileInfo(s.path.name)
            try:
                lost = _rewrite(s, custom, info)
            except OSError as exc:
                raise BagError(f"{s.path}: cannot write the recovered file ({exc.strerror}); "
                               "the bag is unchanged") from None
        infos.append(info)
        for t in _topic_defs(s):
            topics.setdefault(t.info.name, meta.TopicInfo(t.info.name, t.info.msgtype,
                                                          t.info.type_hash))
        problems = list(s.problems)
        if lost:
            problems.append(f"{lost} messages of channels whose definition was in a damaged "
                            "chunk dropped")
        report.files.append(FileReport(s.path.name, info.count, not intact, problems, lost))
    for info in infos:
        for topic, n in info.counts.items():
            if topic in topics:
                topics[topic].count += n
    report.topics = {t.name: t.count for t in topics.values()}
    try:
        meta.write(bag, meta.build(infos, list(topics.values()), custom), fsync=True)
    except OSError as exc:
        raise BagError(f"{bag}: cannot write metadata.yaml ({exc.strerror})") from None
    return report
