"""Every constant the core (and msgconv) mirrors from ``msg_defs/msg/*.msg`` has the value the
message definition gives it: the ``.msg`` files are parsed here, the mirrors imported."""

from __future__ import annotations

import re

import pytest

from shoe_floor_ros.core.friction import alerts
from shoe_floor_ros.core.interfaces import ContourSource
from shoe_floor_ros.core.pressure.estimator import STATUS_OK as ESTIMATOR_STATUS_OK
from shoe_floor_ros.core.pressure.estimator import PressureFlags
from shoe_floor_ros.core.psecr import calibration
from shoe_floor_ros.core.rcof import gait_events
from shoe_floor_ros.core.vision import pipeline
from shoe_floor_ros.msgconv import friction, rcof
from shoe_floor_ros.resources import msg_dir

CONST = re.compile(r"^\s*\w+\s+([A-Z][A-Z0-9_]*)\s*=\s*(-?\d+)")


def msg_constants() -> dict[str, dict[str, int]]:
    out: dict[str, dict[str, int]] = {}
    for path in sorted(msg_dir().glob("*.msg")):
        for line in path.read_text().splitlines():
            m = CONST.match(line.split("#", 1)[0])
            if m:
                out.setdefault(path.stem, {})[m.group(1)] = int(m.group(2))
    return out


MIRRORS: list[tuple[str, int]] = [
    *[(f"PsecrReadings.{n}", getattr(calibration, n))
      for n in ("STATUS_OK", "STATUS_SATURATED", "STATUS_DEAD", "STATUS_INVALID")],
    ("PsecrReadings.STATUS_OK", ESTIMATOR_STATUS_OK),
    *[(f"PressureField.FLAG_{n}", int(f)) for n, f in PressureFlags.__members__.items()],
    *[(f"ContactContour.SOURCE_{s.name}", int(s)) for s in ContourSource],
    *[(f"DotField.{n}", getattr(pipeline, n))
      for n in ("DOT_STICK", "DOT_SLIP", "DOT_LOST", "DOT_OUTSIDE")],
    ("DotField.DOT_SLIP", friction.DOT_SLIP),
    *[(f"SlipAlert.TYPE_{k.upper()}", v) for k, v in friction.ALERT_TYPES.items()],
    *[(f"SlipAlert.{n}", getattr(alerts, n))
      for n in ("SOURCE_MODEL", "SOURCE_RCOF", "SOURCE_VISION", "SOURCE_FUSED")],
    ("SlipAlert.TYPE_ONSET", rcof.TYPE_ONSET),
    ("SlipAlert.SOURCE_RCOF", rcof.SOURCE_RCOF),
    ("RcofState.PHASE_SWING", rcof.PHASE_SWING),
    ("RcofState.PHASE_STANCE", rcof.PHASE_STANCE),
    ("GaitEvent.HEEL_STRIKE", gait_events.HEEL_STRIKE),
    ("GaitEvent.TOE_OFF", gait_events.TOE_OFF),
]


@pytest.mark.parametrize(("name", "value"), MIRRORS, ids=[m[0] for m in MIRRORS])
def test_core_mirror_equals_msg_definition(name: str, value: int) -> None:
    msg, const = name.split(".")
    defs = msg_constants()
    assert const in defs.get(msg, {}), f"{name} is not defined in msg_defs/msg/{msg}.msg"
    assert value == defs[msg][const], f"{name}: core mirror {value} != .msg {defs[msg][const]}"


def test_every_mirrored_message_constant_is_pinned() -> None:
    """A constant added to a mirrored group in a .msg file must get its core mirror (and a pin)."""
    pinned = {m[0] for m in MIRRORS}
    prefixes = {n.split(".")[0] + "." + n.split(".")[1].split("_")[0] for n in pinned}
    for msg, consts in msg_constants().items():
        for c in consts:
            if f"{msg}.{c.split('_')[0]}" in prefixes:
                assert f"{msg}.{c}" in pinned, f"{msg}.{c} has no pinned core mirror"


def test_rclpy_and_rosbags_classes_carry_the_same_constants() -> None:
    """The generated classes (what a node sees) agree with the parsed definitions."""
    import shoe_floor_msgs.msg as live

    from shoe_floor_ros.bag.typestore import typestore

    ts = typestore().types
    for msg, consts in msg_constants().items():
        for c, v in consts.items():
            lv = getattr(getattr(live, msg), c)
            assert (int.from_bytes(lv, "little") if isinstance(lv, bytes) else lv) == v, (msg, c)
            assert getattr(ts[f"shoe_floor_msgs/msg/{msg}"], c) == v, (msg, c)
