"""Remap rules: read from a process's ROS arguments, handed on to a helper process
(shoe_floor_ros/ros/remaps.py), and the graph file's ``remaps`` (ros/launcher.py)."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from shoe_floor_ros.config import ConfigError
from shoe_floor_ros.ros.launcher import load_graph, node_command
from shoe_floor_ros.ros.remaps import helper_ros_args, remap_rules, rules_for_helper


def test_rules_are_read_from_every_ros_args_section_only() -> None:
    argv = ["prog", "-r", "not:=ros", "--ros-args", "-r", "a:=b", "--params-file", "f.yaml",
            "--remap", "c:=d", "--", "-r", "after:=end", "--ros-args", "-r", "e:=f", "-r"]
    assert remap_rules(argv) == ["a:=b", "c:=d", "e:=f"]
    assert remap_rules(["prog"]) == []


def test_helper_takes_the_nodes_rules_under_its_own_name() -> None:
    rules = ["slip/alerts:=/exo/slip", "alert_chain:friction/field:=/x/field",
             "other_node:pressure/field:=/y", "__node:=alert_chain", "__ns:=/left",
             "alert_chain:__node:=renamed", "rostopic://rcof/state:=/exo/rcof"]
    assert rules_for_helper(rules, "alert_chain", "alert_chain_models") == [
        "slip/alerts:=/exo/slip", "alert_chain_models:friction/field:=/x/field",
        "rostopic://rcof/state:=/exo/rcof"]


def test_helper_command_line() -> None:
    argv = ["alert_chain", "--ros-args", "-r", "__node:=alert_chain", "-r", "__ns:=/left",
            "-r", "slip/alerts:=/exo/slip", "--params-file", "p.yaml"]
    assert helper_ros_args(argv, "alert_chain", "alert_chain_models") == [
        "--ros-args", "-r", "slip/alerts:=/exo/slip"]
    assert helper_ros_args(argv[:6], "alert_chain", "alert_chain_models") == []


def _graph(tmp_path: Path, remaps: object, nodes: list[str] | None = None) -> Path:
    p = tmp_path / "g.yaml"
    p.write_text(yaml.safe_dump({"/shoe_floor_graph": {"ros__parameters": {
        "nodes": nodes or ["rcof_monitor:/left/rcof_monitor", "ft_driver:/left/ft_driver"],
        "remaps": remaps}}}))
    return p


def test_graph_remaps_reach_the_nodes_command_line(tmp_path: Path) -> None:
    spec = load_graph(_graph(tmp_path, ["/left/rcof_monitor rcof/state:=/exo/left/rcof",
                                        "/left/rcof_monitor\t rcof/alerts:=/exo/left/alerts"]))
    assert spec.remaps == {"/left/rcof_monitor": ("rcof/state:=/exo/left/rcof",
                                                  "rcof/alerts:=/exo/left/alerts")}
    node = next(n for n in spec.nodes if n.fqn == "/left/rcof_monitor")
    cmd = node_command(node, Path("p.yaml"), spec.remaps[node.fqn])
    i = cmd.index("--ros-args")
    assert cmd[i:].count("-r") == 4 and "rcof/state:=/exo/left/rcof" in cmd
    assert remap_rules(cmd)[2:] == list(spec.remaps[node.fqn])


@pytest.mark.parametrize(("remaps", "nodes", "needle"), [
    (["/left/rcof_monitor rcof/state"], None, "is not '<fqn> <from>:=<to>'"),
    (["/left/rcof_monitor"], None, "is not '<fqn> <from>:=<to>'"),
    (["/left/rcof_monitor a:=b c:=d"], None, "is not '<fqn> <from>:=<to>'"),
    (["/left/nope a:=b"], None, "names a node not in 'nodes'"),
    (["/left/rcof_monitor __ns:=/x"], None, "come from 'nodes'"),
    (["/left/rcof_monitor rcof_monitor:__node:=x"], None, "come from 'nodes'"),
    (["/left/rcof_monitor a:=b:=c"], None, "is not '<fqn> <from>:=<to>'"),
    (["/left/rcof_monitor a:=b\tc"], None, "is not '<fqn> <from>:=<to>'"),
    (["/left/rcof_monitor\ta:="], None, "is not '<fqn> <from>:=<to>'"),
    (["/left/rcof_monitor a:=b"], ["rcof_monitor:/left/rcof_monitor@g", "ft_driver:/left/ft_driver@g"],
     "shares process group 'g'"),
    ("a:=b", None, "must be a list"),
])
def test_bad_graph_remaps_are_one_clear_error(tmp_path: Path, remaps: object,
                                             nodes: list[str] | None, needle: str) -> None:
    with pytest.raises(ConfigError, match="remaps") as exc:
        load_graph(_graph(tmp_path, remaps, nodes))
    assert needle in str(exc.value)


def test_remaps_are_refused_in_a_single_process(tmp_path: Path) -> None:
    from shoe_floor_ros.ros.launcher import Supervisor, start_nodes

    spec = load_graph(_graph(tmp_path, ["/left/rcof_monitor rcof/state:=/exo/left/rcof"]))
    sup = Supervisor()
    with pytest.raises(ConfigError, match="needs a process per node"):
        start_nodes(sup, spec, spec.params_file, single_process=True)
    assert not sup.children


def test_one_word_topics_private_names_and_prefixes() -> None:
    rules = ["alerts:=/x", "alert_chain:status:=/y", "other:alerts:=/z", "~/alerts:=/exo/a",
             "slip/alerts:=~/mine", "alert_chain:__ns:=/n", ":=x", "nosep"]
    assert rules_for_helper(rules, "alert_chain", "alert_chain_models", "/left/alert_chain") == [
        "alerts:=/x", "alert_chain_models:status:=/y", "/left/alert_chain/alerts:=/exo/a",
        "slip/alerts:=/left/alert_chain/mine"]
    # without the node's full name a private name cannot be written out: not handed on
    assert rules_for_helper(["~/a:=/b", "c:=d"], "n", "n_models") == ["c:=d"]


@pytest.mark.parametrize(("executor", "worker", "expected"), [(1, 10, 1), (5, 1, 0), (1, 0, 0),
                                                              (0, 10, 0), (20, 10, 9)])
def test_helper_executor_stays_below_its_worker(executor: int, worker: int, expected: int) -> None:
    from shoe_floor_ros.ros.realtime import helper_executor_priority

    assert helper_executor_priority(executor, worker) == expected
