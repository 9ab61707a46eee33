"""Which floor an offline analysis uses, and where it came from.

In order: ``--floor`` (named or ``MU_S,MU_K``); the bag's metadata (``custom_data`` ``floor_*``,
written by ``shoe-floor record`` and the simulator); the bag's ``/floor/condition`` topic (the
best-ranked first condition, ``core.friction.floors.FloorLog``); else the params file's own COF.
The choice travels to the stages in the params mapping under the pseudo-node
:data:`ANALYSIS_KEY` (like the launcher's ``/shoe_floor_graph``).

A recording can hold later floor changes on ``/floor/condition`` (a live parameter change, each
node republishing the floor it uses). Unless ``--floor`` fixes one floor, the slip and RCOF stages
apply each change from its stamp on, to the stage of the node that made it (its foot and kind,
from the condition's ``source``; a source naming no node, e.g. a scene, reaches every stage),
with the same parameter change and ``reconfigure`` the live node ran (:func:`apply_floor`), and
the report names each segment's floor.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.bag.writer import BagError
from shoe_floor_ros.config import node_params
from shoe_floor_ros.core.friction.floors import (
    FLOOR_PARAMETERS,
    FloorCondition,
    FloorLog,
    condition_of,
    from_custom_data,
    parse_floor,
)
from shoe_floor_ros.core.friction.predictor import SlipPredictorConfig
from shoe_floor_ros.msgconv.floor import floor_from_msg
from shoe_floor_ros.topics import FEET

ANALYSIS_KEY = "/shoe_floor_analyze"
TOPIC = "/floor/condition"


@dataclass
class AnalysisFloor:
    floor: FloorCondition
    origin: str                                   # where the analysis took it from
    changes: list[tuple[int, FloorCondition]] = field(default_factory=list)  # in the bag, later
    fixed: bool = False                           # --floor: one floor throughout, changes unused

    @property
    def from_params_file(self) -> bool:
        return self.origin.startswith("the params file")

    def describe(self) -> str:
        return f"{self.floor.describe()} from {self.origin}"

    def notes(self) -> list[str]:
        """One line per recorded change: applied from its stamp on, or not (``--floor``)."""
        how = ("not applied: --floor fixes one floor" if self.fixed
               else "applied from that stamp on")
        return [f"the recording's floor changed at stamp {ns / 1e9:.3f} s to {fc.describe()} "
                f"({fc.source}); {how}" for ns, fc in self.changes]

    def as_params(self) -> dict[str, Any]:
        return {"floor_name": self.floor.name, "floor_mu_static": self.floor.mu_static,
                "floor_mu_kinetic": self.floor.mu_kinetic, "floor_origin": self.origin,
                "floor_changes": [f"{ns / 1e9:.6f} {fc.describe()} ({fc.source})"
                                  for ns, fc in self.changes],
                "floor_changes_applied": not self.fixed,
                "floor_schedule": [] if self.fixed else [
                    [ns, fc.name, fc.mu_static, fc.mu_kinetic, fc.source] for ns, fc in self.changes]}

    def params_for(self, params: dict[str, dict[str, Any]],
                   feet: list[str] | tuple[str, ...]) -> dict[str, dict[str, Any]]:
        """``params`` with this floor's overrides (unless it is the params file's own) and the
        :data:`ANALYSIS_KEY` entry the stages read."""
        out = dict(params)
        if not self.from_params_file:
            for fqn, values in self.floor.overrides(feet).items():
                out[fqn] = {**out.get(fqn, {}), **values}
        out[ANALYSIS_KEY] = self.as_params()
        return out


def bag_floor(bag: str | Path) -> tuple[FloorCondition | None, str, list[tuple[int, FloorCondition]]]:
    """(the floor the bag says it started with, where it says so, later changes on its topic)."""
    log = FloorLog()
    with BagReader(bag) as r:
        try:
            meta = from_custom_data(r.custom_data, "bag metadata")
        except ValueError as exc:
            raise BagError(f"{bag}: metadata.yaml custom_data: {exc}") from None
        if TOPIC in r.topics:
            for m in r.messages([TOPIC]):
                try:
                    # scheduled by the bag's log time, the clock the analysis replays on (a
                    # re-timed or imported bag's header stamps may be on another time base)
                    log.add(m.log_time_ns, floor_from_msg(r.decode(m))[1])
                except ValueError:
                    continue           # a non-finite COF: not a floor (counted nowhere else)
    if meta is not None:
        return meta, "the bag's metadata (custom_data floor_*)", log.changes()
    if log.initial is not None:
        return log.initial, f"the bag's {TOPIC} topic ({log.initial.source})", log.changes()
    return None, "", []


def resolve(cli_floor: str | None, bag: str | Path, params: dict[str, dict[str, Any]],
            params_path: str | None, feet: list[str]) -> AnalysisFloor:
    """The floor to analyse ``bag`` with (see the module docstring); ValueError for a bad
    ``--floor``."""
    found, where, changes = bag_floor(bag)
    if cli_floor:
        return AnalysisFloor(parse_floor(cli_floor, "--floor"), "--floor (overrides the bag's"
                             + (f" {found.describe()})" if found else ": it has none)"), changes,
                             fixed=True)
    if found is not None:
        return AnalysisFloor(found, where, changes)
    foot = feet[0] if feet else "left"
    p = node_params(params, f"/{foot}/slip_predictor")
    d = SlipPredictorConfig()
    fc = condition_of("slip_predictor", {"mu_static": p.get("mu_static", d.mu_static),
                                         "mu_dynamic": p.get("mu_dynamic", d.mu_dynamic)}, "params")
    return AnalysisFloor(fc, f"the params file {params_path or '(defaults)'} (the bag carries "
                             "no floor condition)")


def from_params(params: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """The ANALYSIS_KEY entry (empty when the pipeline was built without one)."""
    return dict(params.get(ANALYSIS_KEY, {}))


def _node_of(source: str) -> tuple[str | None, str | None]:
    """(foot, kind) of a condition's ``source`` (``"/left/rcof_monitor: how (rcof_monitor)"``);
    None for what it does not name."""
    fqn, sep, rest = source.partition(":")
    kind = rest.rsplit("(", 1)[1].rstrip(")") if sep and "(" in rest else None
    parts = fqn.strip().strip("/").split("/")
    foot = parts[0] if len(parts) > 1 and parts[0] in FEET else None
    return foot, kind if kind in FLOOR_PARAMETERS else None


def changes_for(params: dict[str, dict[str, Any]], kind: str, foot: str) -> list[tuple[int, FloorCondition]]:
    """The recorded floor changes the ``kind`` stage of ``foot`` applies, in order: those its
    live node made (same foot and kind), and those of a source naming no node."""
    out = []
    for ns, name, mu_s, mu_k, source in from_params(params).get("floor_schedule", []):
        f, k = _node_of(str(source))
        if (k is None or k == kind) and (f is None or f == foot):
            out.append((int(ns), FloorCondition(str(name), float(mu_s), float(mu_k), str(source))))
    return out


def apply_floor(cfg: Any, kind: str, fc: FloorCondition) -> dict[str, tuple[Any, Any]]:
    """Set ``fc``'s COF on a ``kind`` node's config (``FLOOR_PARAMETERS``), as a live parameter
    change does; returns ``{parameter: (old, new)}`` of what changed (empty: nothing to do)."""
    changed: dict[str, tuple[Any, Any]] = {}
    for param, attr in FLOOR_PARAMETERS[kind].items():
        old, new = getattr(cfg, param), float(getattr(fc, attr))
        if new != old:
            setattr(cfg, param, new)
            changed[param] = (old, new)
    return changed
