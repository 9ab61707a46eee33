"""Fast DDS XML profile with a 16 MiB shared-memory segment for 1 MiB camera frames.

Fast DDS reads ``FASTRTPS_DEFAULT_PROFILES_FILE`` when the first participant is created, so
:func:`ensure_profile` must run before ``rclpy.init``. An explicitly set variable is respected.
See ``config/fastdds_shm.xml`` and the shared notes (default 512 KiB segments lose 31 % of the
images at 112 Hz; 16 MiB segments lose none).
"""

from __future__ import annotations

import os
from pathlib import Path

from shoe_floor_ros.resources import config_file

ENV = "FASTRTPS_DEFAULT_PROFILES_FILE"
FILE_NAME = "fastdds_shm.xml"


def profile_path() -> Path | None:
    """The installed (else the checkout's) ``config/fastdds_shm.xml``, or None."""
    try:
        return config_file(FILE_NAME)
    except FileNotFoundError:
        return None


def ensure_profile() -> str | None:
    """Set FASTRTPS_DEFAULT_PROFILES_FILE to the SHM profile unless it is set; return its value."""
    if not os.environ.get(ENV):
        p = profile_path()
        if p is not None:
            os.environ[ENV] = str(p)
    return os.environ.get(ENV)
