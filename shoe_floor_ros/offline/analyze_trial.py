"""One trial through the offline analysis: the single entry point ``shoe-floor study`` (and any
batch tool) calls, so only this function follows changes of the offline pipeline's internals.

A trial is a rosbag2 bag directory or a lab force-plate file (``.c3d``, ``.mot``/``.sto``,
``.csv``: imported on the fly by :mod:`shoe_floor_ros.gaitdata.importer` into a temporary bag,
then analysed like any bag). The analysis writes the files of ``shoe-floor analyze`` into
``out_dir`` (``steps.csv``, ``alerts.csv``, ``rcof_<foot>.csv``, ``report.html``, ...) and returns
the rows a study aggregates, so a caller on another host needs no shared file system.
"""

from __future__ import annotations

import csv
import shutil
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

LAB_SUFFIXES = (".c3d", ".mot", ".sto", ".csv")
FEET = ("left", "right")


@dataclass
class TrialResult:
    """What a study keeps of one analysed trial (every field picklable, JSON-able)."""

    input_path: str
    out_dir: str
    kind: str                                   # "bag" or the lab file's suffix ("c3d", ...)
    custom_data: dict[str, str]                 # bag metadata custom_data ({} for lab files)
    messages: int
    elapsed_s: float
    summary: dict[str, Any]                     # the pipeline's summary (per stage)
    steps: list[dict[str, Any]] = field(default_factory=list)         # steps.csv rows
    alerts: list[dict[str, Any]] = field(default_factory=list)        # alerts.csv rows
    alert_scores: list[dict[str, Any]] = field(default_factory=list)  # alert_scores.csv rows
    rcof_alerts: dict[str, int] = field(default_factory=dict)         # foot -> RCOF monitor alerts
    floor: dict[str, Any] = field(default_factory=dict)   # the floor analysed with ({}: params file)
    notes: list[str] = field(default_factory=list)        # importer / floor notes


def input_kind(path: str | Path) -> str:
    """``bag`` for a bag directory (or its ``.mcap``), else the lab file suffix; ValueError else."""
    p = Path(path)
    if p.is_dir():
        return "bag"
    suffix = p.suffix.lower()
    if suffix == ".mcap":
        return "bag"
    if suffix in LAB_SUFFIXES:
        return suffix[1:]
    raise ValueError(f"{p}: not a bag directory nor a lab file ({', '.join(LAB_SUFFIXES)})")


def bag_custom_data(bag: str | Path) -> dict[str, str]:
    """The rosbag2 ``metadata.yaml`` ``custom_data`` mapping (``{}`` when absent)."""
    from shoe_floor_ros.bag.reader import BagReader

    with BagReader(bag) as reader:
        return dict(reader.custom_data)


def _stages(params: dict[str, dict[str, Any]], feet: tuple[str, ...]) -> list[Any]:
    from shoe_floor_ros.offline.stages import build_stages

    return build_stages(params, list(feet))


def _read_rows(path: Path) -> list[dict[str, Any]]:
    if not path.is_file():
        return []
    with path.open(newline="") as fh:
        rows: list[dict[str, Any]] = list(csv.DictReader(fh))
    for r in rows:
        for k, v in r.items():
            try:
                r[k] = int(v)
            except (TypeError, ValueError):
                try:
                    r[k] = float(v)
                except (TypeError, ValueError):
                    pass
    return rows


def analyze_trial(input_path: str | Path, out_dir: str | Path,
                  config: dict[str, dict[str, Any]], floor: str | None = None,
                  feet: tuple[str, ...] = FEET, threads: int | None = None) -> TrialResult:
    """Analyse one trial into ``out_dir``; raises (BagError, GaitImportError, ...) on bad input.

    ``config``: a loaded params file (:func:`shoe_floor_ros.config.load_params_file`);
    ``floor``: ``dry`` / ``soap`` / ``MU_S,MU_K`` sets the available COF as ``analyze --floor``
    does; without it the bag's floor (metadata, else its ``/floor/condition``, with later changes
    applied from their stamps on) does, else the params file's values stand: one resolver,
    :func:`shoe_floor_ros.offline.floor.resolve` (a bag's unreadable floor metadata is a BagError).
    ``threads``: of :meth:`~shoe_floor_ros.offline.pipeline.Pipeline.run_bag` (None: its default).
    """
    from shoe_floor_ros.offline.floor import resolve
    from shoe_floor_ros.offline.pipeline import Pipeline

    t0 = time.perf_counter()
    src, out = Path(input_path), Path(out_dir)
    kind = input_kind(src)
    if out.exists():
        shutil.rmtree(out)       # a rerun (resumed or retried after a lost worker) starts clean
    out.mkdir(parents=True)
    tmp: str | None = None
    notes: list[str] = []
    try:
        if kind == "bag":
            bag = src.parent if src.suffix.lower() == ".mcap" else src
            custom = bag_custom_data(bag)
        else:
            from shoe_floor_ros.gaitdata.importer import load, write_bag

            rec = load(src)
            notes = list(rec.notes)
            tmp = tempfile.mkdtemp(prefix="shoe-floor-trial-")
            bag = Path(tmp) / "bag"
            write_bag(rec, bag)
            custom = {}
        af = resolve(floor, bag, config, None, list(feet))
        notes += af.notes()
        params = af.params_for(config, feet)
        fc = None if af.from_params_file else af.floor
        pipe = Pipeline(_stages(params, feet))
        n = pipe.run_bag(bag, progress=False, threads=threads)
        summary = pipe.finish(out)
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
    rcof = summary.get("rcof", {})
    return TrialResult(
        input_path=str(src), out_dir=str(out), kind=kind, custom_data=custom, messages=n,
        elapsed_s=time.perf_counter() - t0, summary=summary,
        steps=_read_rows(out / "steps.csv"), alerts=_read_rows(out / "alerts.csv"),
        alert_scores=_read_rows(out / "alert_scores.csv"),
        rcof_alerts={f: int(rcof[f].get("alerts", 0)) for f in feet if isinstance(rcof.get(f), dict)},
        floor={} if fc is None else {"name": fc.name, "mu_static": fc.mu_static,
                                      "mu_kinetic": fc.mu_kinetic, "source": fc.source},
        notes=notes)
