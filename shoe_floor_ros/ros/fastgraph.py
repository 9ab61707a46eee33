"""The fused graph's parameters: one ``alert_chain`` per foot, its ``ft.*``, ``psecr.*``,
``chain.pressure.*``, ``chain.slip.*`` and ``chain.rcof.*`` groups taken from the separate nodes'
entries of ``config/graph.yaml``, so the two graphs cannot drift apart. ``tools/gen_graph_fast.py``
writes ``config/graph_fast.yaml`` from it (a test checks the file is current); ``LiveGraph(fused=
True)`` builds the same entry on the fly.
"""

from __future__ import annotations

import copy
from typing import Any

from shoe_floor_ros.config import matches

# group of the alert_chain entry -> the separate node whose parameters it takes
SOURCES = (("ft", "ft_driver"), ("psecr", "psecr_reader"), ("chain.pressure", "pressure_estimator"),
           ("chain.slip", "slip_predictor"), ("chain.rcof", "rcof_monitor"))
MODEL_RATE_HZ = 100.0     # pressure + friction at most at 100 Hz (1 kHz F/T: RCOF at every sample)
RT_PRIORITY = 20          # above the drivers' 10
RT_CPUS = [1]             # the chain's core; the camera pipeline is pinned off it (CPU 0)
# the models in a process of their own: off at 100 Hz (inline measured the lower alert p50), on
# for a 1 kHz F/T stream (docs/latency.md, docs/benchmarks.md; ``shoe-floor bench latency``)
MODEL_PROCESS = False
MODEL_RT_PRIORITY = 10    # below the reader's RT_PRIORITY
# the model process off the reader's core: there its SCHED_FIFO thread would preempt the node's
# executor thread (SCHED_FIFO 1) while that holds the GIL the reader waits for
MODEL_CPUS = [0]


def _merge(into: dict[str, Any], new: dict[str, Any]) -> None:
    for k, v in new.items():
        if isinstance(v, dict) and isinstance(into.get(k), dict):
            _merge(into[k], v)
        else:
            into[k] = copy.deepcopy(v)


def node_entry(raw: dict[str, Any], fqn: str) -> dict[str, Any]:
    """The nested ``ros__parameters`` node ``fqn`` gets from the raw params-file dict: matching
    wildcard entries (``/*/slip_predictor``) first, its exact entry last (the rcl precedence)."""
    out: dict[str, Any] = {}
    exact = raw.get(fqn, {}).get("ros__parameters", {})
    for pattern, body in raw.items():
        if pattern != fqn and matches(pattern, fqn):
            _merge(out, (body or {}).get("ros__parameters", {}) or {})
    _merge(out, exact or {})
    return out


def fused_entry(raw: dict[str, Any], foot: str, rt_cpus: list[int] | None = None) -> dict[str, Any]:
    """``ros__parameters`` of ``/<foot>/alert_chain`` from the raw (nested) params-file dict."""
    out: dict[str, Any] = {"foot": foot}
    for group, node in SOURCES:
        values = node_entry(raw, f"/{foot}/{node}")
        values.pop("reader_rt_priority", None)     # the chain's own rt_priority applies
        target = out
        for part in group.split(".")[:-1]:
            target = target.setdefault(part, {})
        target[group.split(".")[-1]] = values
    out["chain"]["model_rate_hz"] = MODEL_RATE_HZ
    out["rt_priority"] = RT_PRIORITY
    out["rt_cpus"] = list(RT_CPUS if rt_cpus is None else rt_cpus)
    out["model_process"] = MODEL_PROCESS
    out["model_rt_priority"] = MODEL_RT_PRIORITY
    out["model_cpus"] = list(MODEL_CPUS)
    return out


def fused_graph(raw: dict[str, Any], feet: tuple[str, ...] = ("left", "right")) -> dict[str, Any]:
    """The whole fused graph: ``alert_listener`` + one ``alert_chain`` per foot."""
    graph: dict[str, Any] = {"/shoe_floor_graph": {"ros__parameters": {
        "nodes": ["alert_listener:/alert_listener", *(f"alert_chain:/{f}/alert_chain" for f in feet)],
        "devices": [], "background_cpus": [0]}}}
    graph["/alert_listener"] = copy.deepcopy(raw.get("/alert_listener", {"ros__parameters": {}}))
    for f in feet:
        graph[f"/{f}/alert_chain"] = {"ros__parameters": fused_entry(raw, f)}
    return graph
