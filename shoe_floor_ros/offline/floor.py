"""Which floor an offline analysis uses, and where it came from.

In order: ``--floor`` (named or ``MU_S,MU_K``); the bag's metadata (``custom_data`` ``floor_*``,
written by ``shoe-floor record`` and the simulator); the bag's ``/floor/condition`` topic (the
best-ranked first condition, ``core.friction.floors.FloorLog``); else the params file's own COF.
The choice travels to the report stage in the params mapping under the pseudo-node
:data:`ANALYSIS_KEY` (like the launcher's ``/shoe_floor_graph``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.bag.writer import BagError
from shoe_floor_ros.config import node_params
from shoe_floor_ros.core.friction.floors import (
    FloorCondition,
    FloorLog,
    condition_of,
    from_custom_data,
    parse_floor,
)
from shoe_floor_ros.core.friction.predictor import SlipPredictorConfig
from shoe_floor_ros.msgconv.floor import floor_from_msg

ANALYSIS_KEY = "/shoe_floor_analyze"
TOPIC = "/floor/condition"


@dataclass
class AnalysisFloor:
    floor: FloorCondition
    origin: str                                   # where the analysis took it from
    changes: list[tuple[int, FloorCondition]] = field(default_factory=list)  # in the bag, later

    def describe(self) -> str:
        return f"{self.floor.describe()} from {self.origin}"

    def as_params(self) -> dict[str, Any]:
        return {"floor_name": self.floor.name, "floor_mu_static": self.floor.mu_static,
                "floor_mu_kinetic": self.floor.mu_kinetic, "floor_origin": self.origin,
                "floor_changes": [f"{ns / 1e9:.6f} {fc.describe()} ({fc.source})"
                                  for ns, fc in self.changes]}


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
                    log.add(*floor_from_msg(r.decode(m)))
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
                             + (f" {found.describe()})" if found else ": it has none)"), changes)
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
