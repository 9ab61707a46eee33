"""Foundation smoke test: real processes on an isolated DDS domain, custom messages, a real
MCAP bag recorded by ``shoe-floor record`` and read back with rosbags and the mcap library."""

from __future__ import annotations

from pathlib import Path

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.bag.typestore import typestore
from shoe_floor_ros.bag.writer import BagWriter

N_ALERTS = 20
N_STATES = 50


def _source_bag(path: Path) -> None:
    ts = typestore()
    Time = ts.types["builtin_interfaces/msg/Time"]
    Header = ts.types["std_msgs/msg/Header"]
    SlipAlert = ts.types["shoe_floor_msgs/msg/SlipAlert"]
    RcofState = ts.types["shoe_floor_msgs/msg/RcofState"]
    t0 = 1_700_000_000_000_000_000
    with BagWriter(path) as w:
        for i in range(N_STATES):
            t = t0 + i * 10_000_000
            st = Time(sec=t // 10**9, nanosec=t % 10**9)
            w.write("/left/rcof/state", "shoe_floor_msgs/msg/RcofState", t,
                    RcofState(header=Header(stamp=st, frame_id="shoe_left"), valid=i % 3 != 0,
                              rcof=0.01 * i, normal_force_n=100.0 + i, shear_force_n=i * 1.0,
                              stance_percent=2.0 * i, gait_phase=1))
            if i < N_ALERTS:
                w.write("/left/slip/alerts", "shoe_floor_msgs/msg/SlipAlert", t + 1,
                        SlipAlert(header=Header(stamp=st, frame_id="shoe_left"), trigger_stamp=st,
                                  decision_stamp=st,
                                  type=1 + i % 3, foot="left", source=1, evidence_mask=3,
                                  rcof=0.1 * i, rcof_valid=True, available_cof=0.55,
                                  slip_fraction=0.5, confidence=0.9, sequence=i))


def _fields(msg: object) -> dict:
    out = {}
    for k in msg.__dataclass_fields__:  # type: ignore[attr-defined]
        v = getattr(msg, k)
        out[k] = _fields(v) if hasattr(v, "__dataclass_fields__") else v
    return out


def test_two_processes_exchange_and_record(tmp_path: Path, spawn, shoe_floor) -> None:
    src, out = tmp_path / "src", tmp_path / "recorded"
    _source_bag(src)

    listener = spawn(*shoe_floor[:2], "shoe_floor_ros.nodes.alert_listener",
                     "--ros-args", "-p", "feet:=[left]")
    rec = spawn(*shoe_floor, "record", str(out), "--topics", "/left/slip/alerts",
                "/left/rcof/state", "--max-messages", str(N_ALERTS + N_STATES))
    # recorder and listener must both be matched before the replay publishes anything
    player = spawn(*shoe_floor, "replay", str(src), "--rate", "2", "--wait-subscribers", "1",
                   "--expect", "/left/slip/alerts=2")        # the listener too, not only the recorder
    # the replayer creates the topics; the recorder subscribes once it discovers them
    rec.wait_for("subscribed /left/slip/alerts")
    rec.wait_for("subscribed /left/rcof/state")
    player.wait_for("published")
    hits = listener.wait_for("[alert] left", count=N_ALERTS)
    assert len(hits) == N_ALERTS
    assert rec.wait() == 0, rec.output
    assert player.wait() == 0, player.output

    with BagReader(src) as a, BagReader(out) as b:
        assert b.topics == a.topics
        for topic in a.topics:
            got = [_fields(b.decode(m)) for m in b.messages([topic])]
            want = [_fields(a.decode(m)) for m in a.messages([topic])]
            assert got == want, topic

    # the mcap library reads the same file with the stored definitions
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    mcap_file = next(out.glob("*.mcap"))
    with mcap_file.open("rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        decoded = list(reader.iter_decoded_messages(topics=["/left/slip/alerts"]))
    assert [m[3].sequence for m in decoded] == list(range(N_ALERTS))
