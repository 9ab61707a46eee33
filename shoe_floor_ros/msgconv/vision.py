"""Image / CompressedImage / CameraInfo / ContactContour / DotField / MarkerArray <-> vision core.

Readers use attribute access only (rclpy or rosbags messages alike). Builders take the message
classes in a namespace (:func:`rclpy_vision_types` or :func:`rosbags_vision_types`). Pixel data
never goes through a per-element Python loop: an rclpy ``uint8[]`` is assigned an
``array.array('B')`` filled with ``frombytes`` (one memcpy), a rosbags one a numpy array, and
images are read back with ``np.frombuffer`` (no copy for rclpy's array.array).
"""

from __future__ import annotations

import array
import struct
from types import SimpleNamespace
from typing import Any

import cv2
import numpy as np

from shoe_floor_ros.core.interfaces import ContactPolygon, ContourSource
from shoe_floor_ros.core.vision.camera_model import CameraModel
from shoe_floor_ros.core.vision.pipeline import DOT_LOST, DOT_OUTSIDE, DOT_SLIP, FrameResult
from shoe_floor_ros.msgconv.common import f64_array, header_msg, is_rosbags, typed_array

_CHANNELS = {"mono8": 1, "8UC1": 1, "bgr8": 3, "rgb8": 3, "bgra8": 4, "rgba8": 4}










# ----------------------------------------------------------------------------- images
def image_to_numpy(msg: Any) -> np.ndarray:
    """sensor_msgs/Image -> 2-D uint8 grey image (mono8 as is, colour converted).

    Raises ValueError for an unsupported encoding or a data size that disagrees with the header.
    """
    enc = str(msg.encoding)
    ch = _CHANNELS.get(enc)
    if ch is None:
        raise ValueError(f"unsupported image encoding {enc!r} (mono8, bgr8, rgb8, bgra8, rgba8)")
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    buf = np.frombuffer(msg.data, dtype=np.uint8)
    if h <= 0 or w <= 0 or step < w * ch or buf.size < step * h:
        raise ValueError(f"image data {buf.size} B does not fit {w}x{h} {enc} with step {step}")
    img = buf[: step * h].reshape(h, step)[:, : w * ch]
    if ch == 1:
        return img
    img = img.reshape(h, w, ch)
    code = {("bgr8"): cv2.COLOR_BGR2GRAY, "rgb8": cv2.COLOR_RGB2GRAY, "bgra8": cv2.COLOR_BGRA2GRAY,
            "rgba8": cv2.COLOR_RGBA2GRAY}[enc]
    return cv2.cvtColor(img, code)


def build_image(types: Any, img: np.ndarray, stamp_ns: int, frame_id: str = "camera_optical") -> Any:
    """A mono8 sensor_msgs/Image from a 2-D uint8 array."""
    if img.dtype != np.uint8 or img.ndim != 2:
        raise ValueError(f"build_image needs a 2-D uint8 array, got {img.dtype} {img.shape}")
    rb = is_rosbags(types.Image)
    h, w = img.shape
    data = np.ascontiguousarray(img).ravel() if rb else _bytes_u8(img)
    return types.Image(header=header_msg(types, stamp_ns, frame_id), height=h, width=w,
                       encoding="mono8", is_bigendian=0, step=w, data=data)


IMAGE_TYPE = "sensor_msgs/msg/Image"


def image_to_cdr(img: np.ndarray, stamp_ns: int, frame_id: str = "camera_optical") -> bytes:
    """A mono8 sensor_msgs/Image serialized (CDR) for ``Publisher.publish(bytes)``: two copies of
    the pixels (into the CDR buffer, then ``bytes``, which rclpy's raw publish takes), no rclpy
    message (whose conversion costs ~1 ms per 1 MiB frame)."""
    from shoe_floor_ros.bag.typestore import typestore

    msg = build_image(rosbags_vision_types(), img, stamp_ns, frame_id)
    return bytes(typestore().serialize_cdr(msg, IMAGE_TYPE))


