"""The default graph's params files use per-foot wildcards (``/*/slip_predictor``: each
parameter written once); the offline loader (:func:`shoe_floor_ros.config.node_params`) must give
every node exactly the parameters rcl gives the live node from the same file."""

from __future__ import annotations

from pathlib import Path

import pytest
import rclpy
from rclpy.context import Context
from rclpy.node import Node

from shoe_floor_ros.config import load_params_file, node_params
from shoe_floor_ros.resources import config_file
from shoe_floor_ros.ros.launcher import load_graph

FILES = ("graph.yaml", "graph_camera.yaml")
BUILTIN = {"use_sim_time", "start_type_description_service"}   # every rclpy node declares them


def _plain(v: object) -> object:
    return list(v) if isinstance(v, (list, tuple)) or hasattr(v, "tolist") else v


def _live(path: Path, fqn: str) -> dict[str, object]:
    """The parameter overrides rcl hands node ``fqn`` from ``path`` (no DDS traffic needed)."""
    ns, name = fqn.rsplit("/", 1)
    ctx = Context()
    rclpy.init(args=["--ros-args", "--params-file", str(path)], context=ctx)
    try:
        node = Node(name, namespace=ns or "/", context=ctx,
                    automatically_declare_parameters_from_overrides=True)
        try:
            return {k: _plain(p.value) for k, p in node.get_parameters_by_prefix("").items()
                    if k not in BUILTIN}
        finally:
            node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)


@pytest.mark.parametrize("fname", FILES)
def test_wildcard_params_same_live_and_offline(fname: str) -> None:
    path = config_file(fname)
    params = load_params_file(path)
    fqns = [s.fqn for s in load_graph(path).nodes]
    fqns += [f for f in params if "*" not in f and f not in fqns and f != "/shoe_floor_graph"]
    assert any("*" in p for p in params), f"{fname}: no wildcard entry"
    for fqn in fqns:
        offline = {k: _plain(v) for k, v in node_params(params, fqn).items()}
        assert _live(path, fqn) == offline, fqn


def test_exact_entry_overrides_wildcard(tmp_path: Path) -> None:
    """A per-foot entry after a ``/*/node`` one wins, live and offline alike."""
    p = tmp_path / "p.yaml"
    p.write_text("/*/n:\n  ros__parameters:\n    a: 1\n    b: 2\n"
                 "/left/n:\n  ros__parameters:\n    b: 3\n")
    params = load_params_file(p)
    for fqn, want in (("/left/n", {"a": 1, "b": 3}), ("/right/n", {"a": 1, "b": 2})):
        assert node_params(params, fqn) == want
        assert _live(p, fqn) == want


def test_each_parameter_written_once() -> None:
    """No parameter of a node type has the same value in two entries of the default graph (the
    per-foot copies it had are one ``/*/<node>`` entry; per-foot entries hold only differences)."""
    params = load_params_file(config_file("graph.yaml"))
    by_type: dict[str, dict[tuple[str, str], str]] = {}
    for pattern, values in params.items():
        seen = by_type.setdefault(pattern.rsplit("/", 1)[-1], {})
        for k, v in values.items():
            key = (k, repr(v))
            assert key not in seen, f"{k} = {v!r} written twice: {seen.get(key)} and {pattern}"
            seen[key] = pattern
