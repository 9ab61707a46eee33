"""The trials of a study: inputs expanded into bags and lab files, stable ids, content hashes.

An input is a bag directory (``metadata.yaml`` or ``*.mcap`` inside), a ``.mcap`` file of one, a
lab file (``.c3d``, ``.mot``/``.sto``, ``.csv``) or a directory searched recursively for those.
The id of a trial (its output directory name) is the bag directory's or the file's name; names
that collide get their parent directory's name in front, then a hash of the path.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from shoe_floor_ros.offline.analyze_trial import LAB_SUFFIXES, input_kind

CHUNK = 1 << 20


@dataclass(frozen=True)
class Trial:
    trial_id: str
    path: Path          # a bag directory or a lab file
    kind: str


def is_bag_dir(p: Path) -> bool:
    return p.is_dir() and ((p / "metadata.yaml").is_file() or any(p.glob("*.mcap")))


def _walk(root: Path, exclude: Path | None) -> list[Path]:
    if exclude is not None and (root == exclude or exclude in root.parents):
        return []
    if is_bag_dir(root):
        return [root]
    found: list[Path] = []
    for child in sorted(root.iterdir()):
        if child.name.startswith("."):
            continue
        if child.is_dir():
            found += _walk(child, exclude)
        elif child.suffix.lower() in LAB_SUFFIXES:
            found.append(child)
    return found


def discover(inputs: list[str | Path], exclude: Path | None = None) -> list[Trial]:
    """Every trial under ``inputs`` (sorted, de-duplicated); ValueError names a missing input."""
    paths: list[Path] = []
    for raw in inputs:
        p = Path(raw).resolve()
        if not p.exists():
            raise ValueError(f"{raw}: no such file or directory")
        if p.is_file() and p.suffix.lower() == ".mcap":
            p = p.parent
        if p.is_dir():
            paths += _walk(p, exclude.resolve() if exclude else None)
        else:
            input_kind(p)       # a file of an unknown kind is an error, not silently skipped
            paths.append(p)
    unique = list(dict.fromkeys(paths))
    return [Trial(tid, p, input_kind(p)) for tid, p in zip(_ids(unique), unique, strict=True)]


def _ids(paths: list[Path]) -> list[str]:
    names = [p.name for p in paths]
    ids = []
    for p, name in zip(paths, names, strict=True):
        if names.count(name) == 1:
            ids.append(name)
            continue
        longer = f"{p.parent.name}__{name}"
        if sum(1 for q in paths if f"{q.parent.name}__{q.name}" == longer) == 1:
            ids.append(longer)
        else:
            ids.append(f"{longer}__{hashlib.sha256(str(p).encode()).hexdigest()[:8]}")
    return ids


def _files_of(trial: Trial) -> list[Path]:
    if trial.kind == "bag":
        return sorted(f for f in trial.path.iterdir() if f.is_file())
    if trial.kind in ("mot", "sto"):   # the ExternalLoads .xml beside it maps its columns
        return [trial.path, *sorted(trial.path.parent.glob("*.xml"))]
    return [trial.path]


def input_hash(trial: Trial) -> str:
    """SHA-256 of the names and contents of every file the trial's analysis reads."""
    h = hashlib.sha256()
    for f in _files_of(trial):
        h.update(f.name.encode() + b"\0")
        with f.open("rb") as fh:
            while chunk := fh.read(CHUNK):
                h.update(chunk)
    return h.hexdigest()


def config_hash(params: dict[str, dict[str, Any]], floor: str | None, feet: tuple[str, ...]) -> str:
    """SHA-256 of the analysis settings (params file content, floor override, feet)."""
    blob = json.dumps({"params": params, "floor": floor, "feet": list(feet)}, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()