def image_from_cdr(raw: bytes | memoryview) -> Any:
    """A serialized sensor_msgs/Image (a raw subscription's bytes) as a rosbags message whose
    ``data`` is a view of ``raw`` (no copy; rclpy's deserialisation copies 1 MiB in ~1.3 ms).
    Malformed bytes raise ValueError."""
    from rosbags.serde import SerdeError

    from shoe_floor_ros.bag.typestore import typestore

    try:
        return typestore().deserialize_cdr(raw, IMAGE_TYPE)
    except (SerdeError, struct.error, IndexError, UnicodeDecodeError) as exc:
        raise ValueError(f"malformed serialized Image: {exc}") from exc


def _bytes_u8(img: np.ndarray) -> array.array:
    out = array.array("B")
    out.frombytes(np.ascontiguousarray(img).tobytes())
    return out


def compressed_to_numpy(msg: Any) -> np.ndarray:
    """sensor_msgs/CompressedImage (PNG/JPEG) -> 2-D uint8 grey image; ValueError if undecodable."""
    buf = np.frombuffer(msg.data, dtype=np.uint8)
    img = cv2.imdecode(buf, cv2.IMREAD_GRAYSCALE) if buf.size else None
    if img is None:
        raise ValueError(f"compressed image ({msg.format!r}, {buf.size} B) could not be decoded")
    return img


def build_compressed_image(types: Any, img: np.ndarray, stamp_ns: int,
                           frame_id: str = "camera_optical", level: int = 1) -> Any:
    """A PNG sensor_msgs/CompressedImage of a grey frame (``format = "mono8; png compressed"``)."""
    ok, enc = cv2.imencode(".png", img, [cv2.IMWRITE_PNG_COMPRESSION, int(level)])
    if not ok:
        raise ValueError("PNG encoding failed")
    rb = is_rosbags(types.CompressedImage)
    data = enc.ravel() if rb else _bytes_u8(enc.ravel())
    return types.CompressedImage(header=header_msg(types, stamp_ns, frame_id),
                                 format="mono8; png compressed", data=data)


def camera_from_info(msg: Any, floor_distance_m: float) -> CameraModel:
    """sensor_msgs/CameraInfo -> CameraModel. CameraInfo has no floor scale: it follows from the
    configured optical-centre-to-floor distance D (``CameraModel.floor_distance_m``) as D / fx, so
    recalibrated or resampled intrinsics keep the metric right. ValueError if K is unusable."""
    k = np.asarray(msg.k, dtype=float)
    if k.size != 9 or not np.all(np.isfinite(k)) or k[0] <= 0 or k[4] <= 0:
        raise ValueError(f"camera_info K is not a usable camera matrix: {k.tolist()}")
    d = tuple(float(v) for v in msg.d)
    if len(d) not in (4, 5, 8):
        d = (0.0, 0.0, 0.0, 0.0, 0.0)
    return CameraModel(int(msg.width), int(msg.height), float(k[0]), float(k[4]), float(k[2]),
                       float(k[5]), d, float(floor_distance_m) / float(k[0]))


def build_camera_info(types: Any, cam: CameraModel, stamp_ns: int,
                      frame_id: str = "camera_optical") -> Any:
    f = cam.to_camera_info_fields()
    rb = is_rosbags(types.CameraInfo)
    kw = {"header": header_msg(types, stamp_ns, frame_id), "height": f["height"], "width": f["width"],
          "distortion_model": f["distortion_model"], "d": f64_array(rb, f["d"]),
          "k": np.asarray(f["k"]) if rb else f["k"], "r": np.asarray(f["r"]) if rb else f["r"],
          "p": np.asarray(f["p"]) if rb else f["p"]}
    if rb:
        kw.update(binning_x=0, binning_y=0,
                  roi=types.RegionOfInterest(x_offset=0, y_offset=0, height=0, width=0,
                                             do_rectify=False))
    return types.CameraInfo(**kw)


# ----------------------------------------------------------------------------- contour / dots
def _contour_ok(c: ContactPolygon) -> bool:
    return bool(c.valid) and all(np.isfinite(v) for v in (c.origin_in_shoe_x_m,
                                                          c.origin_in_shoe_y_m,
                                                          c.heading_in_shoe_rad))


