"""alert_chain_models: the model process of one foot's fused alert chain (docs/latency.md).

Started by ``alert_chain`` when ``model_process`` is on, never from a graph file: it inherits one
end of a Unix socket (``--fd``) and reads from it first its :class:`ModelsInit`, then the reader's
model inputs in arrival order (:mod:`shoe_floor_ros.processors.model_link`). One thread runs them
through the same :class:`~shoe_floor_ros.processors.alert_chain.AlertChainCore` calls as the
inline chain (pressure, friction, the model's slip alerts) and publishes ``slip/alerts`` first,
then ``pressure/field`` and ``friction/field``; the reader keeps RCOF and the fused detector.
That thread runs under SCHED_FIFO ``model_rt_priority`` (below the reader's, so on a shared CPU
the reader always goes first) on ``model_cpus``, the process's executor thread (/diagnostics)
under the node's ``executor_rt_priority`` (kept below the model thread's) on the same CPUs.
``/diagnostics``: the pressure and slip processors' health and the stages of this side (``link``
= datagram arrival -> input taken here, ``pressure_compute``, ``friction_compute``,
``alert_publish``, ``arrival_to_alert``, ``arrival_to_field``). Its ``--ros-args`` are the
node's topic remaps (:mod:`shoe_floor_ros.ros.remaps`), so its topics land where the node's do.
The process starts at normal scheduling on every CPU, whatever the thread that started it ran
under. It ends when the reader's end of the socket closes (the alert chain stopped or died),
with exit code 1 if its thread failed (the error in its log).
"""

from __future__ import annotations

import argparse
import functools
import gc
import socket
import sys
import threading
import time
import traceback
from typing import Any

from rclpy.node import Node
from rclpy.utilities import remove_ros_args

from shoe_floor_ros.core.latency import StageStats
from shoe_floor_ros.processors.alert_chain import ChainOutput
from shoe_floor_ros.processors.base import Processor
from shoe_floor_ros.processors.model_link import (
    DATAGRAM_KINDS,
    READY,
    ModelInbox,
    ModelSide,
    ModelsInit,
)
from shoe_floor_ros.ros.diagnostics import Diagnostics, Status, report_health
from shoe_floor_ros.ros.msgtypes import message_class
from shoe_floor_ros.ros.publish import publish_output
from shoe_floor_ros.ros.qos import for_topic
from shoe_floor_ros.ros.realtime import set_normal_scheduling, set_thread_realtime
from shoe_floor_ros.ros.runner import spin_nodes
from shoe_floor_ros.topics import topic as contract_topic

GIL_SWITCH_S = 0.0005
#: link = datagram arrival (reader) -> the input taken here; the rest as the inline chain's
STAGES = ("link", "alert_publish", "arrival_to_alert", "arrival_to_field")


