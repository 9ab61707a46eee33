"""The one offline adapter of every model processor (:mod:`shoe_floor_ros.processors`).

:class:`ProcessorStage` subscribes to the processor's inputs resolved for its foot. A bag
message is decoded by the processor (malformed: counted and dropped, the live policy); a value
an earlier processor stage handed on is used as it is. Each core output is emitted as an
:class:`~shoe_floor_ros.offline.pipeline.Envelope` carrying the hand-over value (for topics a
processor consumes) and the message, built only if a later stage reads it; an output no later
stage consumes is only recorded (no hand-over value, no envelope). Model stages subclass it to
keep per-sample rows (``record``) and write their CSV files (``finish``).

``floor_changes`` (``offline.floor.changes_for``): recorded floor changes, each applied before
the first message logged at or after its stamp, as the live node took the parameter change.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from shoe_floor_ros.core.friction.floors import FloorCondition
from shoe_floor_ros.offline.floor import apply_floor
from shoe_floor_ros.offline.pipeline import Envelope, Pipeline, Stage
from shoe_floor_ros.processors.base import Processor
from shoe_floor_ros.topics import strip_foot


class ProcessorStage(Stage):
    def __init__(self, proc: Processor, name: str | None = None,
                 floor_changes: list[tuple[int, FloorCondition]] | None = None) -> None:
        super().__init__()
        self.proc = proc
        self.foot = proc.foot
        self.name = name or f"{proc.diag_name}_{proc.foot}"
        self._rel = {proc.resolve(t): t for t in proc.inputs}
        self._out = {t: proc.resolve(t) for t in proc.outputs}
        self.inputs = tuple(self._rel)
        self.outputs = tuple(self._out.values())
        self._floors = sorted(floor_changes or [], key=lambda c: c[0])
        #: output topic -> a later stage consumes it (filled on first emit)
        self._consumed: dict[str, bool] = {}
        #: the floor changes applied: (stamp, condition)
        self.floors_applied: list[tuple[int, FloorCondition]] = []

    def _floor_due(self, log_ns: int) -> None:
        while self._floors and self._floors[0][0] <= log_ns:
            ns, fc = self._floors.pop(0)
            changed = apply_floor(self.proc.cfg, self.proc.node_name, fc)
            if changed:
                self.proc.reconfigure(changed)
                self.floors_applied.append((ns, fc))

    def on_message(self, env: Envelope) -> None:
        if self._floors and self._floors[0][0] <= env.log_time_ns:
            self._floor_due(env.log_time_ns)
        topic = self._rel.get(env.topic) or strip_foot(env.topic)[1]
        value = env.value if env.value is not None else self.proc.decode(topic, env.payload)
        if value is not None:
            self.consume(topic, value, env.log_time_ns)

    def consume(self, topic: str, value: Any, log_ns: int) -> None:
        """One decoded input: step the processor, record and emit its outputs."""
        self._emit_all(log_ns, self.proc.step(topic, value, None))

    def _emit_all(self, log_ns: int, outs: list[tuple[str, Any]]) -> None:
        for t, out in outs:
            self.record(t, out)
            self._emit_one(t, out, log_ns)

    def bind(self, bus: Pipeline) -> None:
        super().bind(bus)
        self._consumed = {}

    def _has_consumer(self, name: str) -> bool:
        """A later stage consumes ``name`` (else its outputs are not built nor dispatched)."""
        c = self._consumed.get(name)
        if c is None:
            assert self._bus is not None, "stage not bound to a pipeline"
            me = next(i for i, st in enumerate(self._bus.stages) if st is self)
            c = self._consumed[name] = any(i > me for i in self._bus.routes.get(name, ()))
        return c

    def _emit_one(self, topic: str, out: Any, log_ns: int) -> None:
        assert self._bus is not None, "stage not bound to a pipeline"
        if not self._has_consumer(self._out[topic]):
            return
        handoff = self.proc.handoff(topic, out)
        value = None if handoff is NotImplemented else handoff
        self._bus.dispatch(Envelope(self._out[topic], log_ns, value=value,
                                    encode=lambda: self.proc.encode(topic, out, None)), after=self)

    def flush(self, log_ns: int) -> None:
        """Emit what the processor still holds at the end of the record."""
        self._emit_all(log_ns, self.proc.flush())

    def record(self, topic: str, out: Any) -> None:
        """Hook: keep what the files and the report need from one output."""

    def finish(self, out_dir: Path | None) -> dict[str, Any]:
        return self.proc.summary()
