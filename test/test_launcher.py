"""The graph launcher: real processes, clean stop with no orphan, a dying node stops the graph."""

from __future__ import annotations

import os
import re
import signal
from pathlib import Path

import pytest

from shoe_floor_ros.config import ConfigError
from shoe_floor_ros.ros.launcher import load_graph

GRAPH = """
/shoe_floor_graph:
  ros__parameters:
    nodes: ["alert_listener:/left/listener_a", "alert_listener:/listener_b"]
/**:
  ros__parameters:
    feet: ["left"]
"""


def _pids(proc) -> list[int]:
    return [int(m) for ln in proc.lines for m in re.findall(r"\(pid (\d+)\)", ln)]


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie still answers kill(0); read its state
    try:
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except FileNotFoundError:
        return False


def test_graph_starts_nodes_and_sigint_leaves_no_orphan(tmp_path, spawn, shoe_floor) -> None:
    cfg = tmp_path / "graph.yaml"
    cfg.write_text(GRAPH)
    g = spawn(*shoe_floor, "graph", "--config", str(cfg))
    g.wait_for("(pid", count=2)
    pids = _pids(g)
    # both nodes are up on the DDS graph: a recorder discovers their subscriptions
    probe = spawn(*shoe_floor, "replay", str(_alert_bag(tmp_path)), "--wait-subscribers", "2",
                  "--wait-timeout", "30")
    assert probe.wait() == 0, probe.output
    g.p.send_signal(signal.SIGINT)
    assert g.wait() == 0, g.output
    assert not [p for p in pids if _alive(p)], "orphan node processes after Ctrl-C"


def test_single_process_mode(tmp_path, spawn, shoe_floor) -> None:
    cfg = tmp_path / "graph.yaml"
    cfg.write_text(GRAPH)
    g = spawn(*shoe_floor, "graph", "--config", str(cfg), "--single-process")
    probe = spawn(*shoe_floor, "replay", str(_alert_bag(tmp_path)), "--wait-subscribers", "2",
                  "--wait-timeout", "30")
    assert probe.wait() == 0, probe.output
    g.p.send_signal(signal.SIGINT)
    assert g.wait() == 0, g.output


def test_dying_node_stops_graph_with_clear_message(tmp_path, spawn, shoe_floor) -> None:
    cfg = tmp_path / "graph.yaml"
    cfg.write_text(GRAPH.replace('feet: ["left"]', "feet: 7"))  # wrong type: the nodes exit
    g = spawn(*shoe_floor, "graph", "--config", str(cfg))
    rc = g.wait()
    assert rc != 0
    assert "exited with code" in g.output and "stopping the graph" in g.output
    assert "parameter 'feet'" in g.output


@pytest.mark.parametrize("text, needle", [
    ("nodes: [1", "not valid YAML"),
    ("/x:\n  foo: 1\n", "has no 'ros__parameters'"),
    ("/x:\n  ros__parameters: {}\n", "no '/shoe_floor_graph' entry"),
    ("/shoe_floor_graph:\n  ros__parameters:\n    nodes: ['no_such_node:/a']\n", "unknown node type"),
    ("/shoe_floor_graph:\n  ros__parameters:\n    nodes: ['alert_listener']\n", "is not '<type>"),
    ("/shoe_floor_graph:\n  ros__parameters:\n    nodes: ['alert_listener:/a']\n"
     "    background_nodes: ['/b']\n", "background_nodes names nodes not in 'nodes': ['/b']"),
    ("/shoe_floor_graph:\n  ros__parameters:\n    nodes: ['alert_listener:/a']\n"
     "    background_nodes: ['/a']\n    background_nice: 40\n", "background_nice must be an integer 1..19"),
    ("/shoe_floor_graph:\n  ros__parameters:\n    nodes: ['alert_listener:/a']\n"
     "    background_cpus: [-1]\n", "background_cpus must be a list of CPU numbers >= 0"),
])
def test_bad_graph_config_gives_one_clear_error(tmp_path, text, needle) -> None:
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(text)
    with pytest.raises(ConfigError, match=re.escape(needle)):
        load_graph(cfg)


