"""Coefficients of friction per floor condition, and the floor condition a recording carries.

``TABLE_1_COF``: SFI Table 1, (static, dynamic) of the sole on each floor; the simulator's
physics uses these. ``FLOORS``: the available COF the slip predictor and the RCOF monitor are
configured with (``mu_static``, ``mu_dynamic``; ``available_cof`` = ``mu_static``). Dry: Table 1.
Soap: the paper compares the RCOF at the slip with mu_SoapDyn = 0.1 (Sec. 4.2), so both are 0.1
there (docs/friction.md, "Soap COF").

:class:`FloorCondition` is what travels on ``/floor/condition`` and in a bag's ``custom_data``
(keys ``floor_name``, ``floor_mu_static``, ``floor_mu_kinetic``): the COF the detector uses, not
the floor's true COF (only a simulator knows that).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from shoe_floor_ros.core import checks

TABLE_1_COF: dict[str, tuple[float, float]] = {"dry": (1.05, 0.75), "soap": (0.55, 0.10)}

FLOORS: dict[str, dict[str, float]] = {
    "soap": {"mu_static": TABLE_1_COF["soap"][1], "mu_dynamic": TABLE_1_COF["soap"][1]},
    "dry": {"mu_static": TABLE_1_COF["dry"][0], "mu_dynamic": TABLE_1_COF["dry"][1]},
}
CUSTOM = "custom"
#: bag metadata (rosbag2 ``custom_data``) keys of the floor condition (BRIEF shared contract)
CUSTOM_DATA_KEYS = ("floor_name", "floor_mu_static", "floor_mu_kinetic")
#: the parameters that carry the floor: node kind -> {parameter: FloorCondition attribute}
FLOOR_PARAMETERS: dict[str, dict[str, str]] = {
    "slip_predictor": {"mu_static": "mu_static", "mu_dynamic": "mu_kinetic"},
    "rcof_monitor": {"available_cof": "mu_static"},
}


@dataclass(frozen=True)
class FloorCondition:
    """Available COF of the sole on the floor (static while sticking, kinetic while sliding)."""

    name: str
    mu_static: float
    mu_kinetic: float
    source: str = ""

    def __post_init__(self) -> None:
        check_mu(self.mu_static, "mu_static")
        check_mu(self.mu_kinetic, "mu_kinetic")

    def describe(self) -> str:
        return f"{self.name} (mu_s {self.mu_static:g}, mu_k {self.mu_kinetic:g})"

    def custom_data(self) -> dict[str, str]:
        """The bag metadata entries of this condition (``repr`` keeps every digit)."""
        return {"floor_name": self.name, "floor_mu_static": repr(float(self.mu_static)),
                "floor_mu_kinetic": repr(float(self.mu_kinetic))}

    def overrides(self, feet: list[str] | tuple[str, ...]) -> dict[str, dict[str, Any]]:
        """Flat parameter overrides per node FQN that make the models use this floor."""
        out: dict[str, dict[str, Any]] = {}
        for foot in feet:
            for kind, params in FLOOR_PARAMETERS.items():
                out[f"/{foot}/{kind}"] = {p: float(getattr(self, a)) for p, a in params.items()}
        return out


def floor_kind(cfg: Any) -> str | None:
    """The ``FLOOR_PARAMETERS`` kind whose parameters are all fields of the config ``cfg``."""
    for kind, params in FLOOR_PARAMETERS.items():
        if all(hasattr(cfg, p) for p in params):
            return kind
    return None


def check_mu(v: Any, what: str = "COF") -> float:
    """A COF must be a finite number > 0 (ValueError naming ``what`` otherwise)."""
    return checks.positive_value(v, what)


def floor_name(mu_static: float, mu_kinetic: float) -> str:
    """The named floor with exactly these COF (``FLOORS``), else ``custom``."""
    for name, mu in FLOORS.items():
        if math.isclose(mu["mu_static"], mu_static) and math.isclose(mu["mu_dynamic"], mu_kinetic):
            return name
    return CUSTOM


def named_floor(name: str, source: str = "") -> FloorCondition:
    if name not in FLOORS:
        raise ValueError(f"unknown floor {name!r}; known: {', '.join(sorted(FLOORS))} or MU_S,MU_K")
    mu = FLOORS[name]
    return FloorCondition(name, mu["mu_static"], mu["mu_dynamic"], source)


def parse_floor(spec: str, source: str = "") -> FloorCondition:
    """``dry``, ``soap`` or ``MU_S,MU_K`` (e.g. ``0.4,0.3``; one number = both) -> condition."""
    spec = spec.strip()
    if spec in FLOORS:
        return named_floor(spec, source)
    parts = [p.strip() for p in spec.split(",")]
    try:
        mus = [float(p) for p in parts]
    except ValueError:
        raise ValueError(f"floor {spec!r}: not a known floor ({', '.join(sorted(FLOORS))}) "
                         f"nor MU_S,MU_K numbers") from None
    if len(mus) not in (1, 2):
        raise ValueError(f"floor {spec!r}: give MU_S,MU_K (two numbers)")
    ms, mk = mus[0], mus[-1]
    check_mu(ms, "mu_static")
    check_mu(mk, "mu_kinetic")
    if mk > ms:
        raise ValueError(f"floor {spec!r}: kinetic COF {mk:g} > static COF {ms:g}")
    return FloorCondition(floor_name(ms, mk), ms, mk, source)


def from_custom_data(data: Mapping[str, str], source: str = "bag metadata") -> FloorCondition | None:
    """The floor condition of a bag's ``custom_data`` (None when it has none).

    Raises ValueError naming the key when the entries are present but unreadable."""
    if not any(k in data for k in CUSTOM_DATA_KEYS):
        return None
    missing = [k for k in CUSTOM_DATA_KEYS if k not in data]
    if missing:
        raise ValueError(f"floor condition incomplete: no {', '.join(missing)}")
    try:
        ms, mk = float(data["floor_mu_static"]), float(data["floor_mu_kinetic"])
    except ValueError:
        raise ValueError(f"floor condition: floor_mu_static {data['floor_mu_static']!r} / "
                         f"floor_mu_kinetic {data['floor_mu_kinetic']!r} are not numbers") from None
    return FloorCondition(str(data["floor_name"]), ms, mk, source)


def condition_of(kind: str, values: Mapping[str, float], source: str = "") -> FloorCondition:
    """The floor a node of ``kind`` (``FLOOR_PARAMETERS``) uses, from its parameter ``values``.

    The slip predictor holds both COF. The RCOF monitor holds one (``available_cof``, compared
    with the RCOF): it is a named floor when that is the floor's static COF, else ``custom`` with
    both COF equal to it."""
    params = FLOOR_PARAMETERS[kind]
    got = {attr: float(values[p]) for p, attr in params.items()}
    if "mu_kinetic" in got:
        return FloorCondition(floor_name(got["mu_static"], got["mu_kinetic"]), got["mu_static"],
                              got["mu_kinetic"], source)
    for name in FLOORS:
        fc = named_floor(name, source)
        if all(math.isclose(getattr(fc, a), v) for a, v in got.items()):
            return fc
    ms = got["mu_static"]
    return FloorCondition(CUSTOM, ms, ms, source)


def source_text(node_fqn: str, kind: str, how: str) -> str:
    """``source`` of a node's condition: ``"<fqn>: <how> (<kind>)"`` (:func:`rank` reads the kind,
    :func:`source_key` the node and kind)."""
    return f"{node_fqn}: {how} ({kind})"


def source_key(source: str) -> str:
    """The node and kind of a ``source`` (``"/left/rcof_monitor (rcof_monitor)"``), without how
    it was set: one key per publisher of conditions."""
    fqn, _, rest = source.partition(":")
    kind = rest.rsplit("(", 1)[1] if "(" in rest else ""
    return f"{fqn} ({kind}" if kind else fqn


def rank(fc: FloorCondition) -> int:
    """0 for a condition that holds both COF (the slip predictor's, a scene's, ``floor set``'s);
    1 for one that holds a single COF (the RCOF monitor's ``available_cof``)."""
    single = [k for k, ps in FLOOR_PARAMETERS.items() if "mu_kinetic" not in ps.values()]
    return int(any(f"({k})" in fc.source for k in single))


class FloorLog:
    """The floor conditions seen in a recording, in order: :attr:`initial` is the first one of
    the best :func:`rank` (what the recording started with), :attr:`changes` every later one."""

    def __init__(self) -> None:
        self.initial: FloorCondition | None = None
        self.seen: list[tuple[int, FloorCondition]] = []

    def add(self, stamp_ns: int, fc: FloorCondition) -> bool:
        """Record one; True when :attr:`initial` changed."""
        self.seen.append((int(stamp_ns), fc))
        if self.initial is None or rank(fc) < rank(self.initial):
            self.initial = fc
            return True
        return False

    def changes(self) -> list[tuple[int, FloorCondition]]:
        """Conditions after the first of each source that differ from that source's previous one."""
        last: dict[str, tuple[float, float]] = {}
        out = []
        for ns, fc in self.seen:
            node = source_key(fc.source)
            mu = (fc.mu_static, fc.mu_kinetic)
            if node in last and last[node] != mu:
                out.append((ns, fc))
            last[node] = mu
        return out


def floor_overrides(floor: str, feet: list[str] | tuple[str, ...]) -> dict[str, dict[str, Any]]:
    """Flat parameter overrides per node FQN for ``floor`` (see shoe_floor_ros.config)."""
    return named_floor(floor).overrides(feet)
