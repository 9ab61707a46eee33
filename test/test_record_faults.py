"""``shoe-floor record`` under real faults: ``kill -9`` of the recorder process at random moments
of a real DDS stream, then recover and count; a full disk (2 MB tmpfs) under a live stream;
``--trial/--subject`` in the bag's custom_data."""

from __future__ import annotations

import random
import shutil
import sys
import time
from pathlib import Path

from bag_fault_helpers import small_tmpfs

from shoe_floor_ros.bag import metadata as meta
from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.bag.recover import recover

HERE = Path(__file__).resolve().parent
RATE_HZ = 200.0
#: the recorder's idle flush tick (ros/recorder.py) plus scheduling slack on a loaded 2-core VM
TICK_S = 0.15
#: published but still in flight to the recorder at the kill (DDS delivery on a loaded machine)
IN_FLIGHT_S = 0.5


def _kept(bag: Path) -> list[tuple[int, int]]:
    """(seq, log_time_ns) of every message kept in ``bag``."""
    with BagReader(bag) as r:
        return [(int(r.decode(m).data.split()[0]), m.log_time_ns) for m in r.messages(["/seq"])]


def _sent(log: Path) -> dict[int, int]:
    return {int(s): int(t) for s, t in (ln.split() for ln in log.read_text().splitlines())}


def _wait_first_flush(bag: Path, rec, timeout_s: float = 30.0) -> None:
    """Until the recorder has put its first chunk on disk (metadata.yaml counts it)."""
    deadline = time.monotonic() + timeout_s
    while (meta.read(bag) or {}).get("message_count", 0) == 0:
        assert time.monotonic() < deadline and rec.p.poll() is None, rec.output
        time.sleep(0.02)


def test_kill_9_loses_at_most_the_flush_interval(tmp_path: Path, spawn, shoe_floor) -> None:
    """Each run its own publisher: a SIGKILLed reliable reader stays matched until its DDS lease
    ends (Fast DDS: 20 s), which holds back a new recorder on the same writer meanwhile."""
    rng = random.Random()
    seed = rng.randrange(10**6)
    rng.seed(seed)
    runs = [(1.0, rng.uniform(0.0, 2.0)), (1.0, rng.uniform(0.0, 2.0)), (0.25, rng.uniform(0.0, 1.0))]
    kills = []
    for k, (interval, after_s) in enumerate(runs):
        log = tmp_path / f"sent{k}.txt"
        rec = spawn(*shoe_floor, "record", str(tmp_path / f"bag{k}"), "--topics", "/seq",
                    "--flush-interval-s", str(interval))
        pub = spawn(sys.executable, str(HERE / "seq_publisher.py"), "--rate", str(RATE_HZ),
                    "--duration", "30", "--log", str(log))
        _wait_first_flush(tmp_path / f"bag{k}", rec)
        time.sleep(after_s)  # the random moment of the crash (not a wait for a condition)
        t_kill = time.time_ns()
        rec.p.kill()
        rec.p.wait(10)
        pub.p.send_signal(2)  # stop the stream; the log of what was sent is written on exit
        pub.wait_for("[pub] published", timeout_s=20)
        kills.append((interval, t_kill, _sent(log)))
    for k, (interval, t_kill, sent) in enumerate(kills):
        bag = tmp_path / f"bag{k}"
        rep = recover(bag)
        kept = _kept(bag)
        assert rep.kept == len(kept) > 0, f"seed {seed}: run {k} kept nothing ({rep})"
        seqs = [s for s, _ in kept]
        assert seqs == list(range(seqs[0], seqs[-1] + 1)), f"seed {seed}: a gap in run {k}"
        lost_s = (t_kill - kept[-1][1]) * 1e-9  # last kept receive time to the kill
        published = sum(1 for s, t in sent.items() if s >= seqs[0] and t < t_kill)
        lost = published - len(kept)  # includes what was still in flight to the recorder
        lost_pub_s = (t_kill - sent[seqs[-1]]) * 1e-9
        print(f"kill -9 #{k} (flush {interval} s, seed {seed}): kept {len(kept)} of {published} "
              f"published; lost {lost}: received in the last {lost_s:.3f} s before the kill, "
              f"published in the last {lost_pub_s:.3f} s")
        assert lost_s <= interval + TICK_S, f"seed {seed}: run {k} lost {lost_s:.3f} s"
        assert lost <= RATE_HZ * (interval + TICK_S + IN_FLIGHT_S), f"seed {seed}: run {k} lost {lost}"


def _stop_pub_on_exit(pub) -> None:
    if pub.p.poll() is None:
        pub.p.send_signal(2)


def test_disk_full_under_a_live_stream(tmp_path: Path, spawn, shoe_floor) -> None:
    with small_tmpfs("2m") as mnt:
        bag = mnt / "full"
        rec = spawn(*shoe_floor, "record", str(bag), "--topics", "/seq",
                    "--flush-interval-s", "0.2", "--trial", "fill")
        pub = spawn(sys.executable, str(HERE / "seq_publisher.py"), "--rate", "500",
                    "--duration", "20", "--pad", "4000", "--log", str(tmp_path / "sent.txt"))
        try:
            assert rec.wait(25) == 1
        finally:
            _stop_pub_on_exit(pub)
        assert "disk full" in rec.output and "bag recover" in rec.output
        assert "Traceback" not in rec.output
        kept = _kept(bag)
        assert len(kept) > 100
        seqs = [s for s, _ in kept]
        assert seqs == list(range(seqs[0], seqs[-1] + 1))
        shutil.copytree(bag, tmp_path / "full")
    rep = recover(tmp_path / "full")
    assert rep.kept == len(kept)
    with BagReader(tmp_path / "full") as r:
        assert r.repaired is None and r.custom_data == {"trial": "fill"}


def test_trial_and_subject_in_the_bag(tmp_path: Path, spawn, shoe_floor) -> None:
    bag = tmp_path / "t"
    rec = spawn(*shoe_floor, "record", str(bag), "--topics", "/seq", "--max-messages", "30",
                "--trial", "soap_walk_03", "--subject", "S07")
    pub = spawn(sys.executable, str(HERE / "seq_publisher.py"), "--duration", "10",
                "--log", str(tmp_path / "sent.txt"))
    try:
        assert rec.wait(20) == 0
    finally:
        _stop_pub_on_exit(pub)
    with BagReader(bag) as r:
        assert r.repaired is None and r.message_count == 30
        assert r.custom_data == {"trial": "soap_walk_03", "subject": "S07"}
