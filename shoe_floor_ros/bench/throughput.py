"""``shoe-floor bench throughput``: offline analysis speed as x real time, with and without the
camera.

The whole offline pipeline (``shoe-floor analyze`` stages: RCOF, pressure, friction/slip, and the
vision stage on ``/camera/image_compressed`` when the camera is on) runs over a bag repeated
``--repeat`` times in memory, after one warm-up pass (numba compilation and caches are not
counted). x real time = recorded duration / wall time. The report stage (figures) is timed
separately. Baseline in the same run: the bag's decode-only time (reading + deserialising every
message with no stage), so the figure shows what the models cost over just reading the bag.

Last stdout line: JSON with ``x_realtime_no_camera``, ``x_realtime_camera`` and the rest.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path
from typing import Any

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.config import load_params_file
from shoe_floor_ros.offline.column_feed import column_envelopes
from shoe_floor_ros.offline.pipeline import Envelope, Pipeline
from shoe_floor_ros.resources import bags_dir, config_file

DEFAULT_BAG = "delayed_slip_soap"   # in the installed bags/
CAMERA_TOPICS = ("/camera/image_raw", "/camera/image_compressed")


def _decoded(bag: Path) -> tuple[list[Envelope], float]:
    """Every message of the bag decoded once (the pipeline input), and the bag duration [s]."""
    with BagReader(bag) as r:
        envs = [Envelope(m.topic, m.log_time_ns, r.decode(m)) for m in r.messages()]
        return envs, r.duration_ns / 1e9


def _time_pass(stages_fn, envs: list[Envelope], camera: bool) -> float:
    pipe = Pipeline(stages_fn())
    produced = pipe.produced
    feed = [e for e in envs if e.topic not in produced
            and (camera or e.topic not in CAMERA_TOPICS)]
    t0 = time.perf_counter()
    pipe.run_envelopes(feed)
    pipe.finish(None)
    return time.perf_counter() - t0


def _sensor_topics(bag: Path) -> list[str]:
    with BagReader(bag) as r:
        return [t for t in r.topics if t not in CAMERA_TOPICS]


def _end_to_end(stages_fn, bag: Path, feed: str) -> float:  # type: ignore[no-untyped-def]
    """Read, decode (per message or as columns) and analyse the bag without its camera topics."""
    t0 = time.perf_counter()
    pipe = Pipeline(stages_fn())
    topics = [t for t in _sensor_topics(bag) if t not in pipe.produced]
    if feed == "columns":
        pipe.run_envelopes(column_envelopes(bag, topics))
    else:
        with BagReader(bag) as r:
            pipe.run_envelopes(Envelope(m.topic, m.log_time_ns, r.decode(m)) for m in r.messages(topics))
    pipe.finish(None)
    return time.perf_counter() - t0


def main(argv: list[str] | None = None, prog: str = "shoe-floor bench throughput") -> int:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bag", type=Path, default=None,
                    help=f"bag with camera frames (default: bags/{DEFAULT_BAG})")
    ap.add_argument("--config", type=Path, default=None, help="params file (default: config/graph.yaml)")
    ap.add_argument("--repeat", type=int, default=3, help="timed passes per configuration")
    args = ap.parse_args(argv)
    args.bag = args.bag or bags_dir() / DEFAULT_BAG
    args.config = args.config or config_file("graph.yaml")

    from shoe_floor_ros.offline.stages import build_stages

    params = load_params_file(args.config)
    with BagReader(args.bag) as r:
        feet = sorted({t.split("/")[1] for t in r.topics if t.split("/")[1] in ("left", "right")})
    envs, duration_s = _decoded(args.bag)
    has_camera = any(e.topic in CAMERA_TOPICS for e in envs)

    t0 = time.perf_counter()
    with BagReader(args.bag) as r:
        for m in r.messages():
            r.decode(m)
    decode_s = time.perf_counter() - t0

    def analysis() -> list:
        return build_stages(params, feet, ["rcof", "vision", "pressure", "slip"])

    rows = []
    figures: dict[str, Any] = {}
    for label, camera in (("no camera", False), ("camera", True)):
        if camera and not has_camera:
            rows.append((label, float("nan"), float("nan")))
            continue
        _time_pass(analysis, envs, camera)  # warm-up: numba compile, caches
        best = min(_time_pass(analysis, envs, camera) for _ in range(args.repeat))
        x = duration_s / best
        rows.append((label, 1e3 * best, x))
        figures["x_realtime_camera" if camera else "x_realtime_no_camera"] = round(x, 2)

    # end to end without camera: read + decode + analyse, messages vs columns
    e2e: dict[str, float] = {}
    for feed in ("messages", "columns"):
        e2e[feed] = min(_end_to_end(analysis, args.bag, feed) for _ in range(args.repeat))
        figures[f"x_realtime_no_camera_end_to_end_{feed}"] = round(duration_s / e2e[feed], 2)
    sensor = _sensor_topics(args.bag)
    t0 = time.perf_counter()
    column_envelopes(args.bag, sensor)
    col_decode_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    with BagReader(args.bag) as r:
        for m in r.messages(sensor):
            r.decode(m)
    msg_decode_s = time.perf_counter() - t0

    with tempfile.TemporaryDirectory() as tmp:
        pipe = Pipeline(build_stages(params, feet))
        pipe.run_envelopes(e for e in envs if e.topic not in pipe.produced)
        t0 = time.perf_counter()
        pipe.finish(Path(tmp))
        report_s = time.perf_counter() - t0

    print(f"bag: {args.bag} ({duration_s:.2f} s recorded, {len(envs)} messages, feet {feet})")
    print(f"baseline, decode only: {1e3 * decode_s:.1f} ms = {duration_s / decode_s:.1f} x real time")
    print(f"{'configuration':<12} {'ms per pass':>12} {'x real time':>12}")
    for label, ms, x in rows:
        print(f"{label:<12} {ms:>12.1f} {x:>12.2f}")
    print(f"report (figures + CSV): {1e3 * report_s:.0f} ms")
    print(f"sensor topics decoded: per message {1e3 * msg_decode_s:.1f} ms "
          f"({duration_s / msg_decode_s:.1f} x real time), as columns {1e3 * col_decode_s:.1f} ms "
          f"({duration_s / col_decode_s:.1f} x real time)")
    print("end to end, no camera (read + decode + analyse): "
          + ", ".join(f"{k} {1e3 * v:.1f} ms = {duration_s / v:.2f} x real time" for k, v in e2e.items()))
    figures.update({"bag": str(args.bag), "recorded_s": round(duration_s, 3),
                    "decode_x_realtime": round(duration_s / decode_s, 2),
                    "sensor_decode_messages_x_realtime": round(duration_s / msg_decode_s, 2),
                    "sensor_decode_columns_x_realtime": round(duration_s / col_decode_s, 2),
                    "report_ms": round(1e3 * report_s, 1)})
    print(json.dumps(figures))
    return 0
