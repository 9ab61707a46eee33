"""Vision message conversions (rclpy and rosbags classes alike) and the offline vision stage over
a real MCAP bag of PNG-compressed, downscaled frames (as the simulator stores them)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message

from shoe_floor_ros.bag.typestore import typestore
from shoe_floor_ros.bag.writer import BagWriter
from shoe_floor_ros.core.vision.camera_model import CameraModel
from shoe_floor_ros.core.vision.pipeline import DOT_LOST, VisionPipeline
from shoe_floor_ros.core.vision.render import walking_sequence
from shoe_floor_ros.msgconv.vision import (
    build_camera_info,
    build_compressed_image,
    build_contact_contour,
    build_dot_field,
    build_image,
    build_markers,
    camera_from_info,
    compressed_to_numpy,
    dot_field_arrays,
    image_from_cdr,
    image_to_cdr,
    image_to_numpy,
    rclpy_vision_types,
    rosbags_vision_types,
)
from shoe_floor_ros.offline.pipeline import Envelope, Pipeline, Stage
from shoe_floor_ros.offline.stages.vision import build

SEQ = walking_sequence(6, seed=5)


@pytest.fixture(scope="module")
def result():
    pipe = VisionPipeline()
    res = None
    for k, (img, _) in enumerate(SEQ[:4]):
        res = pipe.process(img, 1_700_000_000_000_000_000 + k * 8_928_571)
    assert res.valid and res.contour.valid
    return res


def test_image_roundtrip_rclpy_and_rosbags() -> None:
    img = SEQ[0][0]
    rt = rclpy_vision_types()
    msg = build_image(rt, img, 123_456_789_012, "camera_optical")
    back = deserialize_message(serialize_message(msg), rt.Image)
    assert np.array_equal(image_to_numpy(back), img)
    ts = typestore()
    rbt = rosbags_vision_types()
    rmsg = build_image(rbt, img, 123_456_789_012)
    raw = ts.serialize_cdr(rmsg, "sensor_msgs/msg/Image")
    assert np.array_equal(image_to_numpy(deserialize_message(bytes(raw), rt.Image)), img)
    # colour with row padding
    bgr = np.dstack([img, img, img])
    padded = np.zeros((img.shape[0], img.shape[1] * 3 + 8), np.uint8)
    padded[:, : img.shape[1] * 3] = bgr.reshape(img.shape[0], -1)
    cmsg = rbt.Image(header=rmsg.header, height=img.shape[0], width=img.shape[1], encoding="bgr8",
                     is_bigendian=0, step=padded.shape[1], data=padded.ravel())
    assert np.abs(image_to_numpy(cmsg).astype(int) - img).max() <= 1


def test_serialized_images_both_ways_and_malformed_bytes() -> None:
    """camera_source publishes image_to_cdr's bytes and contour_extractor decodes raw frames
    with image_from_cdr: both agree with rclpy's own (de)serialisation; truncated bytes are a
    ValueError (counted and dropped by the processor, never a crash)."""
    from shoe_floor_ros.core.interfaces import Stamped  # noqa: F401 - the decoder's value type
    from shoe_floor_ros.core.vision.pipeline import ContourExtractorConfig
    from shoe_floor_ros.processors.vision import RAW, VisionProcessor

    img = SEQ[0][0]
    rt = rclpy_vision_types()
    raw = image_to_cdr(img, 123_456_789_012, "camera_optical")
    back = deserialize_message(raw, rt.Image)           # what any rclpy subscriber gets
    assert np.array_equal(image_to_numpy(back), img) and back.header.stamp.nanosec == 456_789_012
    ours = serialize_message(build_image(rt, img, 123_456_789_012, "camera_optical"))
    assert np.array_equal(image_to_numpy(image_from_cdr(ours)), img)
    proc = VisionProcessor(ContourExtractorConfig(), "left")          # live: RAW taken raw
    assert proc.raw_inputs == {RAW}
    value = proc.decode(RAW, raw)
    assert value is not None and np.array_equal(value.value, img)
    assert value.stamp_ns == 123_456_789_012
    with pytest.raises(ValueError, match="malformed serialized Image"):
        image_from_cdr(raw[:40])
    assert proc.decode(RAW, raw[: len(raw) // 2]) is None and proc.malformed.count == 1


def test_bad_images_raise_clear_errors() -> None:
    rbt = rosbags_vision_types()
    img = SEQ[0][0]
    msg = build_image(rbt, img, 1)
    msg.encoding = "mono16"
    with pytest.raises(ValueError, match="encoding"):
        image_to_numpy(msg)
    msg = build_image(rbt, img, 1)
    msg.data = msg.data[:1000]
    with pytest.raises(ValueError, match="does not fit"):
        image_to_numpy(msg)
    bad = rbt.CompressedImage(header=msg.header, format="png", data=np.zeros(10, np.uint8))
    with pytest.raises(ValueError, match="decoded"):
        compressed_to_numpy(bad)


def test_contour_dots_markers_messages(result) -> None:
    rt, rbt = rclpy_vision_types(), rosbags_vision_types()
    for types in (rt, rbt):
        c = build_contact_contour(types, result, "left_contact")
        assert c.valid and c.source == 0 and len(c.x_m) == len(result.contour.x_m)
        assert c.area_m2 == pytest.approx(result.contour.area_m2)
        d = build_dot_field(types, result)
        arr = dot_field_arrays(d)
        assert np.array_equal(arr["dot_id"], result.dot_ids)
        assert np.allclose(arr["disp_m"], result.disp_m) and np.array_equal(arr["state"], result.state)
        assert d.landmarks_found == result.landmarks_found
    rmsg = deserialize_message(serialize_message(build_dot_field(rt, result)), rt.DotField)
    assert np.allclose(dot_field_arrays(rmsg)["cur_m"], result.cur_m)
    m = build_markers(rt, result, "floor", ns="left")
    assert [k.type for k in m.markers] == [rt.Marker.LINE_STRIP, rt.Marker.SPHERE_LIST]
    assert len(m.markers[0].points) == len(result.contour_floor_m) + 1
    assert len(m.markers[1].points) == len(m.markers[1].colors) == len(result.dot_ids)
    serialize_message(m)


def test_invalid_result_publishes_zeros_not_nan() -> None:
    res = VisionPipeline().process(np.zeros((1024, 1024), np.uint8), 5)
    for types in (rclpy_vision_types(), rosbags_vision_types()):
        c = build_contact_contour(types, res, "left_contact")
        d = build_dot_field(types, res)
        assert not c.valid and not d.valid and len(c.x_m) == 0 and len(d.dot_id) == 0
        assert c.area_m2 == 0.0 and d.slip_area_fraction == 0.0
    m = build_markers(rclpy_vision_types(), res)
    assert all(k.action == k.DELETE for k in m.markers)


def test_camera_info_roundtrip() -> None:
    cam = CameraModel(fx_px=1990.0, fy_px=2010.0, cx_px=510.0, cy_px=515.0,
                      distortion=(0.01, -0.002, 0.0001, 0.0002, 0.0))
    for types in (rclpy_vision_types(), rosbags_vision_types()):
        info = build_camera_info(types, cam, 10, "camera_optical")
        back = camera_from_info(info, cam.floor_distance_m)
        assert back.scale_m_per_px == pytest.approx(cam.scale_m_per_px, rel=1e-12)
        back.scale_m_per_px = cam.scale_m_per_px
        assert back == cam
        # a half-resolution camera_info of the same optics: twice the floor scale
        half = build_camera_info(types, CameraModel(512, 512, 995.0, 1005.0, 255.0, 257.5), 10)
        assert camera_from_info(half, cam.floor_distance_m).scale_m_per_px == pytest.approx(
            cam.floor_distance_m / 995.0)


class _Collect(Stage):
    name = "collect"

    def __init__(self) -> None:
        super().__init__()
        self.inputs = ("/left/contact/contour", "/left/contact/dots")
        self.got: dict[str, list] = {t: [] for t in self.inputs}

    def on_message(self, env: Envelope) -> None:
        self.got[env.topic].append(env.payload)


def test_offline_stage_on_a_bag_of_compressed_downscaled_frames(tmp_path: Path) -> None:
    rbt = rosbags_vision_types()
    bag = tmp_path / "cam"
    t0 = 1_700_000_000_000_000_000
    with BagWriter(bag) as w:
        w.write("/camera/camera_info", "sensor_msgs/msg/CameraInfo", t0,
                build_camera_info(rbt, CameraModel(), t0))
        for k, (img, _) in enumerate(SEQ):
            t = t0 + k * 8_928_571
            if k % 2:   # every other frame PNG-compressed at half resolution
                small = cv2.resize(img, (512, 512), interpolation=cv2.INTER_AREA)
                w.write("/camera/image_compressed", "sensor_msgs/msg/CompressedImage", t,
                        build_compressed_image(rbt, small, t))
            else:
                w.write("/camera/image_raw", "sensor_msgs/msg/Image", t, build_image(rbt, img, t))
        # a corrupt frame is counted and dropped
        w.write("/camera/image_compressed", "sensor_msgs/msg/CompressedImage", t + 1,
                rbt.CompressedImage(header=build_image(rbt, SEQ[0][0], t + 1).header,
                                    format="png", data=np.zeros(4, np.uint8)))
    stages = build({"/left/contour_extractor": {"foot": "left"}}, ["left", "right"])
    col = _Collect()
    pipe = Pipeline([*stages, col])
    assert pipe.run_bag(bag, progress=False) == len(SEQ) + 2
    summary = pipe.finish(tmp_path / "out")
    s = summary["vision"]
    assert s["frames"] == len(SEQ) and s["dropped"] == 1 and s["rescaled"] == len(SEQ) // 2
    assert s["valid_frames"] == len(SEQ)
    contours = col.got["/left/contact/contour"]
    assert len(contours) == len(SEQ) and all(c.valid for c in contours)
    # the downscaled frames still give the contour area (within a few %) and most dots
    for k, c in enumerate(contours):
        truth = SEQ[k][1]
        p = truth.contour_px
        area_px2 = 0.5 * abs(np.dot(p[:, 0], np.roll(p[:, 1], -1)) - np.dot(p[:, 1], np.roll(p[:, 0], -1)))
        assert c.area_m2 == pytest.approx(area_px2 * 0.3e-3 ** 2, rel=0.04)
        dots = dot_field_arrays(col.got["/left/contact/dots"][k])
        assert np.count_nonzero(dots["state"] != DOT_LOST) >= 0.95 * truth.dot_visible.sum()
    assert (tmp_path / "out" / "vision_left.csv").read_text().count("\n") == len(SEQ) + 1


def test_frame_reader_video_file_folder_and_synthetic(tmp_path: Path) -> None:
    """camera_source's reader: a real video file (MJPG AVI written by OpenCV), a folder, errors."""
    from shoe_floor_ros.config import ConfigError
    from shoe_floor_ros.nodes.camera_source import FrameReader

    video = tmp_path / "walk.avi"
    vw = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 112.0, (1024, 1024), False)
    assert vw.isOpened()
    for img, _ in SEQ[:3]:
        vw.write(img)
    vw.release()
    r = FrameReader(str(video), loop=False)
    got = [r.read() for _ in range(4)]
    r.close()
    assert [g is None for g in got] == [False, False, False, True]
    assert got[0].shape == (1024, 1024) and got[0].dtype == np.uint8
    assert np.mean(np.abs(got[1].astype(int) - SEQ[1][0])) < 3.0   # lossy codec, same frame
    folder = tmp_path / "frames"
    folder.mkdir()
    for i, (img, _) in enumerate(SEQ[:2]):
        cv2.imwrite(str(folder / f"{i}.png"), cv2.cvtColor(img, cv2.COLOR_GRAY2BGR))
    r = FrameReader(str(folder), loop=True)
    frames = [r.read() for _ in range(3)]
    assert np.array_equal(frames[0], SEQ[0][0]) and np.array_equal(frames[2], SEQ[0][0])
    assert len(FrameReader("synthetic:3", loop=False)._frames) == 3
    for bad in (str(tmp_path / "missing.avi"), str(tmp_path)):
        with pytest.raises(ConfigError):
            FrameReader(bad, loop=True)
