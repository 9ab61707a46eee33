"""Helpers for the bag fault tests: numbered messages, chunk layout, a tiny tmpfs."""

from __future__ import annotations

import contextlib
import os
import subprocess
import uuid
from collections.abc import Iterator
from pathlib import Path

import pytest

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.bag.typestore import typestore
from shoe_floor_ros.bag.writer import BagWriter

TOPIC = "/seq"
MSGTYPE = "std_msgs/msg/String"
T0_NS = 1_700_000_000 * 10**9


def write_numbered(w: BagWriter, start: int, n: int, dt_ns: int = 10**6, pad: int = 200) -> None:
    """Messages ``start .. start+n-1`` on /seq; data = the number, padded; log time = i * dt."""
    T = typestore().types
    for i in range(start, start + n):
        w.write(TOPIC, MSGTYPE, T0_NS + i * dt_ns, T[MSGTYPE](data=f"{i} " + "x" * pad))


def chunked_bag(path: Path, chunks: int, per_chunk: int, close: bool = True,
                **kw: object) -> BagWriter:
    """A bag of ``chunks`` chunks of ``per_chunk`` numbered messages each (explicit flushes)."""
    w = BagWriter(path, {"trial": "t1", "subject": "S1"}, **kw)  # type: ignore[arg-type]
    for c in range(chunks):
        write_numbered(w, c * per_chunk, per_chunk)
        w.flush()
    if close:
        w.close()
    return w


def numbers(bag: Path) -> list[int]:
    with BagReader(bag) as r:
        return [int(r.decode(m).data.split()[0]) for m in r.messages()]


@contextlib.contextmanager
def small_tmpfs(size: str = "2m") -> Iterator[Path]:
    """A tmpfs of ``size`` mounted for the test (skips, with the reason, if mounting fails)."""
    mnt = Path("/tmp") / f"shoe_floor_full_{uuid.uuid4().hex[:8]}"
    mnt.mkdir()
    res = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(mnt)],
                         capture_output=True, text=True)
    if res.returncode != 0:
        mnt.rmdir()
        pytest.skip(f"cannot mount a {size} tmpfs to simulate a full disk "
                    f"(needs root / CAP_SYS_ADMIN): {res.stderr.strip()}")
    try:
        yield mnt
    finally:
        subprocess.run(["umount", "-l", str(mnt)], check=False)
        with contextlib.suppress(OSError):
            os.rmdir(mnt)
