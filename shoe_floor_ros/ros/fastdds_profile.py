"""Fast DDS XML profile with a 16 MiB shared-memory segment for 1 MiB camera frames.

Fast DDS reads ``FASTRTPS_DEFAULT_PROFILES_FILE`` when the first participant is created, so
:func:`ensure_profile` must run before ``rclpy.init``. An explicitly set variable is respected.
See ``config/fastdds_shm.xml`` and the shared notes (default 512 KiB segments lose 31 % of the
images at 112 Hz; 16 MiB segments lose none).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

ENV = "FASTRTPS_DEFAULT_PROFILES_FILE"
FILE_NAME = "fastdds_shm.xml"


def profile_path() -> Path | None:
    """config/fastdds_shm.xml of a source checkout, else the installed share/ copy."""
    for cand in (Path(__file__).resolve().parents[2] / "config" / FILE_NAME,
                 Path(sys.prefix) / "share" / "shoe_floor_ros" / "config" / FILE_NAME):
        if cand.is_file():
            return cand
    return None


def ensure_profile() -> str | None:
    """Set FASTRTPS_DEFAULT_PROFILES_FILE to the SHM profile unless it is set; return its value."""
    if not os.environ.get(ENV):
        p = profile_path()
        if p is not None:
            os.environ[ENV] = str(p)
    return os.environ.get(ENV)
