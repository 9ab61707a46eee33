"""The F/T driver's logic without rclpy: datagram -> validated, calibrated, tared, time-mapped
sample per sensor, plus the total wrench in the shoe frame (SFI Sec. 2).

:class:`FtDriverCore` is fed every datagram the transport drained (``process``) and returns what to
publish; the node only converts and publishes. Every bad datagram is counted by reason in
``malformed`` (size, header, version, checksum, nonfinite, out_of_range, unknown_sensor) or in the
sensor's sequence tracker (duplicate, late) and dropped; nothing raises.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

from shoe_floor_ros.core.ft import rdt_protocol, shoe_protocol
from shoe_floor_ros.core.ft.calibration import IDENTITY_6X6, FtCalibration, Tare
from shoe_floor_ros.core.ft.pairing import WrenchPairer
from shoe_floor_ros.core.ft.wrench_transform import SensorPose, Vec6
from shoe_floor_ros.core.stream.clock_sync import ClockSync
from shoe_floor_ros.core.stream.errors import ProtocolError
from shoe_floor_ros.core.stream.sequence import SequenceTracker

SENSORS = ("hindfoot", "forefoot")
PROTOCOLS = ("shoe", "rdt")
RESTART_CLOCK_BACK_NS = 500_000_000  # device clock back by more than this = device restart


@dataclass
class FtSensorConfig:
    """One F/T sensor. ``device_*``: the ATI Net F/T box (rdt); ``sensor_id``: shoe protocol id."""

    enabled: bool = True
    sensor_id: int = 0
    device_host: str = "127.0.0.1"
    device_port: int = rdt_protocol.RDT_PORT
    rate_hz: float = 100.0  # nominal device rate; RDT device time = rdt_sequence / rate_hz
    position_m: tuple[float, ...] = (0.05, 0.0, 0.017)
    rpy_rad: tuple[float, ...] = (0.0, 0.0, 0.0)
    calibration_matrix: tuple[float, ...] = IDENTITY_6X6
    counts_per_force: float = 1_000_000.0
    counts_per_torque: float = 1_000_000.0


@dataclass
class HindfootConfig(FtSensorConfig):
    """Hindfoot sensor (17 mm thick, under the heel; SFI Sec. 2)."""

    sensor_id: int = shoe_protocol.SENSOR_HINDFOOT
    position_m: tuple[float, ...] = (0.05, 0.0, 0.017)


@dataclass
class ForefootConfig(FtSensorConfig):
    """Forefoot sensor (12 mm thick, under the metatarsal heads; SFI Sec. 2)."""

    sensor_id: int = shoe_protocol.SENSOR_FOREFOOT
    device_port: int = rdt_protocol.RDT_PORT + 1
    position_m: tuple[float, ...] = (0.19, 0.0, 0.012)


@dataclass
class FtDriverConfig:
    """ft_driver parameters (one node per foot, both sensors)."""

    foot: str = "left"
    protocol: str = "shoe"  # "shoe" (docs/protocols.md) or "rdt" (ATI Net F/T)
    bind_host: str = "127.0.0.1"
    listen_port: int = 50100  # shoe: where the shoe sends; rdt: local port (0 = ephemeral)
    allowed_sources: tuple[str, ...] = ("127.0.0.1",)
    pairing: str = "sequence"  # "sequence" (shared trigger counter) or "stamp"
    pair_tolerance_s: float = 0.004
    stale_timeout_s: float = 0.05
    tare_samples: int = 100
    tare_timeout_s: float = 5.0
    keepalive_s: float = 1.0  # rdt: start request resent this often (and at once when stale)
    max_abs_force_n: float = 20_000.0
    max_abs_torque_nm: float = 2_000.0
    diagnostics_period_s: float = 0.5
    reader_rt_priority: int = 10  # SCHED_FIFO priority of the socket reader thread (0 = normal)
    hindfoot: HindfootConfig = field(default_factory=HindfootConfig)
    forefoot: ForefootConfig = field(default_factory=ForefootConfig)

    def __post_init__(self) -> None:
        if self.protocol not in PROTOCOLS:
            raise ValueError(f"protocol must be one of {PROTOCOLS}, got {self.protocol!r}")
        if self.foot not in ("left", "right"):
            raise ValueError(f"foot must be 'left' or 'right', got {self.foot!r}")
        if not self.enabled_sensors():
            raise ValueError("no F/T sensor enabled")
        ids = [self.sensor(s).sensor_id for s in self.enabled_sensors()]
        if self.protocol == "shoe" and len(set(ids)) != len(ids):
            raise ValueError(f"hindfoot and forefoot need distinct sensor_id, got {ids}")
        if self.pairing not in ("sequence", "stamp"):
            raise ValueError(f"pairing must be 'sequence' or 'stamp', got {self.pairing!r}")
        for s in self.enabled_sensors():
            if not self.sensor(s).rate_hz > 0:
                raise ValueError(f"{s}.rate_hz must be > 0")

    def sensor(self, name: str) -> FtSensorConfig:
        return self.hindfoot if name == "hindfoot" else self.forefoot

    def enabled_sensors(self) -> tuple[str, ...]:
        return tuple(s for s in SENSORS if self.sensor(s).enabled)


@dataclass(frozen=True)
class FtReading:
    sensor: str
    stamp_ns: int          # sample time, host clock (device clock mapped by ClockSync)
    receive_ns: int        # host arrival time
    device_time_s: float
    sequence: int          # low 32 bits of the device sequence
    status: int
    wrench: Vec6           # sensor frame, calibrated and tared [N, N m]
    wrench_shoe: Vec6      # same, in shoe_<foot>


@dataclass(frozen=True)
class FtTotal:
    stamp_ns: int
    wrench: Vec6           # shoe_<foot>, sum of both sensors


class SensorState:
    def __init__(self, name: str, cfg: FtSensorConfig) -> None:
        self.name = name
        self.cfg = cfg
        self.calibration = FtCalibration(tuple(cfg.calibration_matrix), cfg.counts_per_force,
                                         cfg.counts_per_torque)
        self.pose = SensorPose(tuple(cfg.position_m), tuple(cfg.rpy_rad))
        self.tare = Tare()
        self.seq = SequenceTracker()
        self.clock = ClockSync()
        self.period_ns = round(1e9 / cfg.rate_hz)
        self.published = 0
        self.status_errors = 0
        self.saturated = 0  # samples the shoe flagged as saturated (gauge at its limit)
        self.last_receive_ns: int | None = None
        self.last_device_ns: int | None = None
        self.last: FtReading | None = None


class FtDriverCore:
    def __init__(self, cfg: FtDriverConfig) -> None:
        self.cfg = cfg
        self.sensors = {s: SensorState(s, cfg.sensor(s)) for s in cfg.enabled_sensors()}
        self.by_id = {st.cfg.sensor_id: st for st in self.sensors.values()}
        self.malformed: Counter[str] = Counter()
        self.pairer = WrenchPairer(tuple(self.sensors), cfg.pairing, round(cfg.pair_tolerance_s * 1e9))

    # --- decoding -----------------------------------------------------------------------------
    def process(self, data: bytes, receive_ns: int, sensor: str | None = None
                ) -> tuple[FtReading | None, FtTotal | None]:
        """One datagram. ``sensor`` names the sensor for RDT (one socket per box)."""
        try:
            if self.cfg.protocol == "shoe":
                pkt = shoe_protocol.decode(data)
                st = self.by_id.get(pkt.sensor_id)
                if st is None:
                    raise ProtocolError("unknown_sensor", f"sensor id {pkt.sensor_id} not configured")
                seq32, raw, status, dev_ns = pkt.sequence, pkt.channels, pkt.status, pkt.device_time_ns
                if st.last_device_ns is not None and dev_ns < st.last_device_ns - RESTART_CLOCK_BACK_NS:
                    st.seq.expect_restart()  # the shoe rebooted: its clock went back
                res = st.seq.observe(seq32)
                if res.accepted:
                    st.last_device_ns = dev_ns
            else:
                if sensor is None or sensor not in self.sensors:
                    raise ProtocolError("unknown_sensor", f"RDT datagram for unknown sensor {sensor!r}")
                rec = rdt_protocol.decode_record(data)
                st = self.sensors[sensor]
                seq32, raw, status = rec.rdt_sequence, rec.counts, rec.status
                res = st.seq.observe(seq32)
                dev_ns = res.unwrapped * st.period_ns
        except ProtocolError as exc:
            self.malformed[exc.reason] += 1
            return None, None
        if not res.accepted:  # duplicate / late: counted by the tracker
            return None, None
        w = st.calibration.apply(raw)
        if not all(math.isfinite(v) for v in w):
            self.malformed["nonfinite"] += 1
            return None, None
        if (max(abs(w[0]), abs(w[1]), abs(w[2])) > self.cfg.max_abs_force_n
                or max(abs(w[3]), abs(w[4]), abs(w[5])) > self.cfg.max_abs_torque_nm):
            self.malformed["out_of_range"] += 1
            return None, None
        if status:
            st.status_errors += 1
            if self.cfg.protocol == "shoe" and status & shoe_protocol.STATUS_SATURATED:
                st.saturated += 1
        st.tare.feed(w)
        w = st.tare.apply(w)
        stamp = st.clock.update(dev_ns, receive_ns)
        reading = FtReading(st.name, stamp, receive_ns, dev_ns * 1e-9, seq32 & 0xFFFFFFFF, status, w,
                            st.pose.to_shoe(w))
        st.last_receive_ns = receive_ns
        st.last = reading
        st.published += 1
        paired = self.pairer.add(st.name, reading.sequence, stamp, reading.wrench_shoe)
        return reading, (None if paired is None else FtTotal(*paired))

    # --- tare ---------------------------------------------------------------------------------
    def start_tare(self, n: int | None = None) -> None:
        for st in self.sensors.values():
            st.tare.start(n or self.cfg.tare_samples)

    def tare_done(self) -> bool:
        return not any(st.tare.collecting for st in self.sensors.values())

    def start_requested(self, name: str) -> None:
        """An RDT start request was (re)sent to a stale box: it may restart its sequence."""
        self.sensors[name].seq.expect_restart()

    def cancel_tare(self) -> None:
        for st in self.sensors.values():
            st.tare.cancel()

    # --- health -------------------------------------------------------------------------------
    def stale(self, name: str, now_ns: int) -> bool:
        st = self.sensors[name]
        return st.last_receive_ns is None or now_ns - st.last_receive_ns > self.cfg.stale_timeout_s * 1e9
