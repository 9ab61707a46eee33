"""Available coefficient of friction per floor condition, as the slip predictor and the RCOF
monitor take it (parameters ``mu_static``, ``mu_dynamic``; ``available_cof``).

Dry: seed 000 Table 1 (static 1.05, dynamic 0.75). Soap: the paper compares the RCOF at the slip
with mu_SoapDyn = 0.1 (Sec. 4.2), so both are 0.1 here (docs/friction.md, "Soap COF").
"""

from __future__ import annotations

from typing import Any

FLOORS: dict[str, dict[str, float]] = {
    "soap": {"mu_static": 0.1, "mu_dynamic": 0.1},
    "dry": {"mu_static": 1.05, "mu_dynamic": 0.75},
}


def floor_overrides(floor: str, feet: list[str] | tuple[str, ...]) -> dict[str, dict[str, Any]]:
    """Flat parameter overrides per node FQN for ``floor`` (see shoe_floor_ros.config)."""
    if floor not in FLOORS:
        raise ValueError(f"unknown floor {floor!r}; known: {sorted(FLOORS)}")
    mu = FLOORS[floor]
    out: dict[str, dict[str, Any]] = {}
    for foot in feet:
        out[f"/{foot}/slip_predictor"] = dict(mu)
        out[f"/{foot}/rcof_monitor"] = {"available_cof": mu["mu_static"]}
    return out