def published_contour(res: FrameResult) -> ContactPolygon:
    """What ``polygon_from_contour`` reads back from the result's ContactContour: the offline
    hand-over to the pressure stage, without the message."""
    c = res.contour
    if not _contour_ok(c):
        return ContactPolygon(np.zeros(0), np.zeros(0), ContourSource.NONE)
    try:
        src = ContourSource(int(c.source))
    except ValueError:
        src = ContourSource.NONE
    return ContactPolygon(np.asarray(c.x_m, dtype=float), np.asarray(c.y_m, dtype=float), src,
                          float(c.origin_in_shoe_x_m), float(c.origin_in_shoe_y_m),
                          float(c.heading_in_shoe_rad))


def _dots_ok(res: FrameResult) -> bool:
    return bool(res.dots_valid) and all(np.all(np.isfinite(a))
                                        for a in (res.ref_m, res.cur_m, res.disp_m))


def published_slip_fraction(res: FrameResult) -> float | None:
    """What ``vision_slip_fraction`` reads back from the result's DotField (offline hand-over)."""
    if not _dots_ok(res):
        return None
    v = float(res.slip_area_fraction) if np.isfinite(res.slip_area_fraction) else 0.0
    return v if 0.0 <= v <= 1.0 else None


def build_contact_contour(types: Any, res: FrameResult, frame_id: str) -> Any:
    """ContactContour from a frame result; invalid (and zeros, never NaN) without a contour."""
    rb = is_rosbags(types.ContactContour)
    c: ContactPolygon = res.contour
    ok = _contour_ok(c)
    x = c.x_m if ok else np.zeros(0)
    y = c.y_m if ok else np.zeros(0)
    return types.ContactContour(
        header=header_msg(types, res.stamp_ns, frame_id), source=int(c.source) if ok else 2,
        valid=ok, x_m=f64_array(rb, x), y_m=f64_array(rb, y), area_m2=float(c.area_m2) if ok else 0.0,
        length_m=float(c.length_m) if ok else 0.0,
        origin_in_shoe_x_m=float(c.origin_in_shoe_x_m) if ok else 0.0,
        origin_in_shoe_y_m=float(c.origin_in_shoe_y_m) if ok else 0.0,
        heading_in_shoe_rad=float(c.heading_in_shoe_rad) if ok else 0.0)


def build_dot_field(types: Any, res: FrameResult, frame_id: str = "floor") -> Any:
    """DotField from a frame result (floor frame). Non-finite entries are never published."""
    rb = is_rosbags(types.DotField)
    arrays = [res.ref_m, res.cur_m, res.disp_m]
    ok = _dots_ok(res)
    n = len(res.dot_ids) if ok else 0
    ref, cur, disp = (a if ok else np.zeros((0, 2)) for a in arrays)
    frac = float(res.slip_area_fraction) if ok and np.isfinite(res.slip_area_fraction) else 0.0
    return types.DotField(
        header=header_msg(types, res.stamp_ns, frame_id), valid=bool(ok),
        dot_id=typed_array(rb, res.dot_ids[:n], "I", np.uint32),
        ref_x_m=f64_array(rb, ref[:, 0]), ref_y_m=f64_array(rb, ref[:, 1]),
        x_m=f64_array(rb, cur[:, 0]), y_m=f64_array(rb, cur[:, 1]),
        disp_x_m=f64_array(rb, disp[:, 0]), disp_y_m=f64_array(rb, disp[:, 1]),
        state=typed_array(rb, res.state[:n], "B", np.uint8), slip_area_fraction=frac,
        landmarks_found=int(res.landmarks_found))


def dot_field_arrays(msg: Any) -> dict[str, np.ndarray]:
    """DotField -> arrays (ids, ref, cur, disp as (N, 2), state); ValueError on length mismatch."""
    ids = np.asarray(msg.dot_id, dtype=np.uint32)
    cols = [np.asarray(getattr(msg, k), dtype=float) for k in
            ("ref_x_m", "ref_y_m", "x_m", "y_m", "disp_x_m", "disp_y_m")]
    st = msg.state
    state = (np.frombuffer(bytes(st), np.uint8) if isinstance(st, (bytes, bytearray))
             else np.asarray(st, dtype=np.uint8))
    if any(len(c) != len(ids) for c in cols) or len(state) != len(ids):
        raise ValueError("DotField arrays disagree in length")
    return {"dot_id": ids, "ref_m": np.column_stack(cols[0:2]), "cur_m": np.column_stack(cols[2:4]),
            "disp_m": np.column_stack(cols[4:6]), "state": state}


