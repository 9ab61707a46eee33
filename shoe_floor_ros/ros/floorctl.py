"""``shoe-floor floor set|get``: the floor of every node of a running graph, through the standard
ROS 2 parameter services (``rcl_interfaces/srv/*Parameters``, what ``ros2 param`` calls).

Graph introspection: every node on the DDS graph whose parameter list holds a floor parameter set
(``core.friction.floors.FLOOR_PARAMETERS``: ``mu_static`` + ``mu_dynamic``, or
``available_cof``) is a floor node, whatever its name. ``set`` sends each node its parameters in
one ``SetParametersAtomically`` request (the node validates them; a refused change reports the
node's reason), then reads back what each node now uses.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import rclpy
from rcl_interfaces.msg import ParameterType
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.task import Future

from shoe_floor_ros.core.friction.floors import FLOOR_PARAMETERS, FloorCondition, condition_of

DISCOVERY_S = 3.0      # how long to look for the graph
CALL_TIMEOUT_S = 5.0


class FloorCtlError(RuntimeError):
    """No graph, a node that does not answer, or a refused change (the message says which)."""


@dataclass
class FloorNode:
    fqn: str
    kinds: tuple[str, ...]                 # FLOOR_PARAMETERS keys whose parameters it has
    values: dict[str, float]               # floor parameter -> value in use

    def conditions(self) -> list[FloorCondition]:
        return [condition_of(k, self.values, self.fqn) for k in self.kinds]


class FloorClient:
    """A private context and node that talks to the graph's parameter services."""

    def __init__(self) -> None:
        self.ctx = Context()
        rclpy.init(args=[], context=self.ctx)
        self.node = rclpy.create_node("shoe_floor_floorctl", context=self.ctx,
                                      enable_rosout=False, start_parameter_services=False)
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        self._clients: dict[str, AsyncParameterClient] = {}

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.ctx)

    def __enter__(self) -> FloorClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ graph
    def node_names(self) -> set[str]:
        """FQNs of the nodes discovered so far that offer parameter services (tools and probes
        without them have no floor)."""
        out = set()
        for name, ns in self.node.get_node_names_and_namespaces():
            fqn = f"{ns.rstrip('/')}/{name}"
            try:
                services = self.node.get_service_names_and_types_by_node(name, ns)
            except Exception:  # noqa: BLE001 - the node left the graph meanwhile
                continue
            if any(s == f"{fqn}/list_parameters" for s, _ in services):
                out.add(fqn)
        return out

    def _client(self, fqn: str) -> AsyncParameterClient:
        if fqn not in self._clients:
            self._clients[fqn] = AsyncParameterClient(self.node, fqn)
        return self._clients[fqn]

    def call(self, fqn: str, make: Any) -> Any:
        cl = self._client(fqn)
        if not cl.wait_for_services(CALL_TIMEOUT_S):
            raise FloorCtlError(f"{fqn}: its parameter services do not answer")
        fut: Future = make(cl)
        self.executor.spin_until_future_complete(fut, timeout_sec=CALL_TIMEOUT_S)
        if not fut.done() or fut.result() is None:
            raise FloorCtlError(f"{fqn}: no reply from its parameter services in {CALL_TIMEOUT_S} s")
        return fut.result()

    def floor_nodes(self, wait_s: float = DISCOVERY_S, only: list[str] | None = None,
                    expect: int | None = None) -> list[FloorNode]:
        """Every floor node discovered within ``wait_s`` (DDS discovery has no end: the whole
        window is used unless ``expect`` nodes, or every node of ``only``, are found first)."""
        wanted = {p for ps in FLOOR_PARAMETERS.values() for p in ps}
        found: dict[str, FloorNode] = {}
        asked: set[str] = set()
        deadline = time.monotonic() + wait_s
        while True:
            for fqn in sorted(self.node_names() - asked):
                if only and fqn not in only:
                    continue
                asked.add(fqn)
                names = set(self.call(fqn, lambda c: c.list_parameters()).result.names)
                kinds = tuple(k for k, ps in FLOOR_PARAMETERS.items() if set(ps) <= names)
                if kinds:
                    found[fqn] = FloorNode(fqn, kinds, self.values(fqn, sorted(names & wanted)))
            if (expect is not None and len(found) >= expect) or (only and set(only) <= asked):
                break
            if time.monotonic() >= deadline:
                break
            time.sleep(0.05)
        return [found[k] for k in sorted(found)]

    def values(self, fqn: str, names: list[str]) -> dict[str, float]:
        res = self.call(fqn, lambda c: c.get_parameters(names))
        return {n: float(v.double_value) for n, v in zip(names, res.values)
                if v.type == ParameterType.PARAMETER_DOUBLE}

    # ------------------------------------------------------------------ set
    def set_floor(self, fn: FloorNode, fc: FloorCondition) -> FloorNode:
        """Give ``fn`` the parameters of ``fc`` (one atomic request); FloorCtlError when refused."""
        want: dict[str, float] = {}
        for kind in fn.kinds:
            for p, attr in FLOOR_PARAMETERS[kind].items():
                want[p] = float(getattr(fc, attr))
        params = [Parameter(p, Parameter.Type.DOUBLE, v) for p, v in want.items()]
        res = self.call(fn.fqn, lambda c: c.set_parameters_atomically(params)).result
        if not res.successful:
            raise FloorCtlError(f"{fn.fqn} refused {', '.join(f'{k}={v:g}' for k, v in want.items())}: "
                                f"{res.reason}")
        return FloorNode(fn.fqn, fn.kinds, self.values(fn.fqn, list(want)))


def no_graph_message(wait_s: float) -> str:
    import os

    dom = os.environ.get("ROS_DOMAIN_ID", "0")
    params = " or ".join("/".join(ps) for ps in FLOOR_PARAMETERS.values())
    return (f"no running graph found: no node with floor parameters ({params}) on ROS_DOMAIN_ID "
            f"{dom} within {wait_s:g} s (start one with 'shoe-floor graph --config config/graph.yaml')")
