"""Coefficients of friction per floor condition.

``TABLE_1_COF``: seed 000 Table 1, (static, dynamic) of the sole on each floor; the simulator's
physics uses these. ``FLOORS``: the available COF the slip predictor and the RCOF monitor are
configured with (``mu_static``, ``mu_dynamic``; ``available_cof``). Dry: Table 1. Soap: the paper
compares the RCOF at the slip with mu_SoapDyn = 0.1 (Sec. 4.2), so both are 0.1 there
(docs/friction.md, "Soap COF").
"""

from __future__ import annotations

from typing import Any

TABLE_1_COF: dict[str, tuple[float, float]] = {"dry": (1.05, 0.75), "soap": (0.55, 0.10)}

FLOORS: dict[str, dict[str, float]] = {
    "soap": {"mu_static": TABLE_1_COF["soap"][1], "mu_dynamic": TABLE_1_COF["soap"][1]},
    "dry": {"mu_static": TABLE_1_COF["dry"][0], "mu_dynamic": TABLE_1_COF["dry"][1]},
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
