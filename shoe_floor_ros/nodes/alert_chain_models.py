"""alert_chain_models: the model process of one foot's fused alert chain (docs/latency.md).

Started by ``alert_chain`` when ``model_process`` is on, never from a graph file: it inherits one
end of a Unix socket (``--fd``) and reads from it first its :class:`ModelsInit`, then the reader's
model inputs in arrival order (:mod:`shoe_floor_ros.processors.model_link`). One thread runs them
through the same :class:`~shoe_floor_ros.processors.alert_chain.AlertChainCore` calls as the
inline chain (pressure, friction, the model's slip alerts) and publishes ``slip/alerts`` first,
then ``pressure/field`` and ``friction/field``; the reader keeps RCOF and the fused detector.
That thread runs under SCHED_FIFO ``model_rt_priority`` (below the reader's, so on a shared CPU
the reader always goes first) on ``model_cpus``. ``/diagnostics``: the pressure and slip
processors' health and the stages of this side (``link`` = datagram arrival -> input taken here,
``pressure_compute``, ``friction_compute``, ``arrival_to_alert``, ``arrival_to_field``). The
process ends when the reader's end of the socket closes (the alert chain stopped or died).
"""

from __future__ import annotations

import argparse
import functools
import gc
import socket
import sys
import threading
import time
from dataclasses import replace
from typing import Any

from rclpy.node import Node

from shoe_floor_ros.core.latency import StageStats
from shoe_floor_ros.processors.alert_chain import AlertChainCore, ChainOutput
from shoe_floor_ros.processors.base import Processor
from shoe_floor_ros.processors.model_link import READY, ModelInbox, ModelsInit, apply
from shoe_floor_ros.ros.diagnostics import WARN, Diagnostics, Status
from shoe_floor_ros.ros.msgtypes import message_class
from shoe_floor_ros.ros.qos import for_topic
from shoe_floor_ros.ros.realtime import set_thread_realtime
from shoe_floor_ros.ros.runner import spin_nodes
from shoe_floor_ros.topics import topic as contract_topic

GIL_SWITCH_S = 0.0005
#: link = datagram arrival (reader) -> the input taken here; the rest as the inline chain's
STAGES = ("link", "arrival_to_alert", "arrival_to_field")


class AlertChainModels(Node):
    def __init__(self, inbox: ModelInbox, init: ModelsInit, node_name: str, namespace: str) -> None:
        super().__init__(node_name, namespace=namespace)
        self.inbox = inbox
        self.init = init
        # the reader decimated already: every frame handed over is modelled
        self.core = AlertChainCore(replace(init.chain, model_rate_hz=0.0), init.foot, live=True)
        self.models: tuple[Processor, ...] = (self.core.pressure, self.core.slip)
        self.pubs = {t: self.create_publisher(message_class(contract_topic(t).msgtype), t, for_topic(t))
                     for proc in self.models for t in proc.outputs}
        self.stages = StageStats(STAGES)
        self.inputs = 0
        self.alerts = 0
        self._rx_ns = 0
        self.scheduling = "starting"
        self.diag = Diagnostics(self, init.diagnostics_period_s, hardware_id=f"shoe_{init.foot}")
        self.diag.add("alert chain models", self._diagnose)
        for proc in self.models:
            self.diag.add(proc.diag_name, functools.partial(self._diagnose_processor, proc))
        gc.collect()
        gc.freeze()
        sys.setswitchinterval(GIL_SWITCH_S)
        self._thread = threading.Thread(target=self._run, name="alert_chain_models", daemon=True)
        self._thread.start()

    # --- the model thread ----------------------------------------------------------------------
    def _run(self) -> None:
        self.scheduling = set_thread_realtime(self.init.rt_priority, self.init.rt_cpus, self.get_logger())
        try:
            self.inbox.sock.sendall(READY)
            while True:
                rx_ns, items = self.inbox.recv()
                self._rx_ns = rx_ns
                self.stages.add_ns("link", time.time_ns() - rx_ns)
                for item in items:
                    self.inputs += 1
                    out = apply(self.core, item, time.time_ns())
                    if out is not None:
                        self._emit(out)
        except (EOFError, OSError):
            pass
        finally:
            import rclpy

            rclpy.try_shutdown()     # the reader is gone: so is this process

    def _emit(self, out: ChainOutput) -> None:
        for topic, value, proc in out.alerts:
            now = self._publish(topic, value, proc)
            self.stages.add_ns("arrival_to_alert", now - self._rx_ns)
            self.alerts += 1
        for topic, value, proc in out.rest:
            now = self._publish(topic, value, proc)
            if topic == "friction/field":
                self.stages.add_ns("arrival_to_field", now - self._rx_ns)

    def _publish(self, topic: str, value: Any, proc: Processor) -> int:
        now = time.time_ns()
        self.pubs[topic].publish(proc.encode(topic, value, now))
        line = proc.describe(topic, value)
        if line:
            print(f"[alert_chain_models] {line}", flush=True)
        return now

    # --- diagnostics -----------------------------------------------------------------------------
    def _diagnose(self, st: Status) -> None:
        st.set("inputs", self.inputs)
        st.set("alerts", self.alerts)
        st.set("scheduling", self.scheduling)
        for stage_stats in (self.stages, self.core.stages):
            for k, v in stage_stats.summary().items():
                st.set(k, v)
        st.message = f"modelling; thread {self.scheduling}"

    def _diagnose_processor(self, proc: Processor, st: Status) -> None:
        h = proc.health()
        for k, v in h.values.items():
            st.set(k, v)
        if h.warning:
            st.worst(WARN, h.warning)

    def close(self) -> None:
        self.inbox.close()
        self._thread.join(2.0)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="alert_chain_models", description=__doc__)
    ap.add_argument("--fd", type=int, required=True, help="the inherited model-link socket")
    ap.add_argument("--name", required=True)
    ap.add_argument("--namespace", default="")
    args = ap.parse_args(argv)
    sock = socket.socket(fileno=args.fd)
    inbox = ModelInbox(sock)
    try:
        init = inbox.recv()
    except EOFError:
        return 1
    if not isinstance(init, ModelsInit):
        print(f"alert_chain_models: expected the start-up configuration, got {type(init).__name__}",
              file=sys.stderr)
        return 2
    return spin_nodes([lambda: AlertChainModels(inbox, init, args.name, args.namespace)], args=[])


if __name__ == "__main__":
    raise SystemExit(main())
