"""A processor: one model's message-level logic, with no transport (no rclpy, no bag reader).

Every model of the graph (pressure, slip, RCOF, vision) is one :class:`Processor`. The live node
(:mod:`shoe_floor_ros.ros.processor_node`) and the offline stage
(:mod:`shoe_floor_ros.offline.processor_stage`) are thin adapters over it, so pairing, latching,
the foot, the decode policy and the counters exist once and live equals offline by construction.

A processor works in three steps, which the adapters compose:

- :meth:`Processor.decode`: an input message (rclpy or rosbags, attribute access only) -> the
  topic's core value (:mod:`shoe_floor_ros.processors.values`). Bad content raises one of
  :data:`DECODE_ERRORS`; the message is then counted in :attr:`Processor.malformed` and dropped.
- :meth:`Processor.step`: a core value -> ``[(relative output topic, core output), ...]``.
- :meth:`Processor.encode`: a core output -> its message (rclpy classes live, rosbags offline).

:meth:`Processor.feed` is the three in a row (``feed(topic, msg, now_ns) -> [(topic, msg)]``).
Offline, stages hand :meth:`Processor.handoff` values to each other instead of messages.
Topic names are the relative names of :mod:`shoe_floor_ros.topics` (global ones start with ``/``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar

from shoe_floor_ros.topics import topic as contract_topic

#: what decoding a message of the right type but with bad content raises (msgconv helpers):
#: the one policy of every live node and offline stage (counted and dropped, never a crash)
DECODE_ERRORS: tuple[type[Exception], ...] = (AttributeError, TypeError, ValueError, IndexError,
                                              KeyError)

Output = tuple[str, Any]
Decoder = Callable[[Any], Any]


def resolve_foot(configured: str, namespace: str, default: str = "left") -> str:
    """The foot of a per-foot node: the configured one, else the namespace's last token
    (``/left`` -> ``left``), else ``default``."""
    ns_foot = namespace.strip("/").split("/")[-1]
    return str(configured or ns_foot or default)


@dataclass
class Malformed:
    """Tally of dropped input messages (``/diagnostics`` and offline summaries report it)."""

    count: int = 0
    last_error: str = ""
    first_errors: list[str] = field(default_factory=list)
    keep_first: int = 5

    def drop(self, topic: str, exc: Exception) -> None:
        self.count += 1
        self.last_error = f"{topic}: {exc}"
        if len(self.first_errors) < self.keep_first:
            self.first_errors.append(self.last_error)


@dataclass
class Health:
    """What a processor reports on ``/diagnostics``: key/values and, if degraded, a warning."""

    values: dict[str, object] = field(default_factory=dict)
    warning: str = ""


class Processor:
    """Base class. Subclasses set ``node_name``, fill ``decoders`` (relative input topic ->
    decoder) and ``outputs``, and implement :meth:`step` and :meth:`encode`."""

    node_name: ClassVar[str] = "processor"
    diag_name: ClassVar[str] = "processor"
    config_class: ClassVar[type]

    def __init__(self, cfg: Any, foot: str, live: bool = True) -> None:
        self.cfg = cfg
        self.foot = foot
        self.live = live
        self.decoders: dict[str, Decoder] = {}
        self.outputs: tuple[str, ...] = ()
        #: per input topic, a subscription queue depth other than the contract QoS's
        self.queue_depth: dict[str, int] = {}
        #: input topics a live node takes serialized (``raw=True``: the decoder gets the CDR
        #: bytes, no rclpy message is built), for large messages (camera frames)
        self.raw_inputs: frozenset[str] = frozenset()
        #: per input topic, the longest a live message may have waited in the subscription
        #: queue (take time - DDS receive time, one clock, whatever its stamps) before it is
        #: skipped as stale (:meth:`skip_stale`, ``stale``) instead of decoded
        self.max_queue_wait_s: dict[str, float] = {}
        self.stale = 0
        self.malformed = Malformed()
        #: where the processor's occasional log lines go (the live node prints them)
        self.log: Callable[[str], None] = _ignore

    # ------------------------------------------------------------------ contract
    @property
    def inputs(self) -> tuple[str, ...]:
        return tuple(self.decoders)

    def resolve(self, name: str) -> str:
        """Absolute name of one of this processor's topics (global names unchanged)."""
        return contract_topic(name).resolved(self.foot)

    # ------------------------------------------------------------------ steps
    def skip_stale(self, topic: str, waited_s: float) -> None:
        """A live message of ``topic`` waited ``waited_s`` in its queue, longer than its
        ``max_queue_wait_s``: counted (``stale``), not decoded."""
        self.stale += 1

    def decode(self, topic: str, msg: Any) -> Any:
        """Core value of an input message, or ``None`` (counted) if it is malformed."""
        try:
            return self.decoders[topic](msg)
        except DECODE_ERRORS as exc:
            self.drop(topic, exc)
            return None

    def drop(self, topic: str, exc: Exception) -> None:
        """Count (and, live, log) a message dropped as malformed."""
        self.malformed.drop(topic, exc)
        self.on_malformed(topic, exc)

    def on_malformed(self, topic: str, exc: Exception) -> None:
        """Hook: a message was dropped (the live node logs the first few)."""

    def step(self, topic: str, value: Any, now_ns: int | None) -> list[Output]:  # pragma: no cover
        """Core value in -> core outputs. ``now_ns`` = publish time live, None offline."""
        raise NotImplementedError

    def encode(self, topic: str, out: Any, now_ns: int | None) -> Any:  # pragma: no cover
        """A core output as its message. ``now_ns`` None (offline): sample time is used."""
        raise NotImplementedError

    def handoff(self, topic: str, out: Any) -> Any:
        """The value a later offline stage receives for ``out`` (what its decoder would make
        of the encoded message); ``NotImplemented`` = hand over the encoded message."""
        return NotImplemented

    def feed(self, topic: str, msg: Any, now_ns: int | None) -> list[Output]:
        """One input message -> the messages to publish, ``[(relative topic, message)]``."""
        value = self.decode(topic, msg)
        if value is None:
            return []
        return [(t, self.encode(t, out, now_ns)) for t, out in self.step(topic, value, now_ns)]

    # ------------------------------------------------------------------ reporting
    def health(self) -> Health:
        """Counters for ``/diagnostics`` (live) and the offline summary."""
        return Health({"malformed": self.malformed.count})

    def banner(self) -> str:
        """The node's ready line (tools and tests wait for ``ready``)."""
        return f"foot={self.foot} ready"

    def describe(self, topic: str, out: Any) -> str | None:
        """A line the live node prints for this output, if any (alerts, steps)."""
        return None

    def reconfigure(self, changed: dict[str, tuple[Any, Any]]) -> None:
        """Live fields of ``cfg`` changed in place (``{name: (old, new)}``): take them up from
        the next sample (the core's ``reconfigure``)."""

    def flush(self) -> list[Output]:
        """End of a record (offline): outputs still pending."""
        return []

    def close(self) -> str | None:
        """A closing summary line (printed by the live node at shutdown), if any."""
        return None

    def summary(self) -> dict[str, Any]:
        """The offline summary figures (``shoe-floor analyze`` prints them)."""
        return dict(self.health().values)


def _ignore(_line: str) -> None:
    pass
