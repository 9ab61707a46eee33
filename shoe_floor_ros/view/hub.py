"""The viewer's dispatcher: every message of the graph in, Foxglove channels out.

- **relay**: every message is logged at once, as its CDR bytes, on a channel of its topic
  (``cdr`` / ``ros2msg``): no decode, no copy. Nothing is dropped here but camera frames.
- **frames** (rendered images and camera frames): only the newest message of each source is kept;
  :meth:`ViewHub.tick`, on a timer, renders what is new since the last tick (and only for
  channels some client subscribes to). A source faster than the timer loses frames, never a
  relayed sample.
- **plot / events**: each ``RcofState`` becomes a JSON sample with the floor's COF beside the
  RCOF; each alert and gait event a ``foxglove.Log`` entry on ``/view/events``.
- **late subscribers**: a client that subscribes to a channel is sent that channel's last
  message once (latched state such as the floor or camera_info shows at once; an already
  subscribed client may see that one message twice).

Bad input (a message that does not decode or does not fit its grid) is counted in
``stats["bad_input"]``, named once per topic on stderr, and dropped.
"""

from __future__ import annotations

import collections
import functools
import json
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import foxglove
from foxglove.messages import Log, RawImage

from shoe_floor_ros.bag.typestore import typestore
from shoe_floor_ros.core.friction.alerts import SOURCE_NAMES  # SlipAlert.SOURCE_*, pinned to the .msg
from shoe_floor_ros.core.friction.floors import FloorCondition
from shoe_floor_ros.core.timebase import sec_nsec_to_ns
from shoe_floor_ros.msgconv.floor import floor_from_msg
from shoe_floor_ros.msgconv.friction import ALERT_TYPE_NAMES, friction_maps_from_msg
from shoe_floor_ros.msgconv.pressure import field_from_msg
from shoe_floor_ros.topics import all_resolved, strip_foot
from shoe_floor_ros.view import channels as ch
from shoe_floor_ros.view.render import FieldRenderer

PRESSURE = "shoe_floor_msgs/msg/PressureField"
FRICTION = "shoe_floor_msgs/msg/FrictionField"
RCOF = "shoe_floor_msgs/msg/RcofState"
ALERT = "shoe_floor_msgs/msg/SlipAlert"
GAIT = "shoe_floor_msgs/msg/GaitEvent"
FLOOR = "shoe_floor_msgs/msg/FloorCondition"
FRAME_TYPES = ("sensor_msgs/msg/Image", "sensor_msgs/msg/CompressedImage")


@dataclass
class FloorCof:
    """The floor's available COF shown beside the RCOF, and where it came from."""

    name: str = "unknown"
    mu_static: float | None = None
    mu_kinetic: float | None = None
    source: str = "none"

    @staticmethod
    def of(fc: FloorCondition, source: str | None = None) -> FloorCof:
        return FloorCof(fc.name, fc.mu_static, fc.mu_kinetic, source or fc.source)

    def as_json(self) -> dict[str, Any]:
        return {"floor": self.name, "mu_static": self.mu_static, "mu_kinetic": self.mu_kinetic,
                "source": self.source}


def rendered_topics(topic: str, msgtype: str) -> list[str]:
    """The image channels rendered from a field topic (``/left/friction/field`` ->
    ``/view/left/friction``, ``/view/left/stick_slip``)."""
    base = ch.VIEW_PREFIX + topic.removesuffix("/field")
    if msgtype == PRESSURE:
        return [base]
    if msgtype == FRICTION:
        head, _, tail = base.rpartition("friction")
        return [base, f"{head}stick_slip{tail}"]
    return []


def rcof_topic(topic: str) -> str:
    """``/left/rcof/state`` -> ``/view/left/rcof``."""
    return ch.VIEW_PREFIX + topic.removesuffix("/state")


def cdr_decoder() -> Callable[[bytes, str], Any]:
    store = typestore()
    return store.deserialize_cdr


def _ns(t: Any) -> int:
    return sec_nsec_to_ns(t.sec, t.nanosec)


