"""Real faults in real MCAP bags: an unclosed (crashed) file, a truncated and a bit-flipped one,
a full disk (a 2 MB tmpfs); splitting by size and by duration. Read back with ``BagReader``,
repaired with ``recover``, checked with rosbags and the mcap library."""

from __future__ import annotations

import logging
import shutil
from pathlib import Path

import pytest
from bag_fault_helpers import (
    TOPIC,
    chunked_bag,
    numbers,
    small_tmpfs,
    write_numbered,
)
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader as Rosbag2Reader

from shoe_floor_ros.bag import mcap_scan
from shoe_floor_ros.bag import metadata as meta
from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.bag.recover import recover
from shoe_floor_ros.bag.writer import BagError, BagWriter
from shoe_floor_ros.cli.main import main as cli_main


def _rosbags_count(bag: Path) -> int:
    with AnyReader([bag]) as r:
        return sum(1 for _ in r.messages())


def _crashed_copy(tmp_path: Path, chunks: int = 5, per: int = 40) -> Path:
    """What is on disk when the writer dies after ``chunks`` flushes plus some unflushed data."""
    w = chunked_bag(tmp_path / "live", chunks, per, close=False)
    write_numbered(w, chunks * per, 17)  # in the chunk in progress: lost at the crash
    crashed = tmp_path / "crashed"
    shutil.copytree(tmp_path / "live", crashed)
    w.close()
    return crashed


def test_layout_is_rosbag2(tmp_path: Path) -> None:
    chunked_bag(tmp_path / "b", 3, 10)
    assert sorted(p.name for p in (tmp_path / "b").iterdir()) == ["b_0.mcap", "metadata.yaml"]
    info = meta.read(tmp_path / "b")
    assert info is not None and info["version"] == 9 and info["message_count"] == 30
    assert info["custom_data"] == {"trial": "t1", "subject": "S1"}
    assert _rosbags_count(tmp_path / "b") == 30
    with open(tmp_path / "b" / "b_0.mcap", "rb") as fh:
        rd = make_reader(fh)
        assert rd.get_header().profile == "ros2"
        summary = rd.get_summary()
        assert summary is not None and summary.statistics is not None
        assert summary.statistics.message_count == 30
        assert [s.encoding for s in summary.schemas.values()] == ["ros2msg"]
        assert "rosbag2" in {m.name for m in rd.iter_metadata()}


def test_crashed_bag_reads_with_a_warning_and_recovers(tmp_path: Path,
                                                       caplog: pytest.LogCaptureFixture) -> None:
    crashed = _crashed_copy(tmp_path)
    with pytest.raises(Exception):  # noqa: B017 - rosbags alone cannot read an unclosed MCAP
        _rosbags_count(crashed)
    with caplog.at_level(logging.WARNING):
        assert numbers(crashed) == list(range(200))
    assert "bag recover" in caplog.text and "200 messages" in caplog.text
    (crashed / "metadata.yaml").unlink()  # also without metadata: custom_data from the MCAP
    with BagReader(crashed) as r:
        assert r.custom_data == {"trial": "t1", "subject": "S1"}
    rep = recover(crashed)
    assert rep.kept == 200 and rep.topics == {TOPIC: 200} and rep.files[0].rewritten
    assert [p.name for p in crashed.glob("*.orig")] == ["live_0.mcap.orig"]
    assert _rosbags_count(crashed) == 200
    with BagReader(crashed) as r:
        assert r.repaired is None and r.message_count == 200
        assert r.custom_data == {"trial": "t1", "subject": "S1"}
    assert recover(crashed).files[0].rewritten is False  # idempotent: now intact


