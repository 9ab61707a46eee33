"""Where the package's files are: config, scenes, bags, message definitions, the gait data.

Looked up as ``ament_index`` does for ``get_package_share_directory``: ``<prefix>/share/<package>``
for each prefix of ``AMENT_PREFIX_PATH``, then this interpreter's prefix (a venv or a colcon
install, where ``setup.py`` / the CMake package install them); a source checkout (the directory
holding ``package.xml`` above this package) is the development fallback. One helper for every
file the code reads, so an installed package works with the source tree out of reach.
"""

from __future__ import annotations

import os
import sys
from functools import cache
from pathlib import Path

PACKAGE = "shoe_floor_ros"
MSG_PACKAGE = "shoe_floor_msgs"
GAIT_DATA_ENV = "SHOE_FLOOR_GAIT_DATA"


def _prefixes() -> list[Path]:
    env = [Path(p) for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    return [*env, Path(sys.prefix)]


def share_dir(package: str = PACKAGE) -> Path | None:
    """The first installed ``share/<package>`` directory, or None."""
    for prefix in _prefixes():
        cand = prefix / "share" / package
        if cand.is_dir():
            return cand
    return None


@cache
def source_root() -> Path | None:
    """The source checkout this package runs from (development), or None when installed."""
    root = Path(__file__).resolve().parents[1]
    return root if (root / "package.xml").is_file() and (root / PACKAGE).is_dir() else None


def resource(rel: str, package: str = PACKAGE, source_rel: str | None = None) -> Path:
    """``share/<package>/<rel>`` if installed there, else ``<checkout>/<source_rel or rel>``.

    Raises FileNotFoundError naming every place looked at."""
    looked: list[Path] = []
    share = share_dir(package)
    if share is not None:
        cand = share / rel
        if cand.exists():
            return cand
        looked.append(cand)
    root = source_root()
    if root is not None:
        cand = root / (source_rel or rel)
        if cand.exists():
            return cand
        looked.append(cand)
    where = ", ".join(map(str, looked)) or f"no share/{package} under {_prefixes()}"
    raise FileNotFoundError(f"{package} resource {rel!r} not found (looked in {where})")


def config_file(name: str = "graph.yaml") -> Path:
    """A file of ``config/`` (the default graph's params file by default)."""
    return resource(f"config/{name}")


def scenes_dir() -> Path:
    return resource("config/scenes")


def bags_dir() -> Path:
    """The committed example bags."""
    return resource("bags")


def msg_dir() -> Path:
    """The ``shoe_floor_msgs`` ``.msg`` files (installed package, else ``msg_defs/msg``)."""
    return resource("msg", MSG_PACKAGE, source_rel="msg_defs/msg")


def gait_data_dir() -> Path:
    """The third-party walking recordings: ``$SHOE_FLOOR_GAIT_DATA``, else the first
    ``shared/data/gait`` beside the checkout or one of its parents (a worktree's too)."""
    env = os.environ.get(GAIT_DATA_ENV)
    if env:
        return Path(env)
    root = source_root() or Path.cwd()
    for parent in root.parents:
        cand = parent / "shared" / "data" / "gait"
        if cand.is_dir():
            return cand
    return root.parent / "shared" / "data" / "gait"