def _num(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


class ViewHub:
    """Channels on one Foxglove context; fed by :meth:`on_message`, rendered by :meth:`tick`."""

    def __init__(self, ctx: foxglove.Context, renderer: FieldRenderer | None = None,
                 render_hz: float = 15.0, floor: FloorCof | None = None,
                 decode: Callable[[bytes, str], Any] | None = None) -> None:
        if not (math.isfinite(render_hz) and render_hz > 0):
            raise ValueError(f"render_hz must be > 0, got {render_hz}")
        self.ctx = ctx
        self.renderer = renderer or FieldRenderer()
        self.period_s = 1.0 / render_hz
        self.floor = floor or FloorCof()
        self.decode = decode or cdr_decoder()
        self.channels: dict[str, foxglove.Channel] = {}
        self._by_id: dict[int, str] = {}
        self._last: dict[str, tuple[bytes, int]] = {}            # channel topic -> last payload
        self._frames: dict[str, tuple[str, bytes, int]] = {}      # source topic -> newest frame
        self._resend: collections.deque[int] = collections.deque()
        self._next_tick = 0.0
        self._warned: set[str] = set()
        self.stats = {"relayed": 0, "frames_in": 0, "frames_out": 0, "frames_dropped": 0,
                      "bad_input": 0, "resent": 0}

    # ---- channels -----------------------------------------------------------------------------

    def channel(self, topic: str, make: Callable[[], foxglove.Channel]) -> foxglove.Channel:
        c = self.channels.get(topic)
        if c is None:
            c = self.channels[topic] = make()
            self._by_id[c.id()] = topic
        return c

    def advertise(self, topic: str, msgtype: str) -> None:
        """Create the channels a topic of ``msgtype`` feeds (bag mode: before playback)."""
        try:
            self.channel(topic, lambda: ch.relay_channel(self.ctx, topic, msgtype))
        except ValueError as exc:
            self._bad(topic, str(exc))
            return
        for out in rendered_topics(topic, msgtype):
            self.channel(out, functools.partial(ch.typed_channel, self.ctx, out, RawImage))
        if msgtype == RCOF:
            self.channel(rcof_topic(topic), lambda: ch.json_channel(self.ctx, rcof_topic(topic),
                                                                     ch.RCOF_SCHEMA))
        if msgtype in (ALERT, GAIT):
            self.channel(ch.EVENTS_TOPIC, lambda: ch.typed_channel(self.ctx, ch.EVENTS_TOPIC, Log))
        if msgtype == FLOOR or msgtype == RCOF:
            self._floor_channel()

    def advertise_events(self, feet: tuple[str, ...]) -> None:
        """Live mode: the event channels exist from the start (a channel made at its first
        message would lose that message for every client: the session's first alert)."""
        for name, t in all_resolved(feet).items():
            if t.qos == "alert":
                self.advertise(name, t.msgtype)
        self.channel(ch.EVENTS_TOPIC, lambda: ch.typed_channel(self.ctx, ch.EVENTS_TOPIC, Log))

    def _floor_channel(self) -> foxglove.Channel:
        return self.channel(ch.FLOOR_TOPIC, lambda: ch.json_channel(self.ctx, ch.FLOOR_TOPIC,
                                                                     ch.FLOOR_SCHEMA))

    def _log(self, topic: str, payload: bytes, log_time_ns: int) -> None:
        self.channels[topic].log(payload, log_time=log_time_ns)
        self._last[topic] = (payload, log_time_ns)

    def on_subscribe(self, channel_id: int) -> None:
        """Server thread: queue the channel's last message for the next tick (never logs here)."""
        self._resend.append(channel_id)

    # ---- input --------------------------------------------------------------------------------

    def on_message(self, topic: str, msgtype: str, raw: bytes, log_time_ns: int) -> None:
        """One message of the graph or the bag (CDR bytes); cheap except for the decoded kinds."""
        if topic not in self.channels:
            self.advertise(topic, msgtype)
            if topic not in self.channels:
                return
        if msgtype in FRAME_TYPES or msgtype in (PRESSURE, FRICTION):
            self.stats["frames_in"] += 1
            if topic in self._frames:
                self.stats["frames_dropped"] += 1
            self._frames[topic] = (msgtype, raw, log_time_ns)
            if msgtype in FRAME_TYPES:
                return
        if msgtype not in FRAME_TYPES:
            self._log(topic, raw, log_time_ns)
            self.stats["relayed"] += 1
        if msgtype in (RCOF, ALERT, GAIT, FLOOR):
            try:
                msg = self.decode(raw, msgtype)
                self._decoded(topic, msgtype, msg, log_time_ns)
            except Exception as exc:  # noqa: BLE001 - any malformed message is counted, dropped
                self._bad(topic, f"cannot decode {msgtype}: {exc}")

    def _decoded(self, topic: str, msgtype: str, msg: Any, log_time_ns: int) -> None:
        if msgtype == RCOF:
            f = self.floor
            valid = bool(msg.valid) and math.isfinite(msg.rcof)
            sample = {"stamp_ns": _ns(msg.header.stamp), "rcof": float(msg.rcof) if valid else None,
                      "valid": valid, "normal_force_n": _num(msg.normal_force_n) or 0.0,
                      "shear_force_n": _num(msg.shear_force_n) or 0.0,
                      "stance_percent": _num(msg.stance_percent) or 0.0,
                      "floor_cof": f.mu_static, "floor_mu_kinetic": f.mu_kinetic, "floor": f.name,
                      "cof_source": f.source}
            self._log(rcof_topic(topic), json.dumps(sample).encode(), log_time_ns)
        elif msgtype == FLOOR:
            _, fc = floor_from_msg(msg)          # ValueError for a COF that is not finite > 0
            self.set_floor(FloorCof.of(fc, f"{topic} ({fc.source})"), log_time_ns)
        elif msgtype == ALERT:
            kind = ALERT_TYPE_NAMES.get(int(msg.type), f"type {msg.type}")
            src = SOURCE_NAMES.get(int(msg.source), f"source {msg.source}")
            rcof = f"rcof {msg.rcof:.3f}" if msg.rcof_valid else "rcof gated"
            text = (f"{msg.foot} {kind.upper()} ({src}): {rcof}, available COF "
                    f"{msg.available_cof:.3f}, slip fraction {msg.slip_fraction:.2f}, "
                    f"confidence {msg.confidence:.2f}")
            level = "info" if kind == "termination" else "warning" if kind == "partial_slip" else "error"
            self._log(ch.EVENTS_TOPIC, ch.log_entry(_ns(msg.trigger_stamp), level, topic, text),
                      log_time_ns)
        elif msgtype == GAIT:
            kind = {1: "heel strike", 2: "toe-off"}.get(int(msg.type), f"type {msg.type}")
            text = f"{msg.foot} {kind}, step {msg.step_index}, F_n {msg.normal_force_n:.0f} N"
            self._log(ch.EVENTS_TOPIC, ch.log_entry(_ns(msg.header.stamp), "info", topic, text),
                      log_time_ns)

    def set_floor(self, floor: FloorCof, log_time_ns: int | None = None) -> None:
        """The floor's COF from now on (a FloorCondition, the bag's metadata or the params)."""
        self.floor = floor
        self._floor_channel()
        self._log(ch.FLOOR_TOPIC, json.dumps(floor.as_json()).encode(),
                  time.time_ns() if log_time_ns is None else log_time_ns)

    def _bad(self, topic: str, why: str) -> None:
        self.stats["bad_input"] += 1
        if topic not in self._warned:
            self._warned.add(topic)
            print(f"[view] WARNING: {topic}: {why} (counted, dropped; further ones not shown)",
                  file=sys.stderr, flush=True)

    # ---- timer --------------------------------------------------------------------------------

    def tick(self, force: bool = False) -> int:
        """Render / forward the newest frame of each source if the period has passed; resend the
        last message of newly subscribed channels. Returns the frames logged."""
        now = time.monotonic()
        while self._resend:
            topic = self._by_id.get(self._resend.popleft())
            if topic is not None and topic in self._last:
                payload, t = self._last[topic]
                self.channels[topic].log(payload, log_time=t)
                self.stats["resent"] += 1
        if not force and now < self._next_tick:
            return 0
        self._next_tick = now + self.period_s
        frames, self._frames = self._frames, {}
        n = 0
        for topic, (msgtype, raw, log_ns) in frames.items():
            try:
                n += self._frame(topic, msgtype, raw, log_ns)
            except Exception as exc:  # noqa: BLE001 - a malformed field is counted, dropped
                self._bad(topic, f"cannot render {msgtype}: {exc}")
        self.stats["frames_out"] += n
        return n

    def _frame(self, topic: str, msgtype: str, raw: bytes, log_ns: int) -> int:
        if msgtype in FRAME_TYPES:
            self._log(topic, raw, log_ns)
            return 1
        outs = rendered_topics(topic, msgtype)
        if not any(self.channels[o].has_sinks() for o in outs):
            return 0
        msg = self.decode(raw, msgtype)
        foot = strip_foot(topic)[0] or ""
        frame = msg.header.frame_id
        st = _ns(msg.header.stamp)
        t = f"t {st * 1e-9 % 1000:.3f} s"
        r = self.renderer
        if msgtype == PRESSURE:
            fld = field_from_msg(msg)
            state = f"F {msg.total_force_n:.0f} N" if msg.valid else "invalid"
            img = r.pressure(fld.grid, fld.values, fld.mask & bool(msg.valid),
                             f"{foot} {topic.split('/')[-2]}  {state}  {t}")
            self._log(outs[0], ch.raw_image(img, st, frame), log_ns)
            return 1
        grid, fx, fy, stick, mask = friction_maps_from_msg(msg)
        mask = mask & bool(msg.valid)
        state = (f"slip {100 * msg.slip_fraction:.0f} %  mu {msg.mu:.2f}"
                 + ("  GLOBAL SLIP" if msg.global_slip else "")) if msg.valid else "invalid"
        self._log(outs[0], ch.raw_image(r.friction(grid, fx, fy, mask, f"{foot} traction  {t}"),
                                        st, frame), log_ns)
        self._log(outs[1], ch.raw_image(r.stick_slip(grid, stick, mask, f"{foot} {state}  {t}"),
                                        st, frame), log_ns)
        return 2