def test_stale_metadata_is_noticed(tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    chunked_bag(tmp_path / "b", 2, 10)
    info = meta.read(tmp_path / "b")
    assert info is not None
    info["message_count"] = 5
    meta.write(tmp_path / "b", {"rosbag2_bagfile_information": info})
    with caplog.at_level(logging.WARNING), BagReader(tmp_path / "b") as r:
        assert r.message_count == 20 and r.repaired is not None and "stale" in r.repaired


def test_truncated_last_chunk_is_skipped(tmp_path: Path) -> None:
    chunked_bag(tmp_path / "b", 8, 25)
    mcap = tmp_path / "b" / "b_0.mcap"
    refs = mcap_scan.scan(mcap).chunks
    assert len(refs) == 8
    cut = refs[5].offset + refs[5].length // 2  # in the middle of the 6th chunk
    mcap.write_bytes(mcap.read_bytes()[:cut])
    assert numbers(tmp_path / "b") == list(range(125))
    rep = recover(tmp_path / "b")
    assert rep.kept == 125 and any("truncated" in p for p in rep.files[0].problems)
    assert _rosbags_count(tmp_path / "b") == 125


def test_bit_flip_loses_only_its_chunk(tmp_path: Path) -> None:
    chunked_bag(tmp_path / "b", 8, 25)
    mcap = tmp_path / "b" / "b_0.mcap"
    refs = mcap_scan.scan(mcap).chunks
    data = bytearray(mcap.read_bytes())
    data[refs[3].offset + refs[3].length // 2] ^= 0x10  # one bit in the 4th chunk's messages
    mcap.write_bytes(bytes(data))
    expect = [i for i in range(200) if not 75 <= i < 100]
    assert numbers(tmp_path / "b") == expect
    rep = recover(tmp_path / "b")
    assert rep.kept == 175 and any("damaged" in p for p in rep.files[0].problems)
    assert _rosbags_count(tmp_path / "b") == 175


def test_garbage_length_resyncs_on_the_next_chunk(tmp_path: Path) -> None:
    chunked_bag(tmp_path / "b", 6, 20)
    mcap = tmp_path / "b" / "b_0.mcap"
    refs = mcap_scan.scan(mcap).chunks
    data = bytearray(mcap.read_bytes())
    data[refs[2].offset + 8] ^= 0x40  # the 3rd chunk's record length: points far past the end
    mcap.write_bytes(bytes(data))
    scanned = mcap_scan.scan(mcap)  # the scan no longer trusts the 3rd chunk; the rest is found
    assert len(scanned.chunks) == 5 and any("damaged" in p for p in scanned.problems)
    assert recover(tmp_path / "b").kept == 100
    assert numbers(tmp_path / "b") == [i for i in range(120) if not 40 <= i < 60]


def test_split_by_size(tmp_path: Path) -> None:
    w = BagWriter(tmp_path / "s", max_bag_size=60_000)
    for k in range(10):
        write_numbered(w, k * 50, 50, pad=300)
        w.flush()
    w.close()
    names = sorted(p.name for p in (tmp_path / "s").glob("*.mcap"))
    assert len(names) >= 3 and names[0] == "s_0.mcap"
    info = meta.read(tmp_path / "s")
    assert info is not None and info["relative_file_paths"] == [f"s_{i}.mcap" for i in range(len(names))]
    total = 0
    for f in info["files"]:
        p = tmp_path / "s" / f["path"]
        assert p.stat().st_size < 60_000 + 20_000  # one chunk over at most
        with Rosbag2Reader(p) as r:  # each file on its own
            n = sum(1 for _ in r.messages())
        assert n == f["message_count"] > 0
        total += n
    assert total == 500 == info["message_count"]
    assert numbers(tmp_path / "s") == list(range(500))


def test_split_by_duration(tmp_path: Path) -> None:
    w = BagWriter(tmp_path / "d", max_bag_duration_s=0.1)
    write_numbered(w, 0, 350, dt_ns=10**6)  # 0.35 s of messages, 1 ms apart
    w.close()
    info = meta.read(tmp_path / "d")
    assert info is not None
    # rosbag2: a new file when a message is more than 0.1 s after the file's first one
    assert [f["message_count"] for f in info["files"]] == [101, 101, 101, 47]
    for f in info["files"]:
        with open(tmp_path / "d" / f["path"], "rb") as fh:
            assert len(list(make_reader(fh).iter_messages())) == f["message_count"]


def test_disk_full_is_a_clear_error_and_a_readable_bag(tmp_path: Path) -> None:
    with small_tmpfs("2m") as mnt:
        bag = mnt / "full"
        w = BagWriter(bag, {"trial": "full"}, flush_interval_s=0.01)
        with pytest.raises(BagError) as exc:
            for k in range(10_000):
                write_numbered(w, k * 20, 20, pad=2000)
                w.flush()
        assert "disk full" in str(exc.value) and str(bag) in str(exc.value)
        w.close()  # no second error
        kept = w.flushed
        assert 500 < kept < w.count
        assert numbers(bag) == list(range(kept))
        with pytest.raises(BagError, match=r"No space left|cannot write"):
            recover(bag)  # no room for the rewritten file: the bag is left as it was
        assert numbers(bag) == list(range(kept))
        shutil.copytree(bag, tmp_path / "full")
    rep = recover(tmp_path / "full")
    assert rep.kept == kept and _rosbags_count(tmp_path / "full") == kept


def test_cli_bag_recover(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    crashed = _crashed_copy(tmp_path, chunks=3, per=10)
    assert cli_main(["bag", "recover", str(crashed)]) == 0
    out = capsys.readouterr().out
    assert "30 messages kept" in out and f"{TOPIC}: 30" in out
    assert cli_main(["bag", "recover", str(tmp_path / "none")]) == 2
    assert "not a bag directory" in capsys.readouterr().err


def test_analyze_prints_trial_and_subject(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    src = Path(__file__).resolve().parents[1] / "bags" / "heel_slip"
    bag = tmp_path / "trial_bag"
    with BagReader(src) as r, BagWriter(bag, {"trial": "heel_03", "subject": "S07"}) as w:
        for topic, msgtype in r.topics.items():
            w.add_topic(topic, msgtype)
        for m in r.messages():
            w.write_raw(m.topic, m.log_time_ns, m.rawdata)
    assert cli_main(["analyze", str(bag), "--no-progress"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert "; trial heel_03; subject S07" in out[-2]
    assert '"trial": "heel_03", "subject": "S07"' in out[-1]


def test_bench_recording_runs(capsys: pytest.CaptureFixture) -> None:
    """The benchmark's kill loop on one short interval: each loss within its interval."""
    import json

    from shoe_floor_ros.bench.recording import main as bench

    assert bench(["--intervals", "0.2", "--kills", "2", "--seed", "1", "--write-scale", "0.05"]) == 0
    res = json.loads(capsys.readouterr().out.splitlines()[-1])
    assert all(0 <= r["lost_s"] <= 0.2 + 0.05 for r in res["kill"][0]["runs"])


def test_damaged_first_chunk_channels_come_from_the_metadata(tmp_path: Path) -> None:
    """The first chunk carries the schema and channel records; with it damaged, the later
    chunks' messages are still kept (channel rebuilt from metadata.yaml's topic order)."""
    chunked_bag(tmp_path / "b", 5, 20)
    mcap = tmp_path / "b" / "b_0.mcap"
    refs = mcap_scan.scan(mcap).chunks
    data = bytearray(mcap.read_bytes())
    data[refs[0].offset + refs[0].length - 30] ^= 0x01
    mcap.write_bytes(bytes(data))
    plain = mcap_scan.scan(mcap)
    assert len(plain.chunks) == 4 and not plain.channels  # on its own: nothing decodable
    rep = recover(tmp_path / "b")
    assert rep.kept == 80 and rep.topics == {TOPIC: 80}
    assert numbers(tmp_path / "b") == list(range(20, 100))
