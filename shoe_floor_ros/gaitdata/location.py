"""Where the third-party walking recordings live: ``$SHOE_FLOOR_GAIT_DATA`` if set, else the
workplace's shared folder beside the repository (``<repo>/../shared/data/gait``)."""

from __future__ import annotations

import os
from pathlib import Path

ENV = "SHOE_FLOOR_GAIT_DATA"


def gait_data_dir() -> Path:
    env = os.environ.get(ENV)
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[2].parent / "shared" / "data" / "gait"
