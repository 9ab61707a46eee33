"""Vision nodes in real processes on an isolated DDS domain: 1 MiB images at 112 Hz between two
processes with the Fast DDS 16 MiB SHM profile (loss counted), and camera_source ->
contour_extractor -> recorder (a real MCAP bag) checked against the renderer's ground truth."""

from __future__ import annotations

import contextlib
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.bench.vision import run_dds
from shoe_floor_ros.core.vision.render import walking_sequence
from shoe_floor_ros.msgconv.vision import dot_field_arrays
from shoe_floor_ros.ros.fastdds_profile import profile_path

SEQ = walking_sequence(6, seed=21)


def _frames(folder: Path) -> Path:
    folder.mkdir()
    for i, (img, _) in enumerate(SEQ):
        cv2.imwrite(str(folder / f"f{i:02d}.png"), img)
    return folder


def test_images_at_112hz_between_processes_no_loss(tmp_path: Path) -> None:
    res = run_dds(_frames(tmp_path / "frames"), seconds=1.5, profile=str(profile_path()),
                  timeout_s=20.0)
    assert res["published"] == 168
    assert res["bad"] == 0
    assert res["unique"] == res["published"], res   # no image lost at 112 Hz
    assert res["loss"] == 0.0


def test_camera_to_extractor_to_bag(tmp_path: Path, spawn, shoe_floor) -> None:
    frames = _frames(tmp_path / "frames")
    n = 12
    ext = spawn(*shoe_floor[:2], "shoe_floor_ros.nodes.contour_extractor", "--ros-args",
                "-r", "__ns:=/left", "-p", "markers_rate_hz:=1000.0",
                "-p", "max_frame_lag_s:=0.0",       # every frame, however late (CI load)
                "-p", "image_queue_depth:=30")
    ext.wait_for("ready")
    rec = spawn(*shoe_floor, "record", str(tmp_path / "bag"), "--topics", "/left/contact/contour",
                "/left/contact/dots", "/left/contact/markers", "--max-messages", str(3 * n))
    rec.wait_for("subscribed /left/contact/contour")
    rec.wait_for("subscribed /left/contact/dots")
    rec.wait_for("subscribed /left/contact/markers")
    cam = spawn(*shoe_floor[:2], "shoe_floor_ros.nodes.camera_source", "--ros-args",
                "-p", f"source:={frames}", "-p", "rate_hz:=25.0", "-p", f"max_frames:={n}",
                "-p", "wait_subscribers:=1")
    cam.wait_for(f"published {n}")
    assert rec.wait(30) == 0, rec.output
    assert cam.wait(10) == 0, cam.output
    ext.stop()
    summary = ext.wait_for("[contour_extractor] frames=")[0]
    assert f"frames={n}" in summary and "dropped=0" in summary, summary

    with BagReader(tmp_path / "bag") as bag:
        contours = [bag.decode(m) for m in bag.messages(["/left/contact/contour"])]
        dots = [bag.decode(m) for m in bag.messages(["/left/contact/dots"])]
        markers = [bag.decode(m) for m in bag.messages(["/left/contact/markers"])]
    assert len(contours) == len(dots) == len(markers) == n
    for c, d in zip(contours, dots):
        assert c.valid and d.valid and c.header.frame_id == "left_contact"
        assert d.header.frame_id == "floor" and d.landmarks_found >= 20
        # the same frame's stamp on both: contour and dots come from one image
        assert (c.header.stamp.sec, c.header.stamp.nanosec) == (d.header.stamp.sec,
                                                                d.header.stamp.nanosec)
    # frames loop over SEQ: compare each with its ground truth
    for k, (c, d) in enumerate(zip(contours, dots)):
        truth = SEQ[k % len(SEQ)][1]
        p = truth.contour_px
        area = 0.5 * abs(np.dot(p[:, 0], np.roll(p[:, 1], -1)) - np.dot(p[:, 1], np.roll(p[:, 0], -1)))
        assert c.area_m2 == pytest.approx(area * 0.3e-3 ** 2, rel=0.03)
        arr = dot_field_arrays(d)
        found = arr["state"] != 2
        err = np.hypot(*(arr["cur_m"][found] - truth.dot_floor_m[arr["dot_id"][found]]).T)
        assert found.sum() >= 0.99 * truth.dot_visible.sum()
        assert np.median(err) < 0.1e-3
    assert markers[-1].markers[0].ns == "left" and len(markers[-1].markers[1].points) > 150


def test_extractor_counts_and_drops_malformed_images_and_keeps_running(spawn, shoe_floor) -> None:
    """Wrong encoding, too few bytes for width x height, a 16-bit image: each counted on
    /diagnostics, logged, dropped; the node stays up (real DDS, separate processes)."""
    from ft_helpers import Collector
    from sensor_msgs.msg import Image

    from shoe_floor_ros.ros.qos import for_topic

    ext = spawn(*shoe_floor[:2], "shoe_floor_ros.nodes.contour_extractor", "--ros-args",
                "-r", "__ns:=/left", "-p", "use_camera_info:=false", "-p", "diagnostics_period_s:=0.2")
    ext.wait_for("ready")
    col = Collector({})
    try:
        pub = col.node.create_publisher(Image, "/camera/image_raw", for_topic("/camera/image_raw"))
        col.wait(lambda: pub.get_subscription_count() > 0, what="contour_extractor subscribed")
        bad = [("rgb8", 8, 8, 24, bytes(8 * 8 * 3)), ("mono8", 8, 8, 8, bytes(10)),
               ("16UC1", 8, 8, 16, bytes(8 * 8 * 2))]

        def counted() -> int:
            return int((col.diag_values("contour_extractor") or {}).get("dropped_malformed", "0"))

        # best effort: a sample right after discovery may be lost, so resend until counted
        deadline = time.monotonic() + 20
        while counted() < len(bad) and time.monotonic() < deadline:
            for enc, w, h, step, data in bad:
                msg = Image(encoding=enc, width=w, height=h, step=step, data=data)
                msg.header.stamp = col.node.get_clock().now().to_msg()
                pub.publish(msg)
            with contextlib.suppress(AssertionError):
                col.wait(lambda: counted() >= len(bad), timeout_s=1.0)
        assert counted() >= len(bad)
        assert col.diag_values("contour_extractor")["frames"] == "0"     # none was processed
        assert ext.p.poll() is None, ext.output
        ext.wait_for("malformed /camera/image_raw message dropped")
    finally:
        col.close()
