"""Live parameters: real slip_predictor / rcof_monitor processes on an isolated
DDS domain, changed through the standard parameter services (``SetParameters``, what ``ros2 param
set`` calls): a read-only parameter and an invalid value are refused with the reason, a valid
floor change is applied, logged and published on ``/floor/condition``."""

from __future__ import annotations

import math

import pytest
from rclpy.parameter import Parameter

from shoe_floor_ros.core.friction.floors import (
    FloorCondition,
    condition_of,
    floor_name,
    from_custom_data,
    parse_floor,
)
from shoe_floor_ros.ros.floorctl import FloorClient

SP = "/left/slip_predictor"
RM = "/left/rcof_monitor"


def _set(client: FloorClient, fqn: str, name: str, value: object) -> tuple[bool, str]:
    ptype = Parameter.Type.from_parameter_value(value)
    res = client.call(fqn, lambda c: c.set_parameters([Parameter(name, ptype, value)]))
    return res.results[0].successful, res.results[0].reason


@pytest.fixture
def nodes(spawn, shoe_floor):
    sp = spawn(*shoe_floor[:2], "shoe_floor_ros.nodes.slip_predictor", "--ros-args",
               "-r", "__node:=slip_predictor", "-r", "__ns:=/left",
               "--params-file", "config/graph.yaml")
    rm = spawn(*shoe_floor[:2], "shoe_floor_ros.nodes.rcof_monitor", "--ros-args",
               "-r", "__node:=rcof_monitor", "-r", "__ns:=/left", "--params-file", "config/graph.yaml")
    sp.wait_for("ready")
    rm.wait_for("ready")
    with FloorClient() as client:
        yield sp, rm, client


def test_read_only_and_invalid_changes_are_refused_with_the_reason(nodes) -> None:
    sp, _rm, client = nodes
    ok, why = _set(client, SP, "sole.shore_a", 30.0)
    assert not ok and "read-only" in why and "sole.shore_a" in why
    desc = client.call(SP, lambda c: c.describe_parameters(["sole.shore_a", "mu_static"])).descriptors
    assert desc[0].read_only and "fixed at start-up" in desc[0].description
    assert not desc[1].read_only and "live" in desc[1].description
    ok, why = _set(client, RM, "foot", "right")
    assert not ok and "read-only" in why
    for bad in (-0.2, 0.0, math.nan, math.inf):
        ok, why = _set(client, SP, "mu_static", bad)
        assert not ok and "mu_static must be a finite number > 0" in why, (bad, why)
    ok, why = _set(client, SP, "mu_static", "soap")            # wrong type
    assert not ok and "type" in why.lower()
    ok, why = _set(client, SP, "alerts.debounce_samples", 0)
    assert not ok and "debounce_samples must be >= 1" in why
    ok, why = _set(client, RM, "available_cof", 0.0)
    assert not ok and "available_cof must be a finite number > 0" in why
    # nothing was applied: the nodes still use their start-up floor
    assert client.values(SP, ["mu_static", "mu_dynamic"]) == {"mu_static": 1.05, "mu_dynamic": 0.75}
    assert client.values(RM, ["available_cof"]) == {"available_cof": 0.88}
    sp.wait_for("refused: SlipPredictorConfig: bad parameter: mu_static must be a finite number > 0")
    assert "set mu_static" not in sp.output


def test_valid_change_is_applied_logged_and_published(nodes, spawn, shoe_floor) -> None:
    sp, rm, client = nodes
    ok, why = _set(client, SP, "mu_static", 0.3)
    assert ok, why
    sp.wait_for("set mu_static 1.05 -> 0.3")
    sp.wait_for("/left/slip_predictor: parameter set (slip_predictor) uses floor custom "
                "(mu_s 0.3, mu_k 0.75)")
    assert _set(client, RM, "gate_n", 80.0)[0]
    rm.wait_for("set gate_n 50.0 -> 80.0")
    assert "parameter set (rcof_monitor) uses floor" not in rm.output          # not a floor parameter
    fn = {f.fqn: f for f in client.floor_nodes(10.0, expect=2)}
    assert fn[SP].values == {"mu_static": 0.3, "mu_dynamic": 0.75}
    assert fn[SP].kinds == ("slip_predictor",) and fn[RM].kinds == ("rcof_monitor",)


def test_floor_cli_sets_every_node(nodes, shoe_floor, spawn) -> None:
    sp, rm, _ = nodes
    cmd = spawn(*shoe_floor, "floor", "set", "soap", "--expect", "2", "--wait", "20")
    assert cmd.wait(60) == 0, cmd.output
    assert "setting floor soap (mu_s 0.1, mu_k 0.1) on 2 node(s)" in cmd.output
    assert any(ln.startswith(SP) and "mu_static=0.1 mu_dynamic=0.1" in ln and "floor soap" in ln
               for ln in cmd.lines), cmd.output
    assert any(ln.startswith(RM) and "available_cof=0.1" in ln and "floor soap" in ln
               for ln in cmd.lines), cmd.output
    rm.wait_for("/left/rcof_monitor: parameter set (rcof_monitor) uses floor soap (mu_s 0.1, mu_k 0.1)")
    sp.wait_for("/left/slip_predictor: parameter set (slip_predictor) uses floor soap (mu_s 0.1, mu_k 0.1)")
    bad = spawn(*shoe_floor, "floor", "set", "0.2,0.4")
    assert bad.wait(30) == 2 and "kinetic COF 0.4 > static COF 0.2" in bad.output
    get = spawn(*shoe_floor, "floor", "get", "--expect", "2", "--wait", "20")
    assert get.wait(60) == 0 and get.output.count("floor soap") == 2, get.output


def test_floor_cli_without_a_graph(shoe_floor, spawn) -> None:
    cmd = spawn(*shoe_floor, "floor", "get", "--wait", "0.5")
    assert cmd.wait(30) == 1
    assert "no running graph found" in cmd.output and "ROS_DOMAIN_ID" in cmd.output


def test_floor_conditions() -> None:
    assert parse_floor("soap") == FloorCondition("soap", 0.1, 0.1)
    assert parse_floor("dry").mu_kinetic == 0.75
    assert parse_floor("0.4,0.3") == FloorCondition("custom", 0.4, 0.3)
    assert parse_floor("1.05, 0.75").name == "dry"               # numbers of a named floor
    assert parse_floor("0.5").mu_kinetic == 0.5
    for bad, msg in (("ice", "not a known floor"), ("0.3,0.4", "kinetic COF 0.4 > static"),
                     ("0,0", "must be a finite number > 0"), ("nan,nan", "finite"),
                     ("1,2,3", "two numbers")):
        with pytest.raises(ValueError, match=msg):
            parse_floor(bad)
    assert floor_name(0.1, 0.1) == "soap" and floor_name(0.1, 0.09) == "custom"
    assert condition_of("rcof_monitor", {"available_cof": 1.05}).name == "dry"
    assert condition_of("rcof_monitor", {"available_cof": 0.88}) == FloorCondition("custom", 0.88, 0.88)
    fc = FloorCondition("custom", 0.1234567891, 0.1, "x")
    back = from_custom_data(fc.custom_data())
    assert back is not None and back.mu_static == fc.mu_static and back.name == "custom"
    assert from_custom_data({"trial": "t1"}) is None
    with pytest.raises(ValueError, match="floor_mu_kinetic"):
        from_custom_data({"floor_name": "soap", "floor_mu_static": "0.1"})
    with pytest.raises(ValueError, match="not numbers"):
        from_custom_data({"floor_name": "soap", "floor_mu_static": "x", "floor_mu_kinetic": "0.1"})
