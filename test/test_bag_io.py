"""Bags: written with rosbags, read back by AnyReader; corrupt or missing bags give one clear error."""

from pathlib import Path

import pytest

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.bag.typestore import typestore
from shoe_floor_ros.bag.writer import BagError, BagWriter


def _wrench_bag(path: Path, n: int = 10) -> None:
    ts = typestore()
    T = ts.types
    with BagWriter(path) as w:
        for i in range(n):
            msg = T["geometry_msgs/msg/WrenchStamped"](
                header=T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=i, nanosec=5),
                                                frame_id="shoe_left"),
                wrench=T["geometry_msgs/msg/Wrench"](
                    force=T["geometry_msgs/msg/Vector3"](x=1.0 * i, y=0.0, z=700.0),
                    torque=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)))
            w.write("/left/ft/total_wrench", "geometry_msgs/msg/WrenchStamped", i * 10**9, msg)


def test_roundtrip(tmp_path: Path) -> None:
    _wrench_bag(tmp_path / "b")
    with BagReader(tmp_path / "b") as r:
        msgs = [r.decode(m) for m in r.messages()]
    assert [m.header.stamp.sec for m in msgs] == list(range(10))
    assert [m.wrench.force.x for m in msgs] == [float(i) for i in range(10)]


def test_missing_bag(tmp_path: Path) -> None:
    with pytest.raises(BagError, match="not found"):
        BagReader(tmp_path / "nope")


def test_never_overwrites(tmp_path: Path) -> None:
    _wrench_bag(tmp_path / "b")
    with pytest.raises(BagError, match="already exists"):
        BagWriter(tmp_path / "b")


def test_truncated_to_nothing_is_a_clear_error(tmp_path: Path) -> None:
    """Cut inside its only chunk, the bag holds no intact data: one error naming the bag (a
    bag with intact chunks left is read with a warning: test_bag_faults.py)."""
    _wrench_bag(tmp_path / "b", n=200)
    mcap = next((tmp_path / "b").glob("*.mcap"))
    data = mcap.read_bytes()
    mcap.write_bytes(data[: len(data) // 2])
    with pytest.raises(BagError) as exc:
        with BagReader(tmp_path / "b") as r:
            for _ in r.messages():
                pass
    assert str(tmp_path / "b") in str(exc.value) and "no MCAP data" in str(exc.value)


def test_garbage_is_a_clear_error(tmp_path: Path) -> None:
    bag = tmp_path / "g"
    bag.mkdir()
    (bag / "metadata.yaml").write_text("this: is: not: a bag")
    with pytest.raises(BagError, match="not a readable rosbag2 bag"):
        BagReader(bag)


def test_custom_data_roundtrip(tmp_path: Path) -> None:
    info = {"trial": "t07", "subject": "S3", "floor_name": "soap"}
    with BagWriter(tmp_path / "c", custom_data=info) as w:
        w.add_topic("/x", "std_msgs/msg/String")
    with BagReader(tmp_path / "c") as r:
        assert r.custom_data == info
    _wrench_bag(tmp_path / "plain", n=2)
    with BagReader(tmp_path / "plain") as r:
        assert r.custom_data == {}


def test_custom_data_must_be_strings(tmp_path: Path) -> None:
    with pytest.raises(BagError, match="custom_data"):
        BagWriter(tmp_path / "c", custom_data={"floor_mu_static": 0.4})  # type: ignore[dict-item]