class AlertChainModels(Node):
    """The model half of one foot's alert chain, fed by ``inbox`` (see the module docstring)."""

    def __init__(self, inbox: ModelInbox, init: ModelsInit, node_name: str, namespace: str) -> None:
        super().__init__(node_name, namespace=namespace)
        self.inbox = inbox
        self.init = init
        self.side = ModelSide(init)
        self.core = self.side.core
        self.processors: tuple[Processor, ...] = (self.core.pressure, self.core.slip)
        self.pubs = {t: self.create_publisher(message_class(contract_topic(t).msgtype), t, for_topic(t))
                     for proc in self.processors for t in proc.outputs}
        self.stages = StageStats(STAGES)
        self.inputs = 0
        self.alerts = 0
        #: 0, or 1 once the model thread failed (the process's exit code)
        self.exit_code = 0
        self._rx_ns = 0
        self.scheduling = "starting"
        self.diag = Diagnostics(self, init.diagnostics_period_s, hardware_id=f"shoe_{init.foot}")
        self.diag.add("alert chain models", self._diagnose)
        for proc in self.processors:
            self.diag.add(proc.diag_name, functools.partial(self._diagnose_processor, proc))
        gc.collect()
        gc.freeze()
        sys.setswitchinterval(GIL_SWITCH_S)
        # this (the executor's) thread below the model thread it starts, as in the alert chain:
        # holding the GIL it then is not preempted by other processes while the model waits
        self.executor_scheduling = set_thread_realtime(init.executor_rt_priority, init.rt_cpus,
                                                       self.get_logger())
        self._thread = threading.Thread(target=self._run, name="alert_chain_models", daemon=True)
        self._thread.start()

    # --- the model thread ----------------------------------------------------------------------
    def _run(self) -> None:
        import rclpy

        try:
            self.scheduling = set_thread_realtime(self.init.rt_priority, self.init.rt_cpus,
                                                  self.get_logger())
            self.inbox.sock.sendall(READY)
            while True:
                try:
                    rx_ns, items = self.inbox.recv()
                except (EOFError, OSError):
                    return                 # the reader's end closed
                except ValueError:
                    if self.inbox.closing:
                        return             # closed under the read (this node is closing)
                    raise
                self._rx_ns = rx_ns
                if items and all(it[0] in DATAGRAM_KINDS for it in items):
                    self.stages.add_ns("link", time.time_ns() - rx_ns)
                for item in items:
                    self.inputs += 1
                    out = self.side.apply(item, time.time_ns())
                    if out is not None:
                        self._emit(out)
        except Exception:  # noqa: BLE001 - reported, and the process exits non-zero
            print(f"[alert_chain_models] model thread failed:\n{traceback.format_exc()}",
                  file=sys.stderr, flush=True)
            self.exit_code = 1
        finally:
            rclpy.try_shutdown()     # the reader is gone (or this thread failed): so is this process

    def _emit(self, out: ChainOutput) -> None:
        for topic, value, proc in out.alerts:
            t0 = time.perf_counter_ns()
            self._publish(topic, value, proc)
            self.stages.add_ns("alert_publish", time.perf_counter_ns() - t0)
            self.stages.add_ns("arrival_to_alert", time.time_ns() - self._rx_ns)
            self.alerts += 1
        for topic, value, proc in out.rest:
            self._publish(topic, value, proc)
            if topic == "friction/field":
                self.stages.add_ns("arrival_to_field", time.time_ns() - self._rx_ns)

    def _publish(self, topic: str, value: Any, proc: Processor) -> None:
        publish_output(self.pubs[topic], proc, topic, value, "alert_chain_models")

    # --- diagnostics -----------------------------------------------------------------------------
    def _diagnose(self, st: Status) -> None:
        st.set("inputs", self.inputs)
        st.set("alerts", self.alerts)
        st.set("scheduling", self.scheduling)
        st.set("executor_scheduling", self.executor_scheduling)
        for stage_stats in (self.stages, self.core.stages):
            for k, v in stage_stats.summary().items():
                st.set(k, v)
        st.message = f"modelling; thread {self.scheduling}"

    def _diagnose_processor(self, proc: Processor, st: Status) -> None:
        report_health(st, proc.health())

    def close(self) -> None:
        self.inbox.shutdown()          # wakes the model thread's read
        self._thread.join(2.0)
        self.inbox.close()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="alert_chain_models", description=__doc__)
    ap.add_argument("--fd", type=int, required=True, help="the inherited model-link socket")
    ap.add_argument("--name", required=True)
    ap.add_argument("--namespace", default="")
    argv = sys.argv[1:] if argv is None else argv
    args = ap.parse_args(remove_ros_args(["alert_chain_models", *argv])[1:])
    set_normal_scheduling()     # not what the thread that started it ran under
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
    nodes: list[AlertChainModels] = []

    def make() -> AlertChainModels:
        nodes.append(AlertChainModels(inbox, init, args.name, args.namespace))
        return nodes[0]

    # the starting node's topic remaps (its --ros-args, ros/remaps.py), nothing else of its own
    code = spin_nodes([make], args=["alert_chain_models", *argv])
    return code or max((n.exit_code for n in nodes), default=0)


if __name__ == "__main__":
    raise SystemExit(main())