def test_bad_config_cli_exit_code(tmp_path, spawn, shoe_floor) -> None:
    cfg = tmp_path / "bad.yaml"
    cfg.write_text("nodes: [1")
    p = spawn(*shoe_floor, "graph", "--config", str(cfg))
    assert p.wait() == 2
    assert "config error" in p.output and str(cfg) in p.output
    assert "Traceback" not in p.output


def _alert_bag(tmp_path: Path) -> Path:
    from shoe_floor_ros.bag.typestore import typestore
    from shoe_floor_ros.bag.writer import BagWriter

    path = tmp_path / "one_alert"
    if path.exists():
        return path
    ts = typestore()
    alert = ts.types["shoe_floor_msgs/msg/SlipAlert"](
        header=ts.types["std_msgs/msg/Header"](
            stamp=ts.types["builtin_interfaces/msg/Time"](sec=1, nanosec=0), frame_id="shoe_left"),
        trigger_stamp=ts.types["builtin_interfaces/msg/Time"](sec=1, nanosec=0),
        decision_stamp=ts.types["builtin_interfaces/msg/Time"](sec=1, nanosec=0), type=2,
        foot="left", source=1, evidence_mask=1, rcof=0.2, rcof_valid=True, available_cof=0.1,
        slip_fraction=1.0, confidence=1.0, sequence=0)
    with BagWriter(path) as w:
        w.write("/left/slip/alerts", "shoe_floor_msgs/msg/SlipAlert", 1, alert)
    return path


def test_group_runs_its_nodes_in_one_process(tmp_path, spawn, shoe_floor) -> None:
    cfg = tmp_path / "graph.yaml"
    cfg.write_text(GRAPH.replace('"alert_listener:/left/listener_a", "alert_listener:/listener_b"',
                                 '"alert_listener:/left/listener_a@g", "alert_listener:/listener_b@g"'))
    g = spawn(*shoe_floor, "graph", "--config", str(cfg))
    g.wait_for("started group g")
    probe = spawn(*shoe_floor, "replay", str(_alert_bag(tmp_path)), "--wait-subscribers", "2",
                  "--wait-timeout", "30")
    assert probe.wait() == 0, probe.output          # both nodes of the group are on the graph
    assert len(_pids(g)) == 1                        # ... from one process
    g.p.send_signal(signal.SIGINT)
    assert g.wait() == 0, g.output


def test_background_nodes_run_niced_and_the_others_not(tmp_path, spawn, shoe_floor) -> None:
    cfg = tmp_path / "graph.yaml"
    cfg.write_text(GRAPH.replace("    nodes:", '    background_nodes: ["/listener_b"]\n'
                                 "    background_nice: 7\n    background_cpus: [0]\n    nodes:"))
    g = spawn(*shoe_floor, "graph", "--config", str(cfg))
    g.wait_for("(pid", count=2)
    started = {m.group(1): int(m.group(2)) for ln in g.lines
               for m in [re.search(r"started node (\S+) .*\(pid (\d+)", ln)] if m}
    base = os.getpriority(os.PRIO_PROCESS, 0)
    assert os.getpriority(os.PRIO_PROCESS, started["/listener_b"]) == min(base + 7, 19)
    assert os.getpriority(os.PRIO_PROCESS, started["/left/listener_a"]) == base
    assert "nice +7" in g.output
    # background_cpus: the niced node pinned to CPU 0, the other one free
    assert os.sched_getaffinity(started["/listener_b"]) == {0}
    assert os.sched_getaffinity(started["/left/listener_a"]) == os.sched_getaffinity(0)
    g.p.send_signal(signal.SIGINT)
    assert g.wait() == 0, g.output