# ----------------------------------------------------------------------------- markers
_STATE_RGBA = {0: (0.1, 0.8, 0.1, 1.0), DOT_SLIP: (0.95, 0.1, 0.1, 1.0), DOT_LOST: (0.6, 0.6, 0.6, 0.5),
               DOT_OUTSIDE: (0.2, 0.4, 1.0, 0.8)}


def build_markers(types: Any, res: FrameResult, frame_id: str = "floor", ns: str = "contact",
                  dot_scale_m: float = 3.0e-3, lifetime_s: float = 0.5) -> Any:
    """MarkerArray for RViz / Foxglove: contour (LINE_STRIP, yellow) and dots (SPHERE_LIST,
    green stick, red slip, blue outside, grey lost), in the floor frame at z = 0."""
    M = types.Marker
    header = header_msg(types, res.stamp_ns, frame_id)
    life = types.Duration(sec=int(lifetime_s), nanosec=int((lifetime_s % 1) * 1e9))

    def marker(mid: int, mtype: int, show: bool, scale: float, rgba: tuple) -> Any:
        m = M()
        m.header, m.ns, m.id, m.type = header, ns, mid, mtype
        m.action = M.ADD if show else M.DELETE
        m.pose.orientation.w = 1.0
        m.scale.x = m.scale.y = m.scale.z = scale
        m.color.r, m.color.g, m.color.b, m.color.a = rgba
        m.lifetime = life
        return m

    poly = res.contour_floor_m
    show_c = res.contour.valid and len(poly) >= 3 and bool(np.all(np.isfinite(poly)))
    contour = marker(0, M.LINE_STRIP, show_c, 1.0e-3, (1.0, 0.9, 0.1, 1.0))
    if show_c:
        closed = np.vstack([poly, poly[:1]])
        contour.points = [types.Point(x=float(x), y=float(y), z=0.0) for x, y in closed]
    show_d = res.dots_valid and len(res.cur_m) > 0 and bool(np.all(np.isfinite(res.cur_m)))
    dots = marker(1, M.SPHERE_LIST, show_d, dot_scale_m, (1.0, 1.0, 1.0, 1.0))
    if show_d:
        dots.points = [types.Point(x=float(x), y=float(y), z=0.0) for x, y in res.cur_m]
        cols = {k: types.ColorRGBA(r=c[0], g=c[1], b=c[2], a=c[3]) for k, c in _STATE_RGBA.items()}
        dots.colors = [cols.get(int(s), cols[DOT_LOST]) for s in res.state]
    return types.MarkerArray(markers=[contour, dots])


def rclpy_vision_types() -> Any:
    from builtin_interfaces.msg import Duration, Time
    from geometry_msgs.msg import Point
    from sensor_msgs.msg import CameraInfo, CompressedImage, Image, RegionOfInterest
    from shoe_floor_msgs.msg import ContactContour, DotField
    from std_msgs.msg import ColorRGBA, Header
    from visualization_msgs.msg import Marker, MarkerArray

    return SimpleNamespace(Image=Image, CompressedImage=CompressedImage, CameraInfo=CameraInfo,
                           RegionOfInterest=RegionOfInterest, ContactContour=ContactContour,
                           DotField=DotField, Marker=Marker, MarkerArray=MarkerArray, Point=Point,
                           ColorRGBA=ColorRGBA, Header=Header, Time=Time, Duration=Duration)


def rosbags_vision_types() -> Any:
    """Image, CompressedImage, CameraInfo, ContactContour, DotField for bags (no markers)."""
    from shoe_floor_ros.bag.typestore import typestore

    ts = typestore().types
    return SimpleNamespace(Image=ts["sensor_msgs/msg/Image"],
                           CompressedImage=ts["sensor_msgs/msg/CompressedImage"],
                           CameraInfo=ts["sensor_msgs/msg/CameraInfo"],
                           RegionOfInterest=ts["sensor_msgs/msg/RegionOfInterest"],
                           ContactContour=ts["shoe_floor_msgs/msg/ContactContour"],
                           DotField=ts["shoe_floor_msgs/msg/DotField"],
                           Header=ts["std_msgs/msg/Header"], Time=ts["builtin_interfaces/msg/Time"])
