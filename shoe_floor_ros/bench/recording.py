"""``shoe-floor bench recording``: what a crash costs a recording, and what crash safety costs.

1. Loss at ``kill -9`` vs flush interval: a child process writes a 1 kHz stream (log time = wall
   clock) with ``BagWriter(flush_interval_s=X)`` and is SIGKILLed at a random moment; the bag is
   recovered (``bag/recover.py``) and ``lost = kill time - last kept log time``. The design bound
   is X (plus one message period).
2. Write cost per message (``write_raw``, 200 B and 1 MiB payloads) of the crash-safe writer
   (flush + fsync every 1 s) against the baseline in the same run: the rosbags ``Writer`` this
   project used before (one 1 MiB chunk buffer, nothing on disk before close).

The end-to-end figure with a real DDS stream and the real recorder process is
``test/test_record_faults.py`` (it prints its counts). Last stdout line: JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.bag.recover import recover
from shoe_floor_ros.bag.writer import BagWriter

TOPIC, MSGTYPE = "/seq", "std_msgs/msg/String"


def _child(bag: str, interval_s: float, rate_hz: float) -> int:
    """Write ``rate_hz`` messages/s until killed; print ``ready`` after the first flush."""
    w = BagWriter(bag, flush_interval_s=interval_s)
    w.add_topic(TOPIC, MSGTYPE)
    payload = b"\x00\x01\x00\x00" + b"x" * 200
    t0, i, ready = time.monotonic(), 0, False
    while True:
        due = t0 + i / rate_hz
        if (now := time.monotonic()) < due:
            time.sleep(due - now)
        w.write_raw(TOPIC, time.time_ns(), payload)
        i += 1
        if not ready and w.flushed:
            print("ready", flush=True)
            ready = True


def _kill_run(tmp: Path, k: int, interval_s: float, rate_hz: float, rng: random.Random) -> dict:
    bag = tmp / f"kill{k}"
    p = subprocess.Popen([sys.executable, "-m", "shoe_floor_ros.bench.recording", "--child",
                          str(bag), str(interval_s), str(rate_hz)],
                         stdout=subprocess.PIPE, text=True)
    assert p.stdout is not None
    if p.stdout.readline().strip() != "ready":
        p.kill()
        raise RuntimeError("writer child did not start")
    time.sleep(rng.uniform(0.0, 2.0 * interval_s + 0.5))
    t_kill = time.time_ns()
    p.send_signal(signal.SIGKILL)
    p.wait()
    kept = recover(bag).kept
    with BagReader(bag) as r:
        last = max(m.log_time_ns for m in r.messages())
    lost_s = (t_kill - last) * 1e-9
    return {"interval_s": interval_s, "kept": kept, "lost_s": lost_s,
            "lost_messages": round(lost_s * rate_hz)}


def _write_cost(tmp: Path, size: int, n: int) -> dict:
    from rosbags.rosbag2 import StoragePlugin, Writer

    from shoe_floor_ros.bag.typestore import typestore

    payload = b"\x00\x01\x00\x00" + b"x" * size
    w = BagWriter(tmp / f"safe{size}", flush_interval_s=1.0)
    w.add_topic(TOPIC, MSGTYPE)
    t = time.perf_counter()
    for i in range(n):
        w.write_raw(TOPIC, i * 1000, payload)
    w.close()
    safe = (time.perf_counter() - t) / n * 1e6
    rw = Writer(tmp / f"base{size}", version=9, storage_plugin=StoragePlugin.MCAP)
    rw.open()
    conn = rw.add_connection(TOPIC, MSGTYPE, typestore=typestore())
    t = time.perf_counter()
    for i in range(n):
        rw.write(conn, i * 1000, payload)
    rw.close()
    base = (time.perf_counter() - t) / n * 1e6
    return {"payload_bytes": size, "messages": n, "crash_safe_us": safe, "rosbags_us": base,
            "ratio": safe / base}


def main(argv: list[str] | None = None, prog: str = "shoe-floor bench recording") -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--child"]:
        return _child(argv[1], float(argv[2]), float(argv[3]))
    ap = argparse.ArgumentParser(prog=prog, description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--intervals", type=float, nargs="*", default=[0.1, 0.25, 0.5, 1.0])
    ap.add_argument("--kills", type=int, default=3, help="kills per flush interval")
    ap.add_argument("--rate", type=float, default=1000.0, help="stream rate (Hz)")
    ap.add_argument("--seed", type=int, default=None)
    ap.add_argument("--write-scale", type=float, default=1.0,
                    help="fraction of the write-cost message counts (20000 x 200 B, 200 x 1 MiB)")
    a = ap.parse_args(argv)
    seed = a.seed if a.seed is not None else random.SystemRandom().randrange(10**6)
    rng = random.Random(seed)
    out: dict = {"seed": seed, "rate_hz": a.rate, "kill": [], "write": []}
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        print(f"kill -9 of a writer streaming {a.rate:.0f} Hz (seed {seed}):")
        print(f"{'flush interval s':>16} {'kills':>5} {'lost s max':>10} {'lost s mean':>11} "
              f"{'lost msgs max':>13}")
        k = 0
        for interval in a.intervals:
            runs = []
            for _ in range(a.kills):
                runs.append(_kill_run(tmp, k, interval, a.rate, rng))
                k += 1
            lost = np.array([r["lost_s"] for r in runs])
            print(f"{interval:>16.2f} {len(runs):>5} {lost.max():>10.3f} {lost.mean():>11.3f} "
                  f"{max(r['lost_messages'] for r in runs):>13}")
            out["kill"].append({"interval_s": interval, "lost_s_max": float(lost.max()),
                                "lost_s_mean": float(lost.mean()), "runs": runs})
        print("\nwrite cost per message (crash-safe: flush + fsync every 1 s; baseline: rosbags "
              "Writer, nothing on disk before close):")
        print(f"{'payload B':>10} {'crash-safe us':>13} {'rosbags us':>10} {'ratio':>6}")
        for size, n in ((200, 20000), (1 << 20, 200)):
            r = _write_cost(tmp, size, max(1, int(n * a.write_scale)))
            out["write"].append(r)
            print(f"{size:>10} {r['crash_safe_us']:>13.1f} {r['rosbags_us']:>10.1f} "
                  f"{r['ratio']:>6.2f}")
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    os.environ.setdefault("PYTHONUNBUFFERED", "1")
    sys.exit(main())
