"""The study's manifest, ``DIR/manifest.json``: what makes a study resumable.

Per trial id: the input and config hashes it was analysed with, its status (``ok`` / ``failed``)
and error; the trial's result (:class:`~shoe_floor_ros.offline.analyze_trial.TrialResult` as
JSON) is in ``DIR/results/<trial_id>.json``. A trial whose entry is ``ok`` with the same two
hashes and whose result file exists is not analysed again; a failed one always is. The file is
rewritten atomically (temp file + rename) after every finished trial, so a study interrupted at
any point resumes from the last one.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

VERSION = 1


@dataclass
class Entry:
    input: str
    input_hash: str
    config_hash: str
    status: str                 # "ok" or "failed"
    error: str = ""
    elapsed_s: float = 0.0
    worker: str = ""            # host:pid of the worker process that analysed it
    finished_utc: str = ""


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


class Manifest:
    def __init__(self, out_dir: Path) -> None:
        self.dir = out_dir
        self.path = out_dir / "manifest.json"
        self.results_dir = out_dir / "results"
        self.entries: dict[str, Entry] = {}
        if self.path.is_file():
            try:
                data = json.loads(self.path.read_text())
                self.entries = {k: Entry(**v) for k, v in data.get("trials", {}).items()}
            except (ValueError, TypeError) as exc:
                raise ValueError(f"{self.path}: unreadable study manifest ({exc}); "
                                 "move it away to start the study afresh") from None

    def result_path(self, trial_id: str) -> Path:
        return self.results_dir / f"{trial_id}.json"

    def done(self, trial_id: str, input_hash: str, config_hash: str) -> dict[str, Any] | None:
        """The stored result of a finished trial with these hashes, else None."""
        e = self.entries.get(trial_id)
        if e is None or e.status != "ok" or (e.input_hash, e.config_hash) != (input_hash, config_hash):
            return None
        try:
            result: dict[str, Any] = json.loads(self.result_path(trial_id).read_text())
        except (OSError, ValueError):
            return None
        return result

    def record(self, trial_id: str, entry: Entry, result: dict[str, Any] | None) -> None:
        entry.finished_utc = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
        if result is not None:
            self.results_dir.mkdir(parents=True, exist_ok=True)
            _atomic_write(self.result_path(trial_id), json.dumps(result, default=str))
        self.entries[trial_id] = entry
        self.save()

    def save(self) -> None:
        self.dir.mkdir(parents=True, exist_ok=True)
        body = {"version": VERSION, "trials": {k: vars(v) for k, v in sorted(self.entries.items())}}
        _atomic_write(self.path, json.dumps(body, indent=1))
