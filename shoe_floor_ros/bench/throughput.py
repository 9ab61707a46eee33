"""``shoe-floor bench throughput``: offline analysis speed as x real time, with and without the
camera, and where the time goes.

The whole offline pipeline (``shoe-floor analyze`` stages: RCOF, pressure, friction/slip, the
alerts file, and the vision stage on ``/camera/image_compressed`` when the camera is on) runs
over a bag read into memory once, on the bag's own floor as ``shoe-floor analyze`` takes it
(:func:`~shoe_floor_ros.offline.floor.resolve`), after one warm-up pass (numba compilation and caches are not
counted). Its input is what ``shoe-floor analyze`` feeds (:meth:`Pipeline.run_bag`): the sensor
topics as NumPy columns turned into core values (``offline/column_feed.py``), other topics
(camera) as decoded messages. x real time = recorded duration / wall time of the best of
``--repeat`` passes. Each configuration runs two ways, alternately in the same process: serial
(``threads=1``, the default path of ``shoe-floor analyze``) and threaded (``--threads``, default
2: the stages in a chain of worker threads, :mod:`shoe_floor_ros.offline.threaded`); where the
plan keeps every stage in one thread (the camera bag: vision carries the pass) the threaded way is
not run and its figures are ``None`` (``threaded_split_<config>`` false).
Per stage, the exclusive wall time (a stage's ``on_message`` minus the stages it hands outputs to)
in ms per shoe sample (per total-wrench message) and per pass; serial, ``bus`` is the rest
(dispatch, envelopes, ``finish``); threaded, a stage's time is measured in its own thread (waiting
for the GIL included), they overlap, and the pass's wall time is given instead of a rest. The vision
stage's time (serial pass) is split into the image
decode + resize and the contour pipeline.

Baselines in the same run: decode-only, the bag read and every message deserialised (no stage),
also per message vs as columns for the sensor topics; and end to end (read + decode + analyse, no
camera) per message vs columns. The report stage (figures) is timed separately.

``--all-bags``: also every committed bag (``bags/``), each on its own floor, serial, without the
camera: x real time (best of ``--repeat`` passes) beside the decode-only baseline of the same
(sensor) topics (``per_bag`` in the JSON): the soap bags are the costly case (most of the patch near the
friction capacity), the dry walking bags the everyday one.

Last stdout line: JSON with ``x_realtime_no_camera``, ``x_realtime_camera`` (the default path,
serial; the same figures also as ``*_serial``), ``x_realtime_no_camera_threaded``,
``x_realtime_camera_threaded``, ``threads``,
``threaded_speedup_no_camera`` / ``_camera`` (serial time / threaded time, best of each),
``decode_x_realtime``, ``x_decode_only_no_camera`` / ``_camera`` (the default path's speed over
the decode-only baseline's), ``stages_no_camera_ms_per_sample``, ``stages_camera_ms_per_sample``
(serial), ``stages_no_camera_threaded_ms_per_sample`` / ``stages_camera_threaded_ms_per_sample``,
``threads_no_camera_cores_busy`` / ``_camera`` (CPU time of every thread of the best threaded
pass / its wall time: 1.0 = no overlap at all) and the rest.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import threading
import time
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.config import load_params_file
from shoe_floor_ros.offline.column_feed import column_envelopes, iter_column_envelopes
from shoe_floor_ros.offline.floor import AnalysisFloor, resolve
from shoe_floor_ros.offline.pipeline import (
    THREADED_FEED_CHUNK,
    Envelope,
    Pipeline,
    Stage,
    default_threads,
)
from shoe_floor_ros.offline.stages import build_stages
from shoe_floor_ros.offline.threaded import describe_plan
from shoe_floor_ros.resources import bags_dir, config_file

DEFAULT_BAG = "delayed_slip_soap"   # in the installed bags/
CAMERA_TOPICS = ("/camera/image_raw", "/camera/image_compressed")
ANALYSIS = ["rcof", "vision", "pressure", "slip"]      # + alerts (always)


class StageClock:
    """Exclusive wall time per stage of a pipeline: each stage's ``on_message`` is wrapped; the
    time of the stages it dispatches to (nested calls, in the same thread) is subtracted from its
    own. A threaded run: each stage's time in its own thread (one stack per thread)."""

    def __init__(self, pipe: Pipeline) -> None:
        self.seconds: dict[str, float] = defaultdict(float)
        self._local = threading.local()
        for st in pipe.stages:
            st.on_message = self._wrap(st.name, st.on_message)  # type: ignore[method-assign,assignment]

    def _wrap(self, name: str, fn: Callable[[Envelope], None]) -> Callable[[Envelope], None]:
        def timed(env: Envelope) -> None:
            stack: list[float] = self._local.__dict__.setdefault("stack", [])
            t0 = time.perf_counter()
            stack.append(0.0)
            fn(env)
            elapsed = time.perf_counter() - t0
            self.seconds[name] += elapsed - stack.pop()
            if stack:
                stack[-1] += elapsed
        return timed


def _read(bag: Path, topics: list[str]) -> tuple[list[Envelope], float]:
    """The pipeline's input for ``topics`` (as :meth:`Pipeline.run_bag` feeds it) and the bag's
    duration [s]."""
    with BagReader(bag) as r:
        duration_s = r.duration_ns / 1e9
    return column_envelopes(bag, topics), duration_s


Pass = tuple[float, dict[str, float], list[Stage], dict[str, float]]


def _time_pass(stages_fn: Callable[[], list[Stage]], envs: list[Envelope], threads: int = 1
               ) -> Pass:
    """One timed pass: (wall s incl. ``finish``, exclusive s per stage, the stages, CPU s per
    thread of a threaded pass)."""
    stages = stages_fn()
    pipe = Pipeline(stages)
    clock = StageClock(pipe)
    t0 = time.perf_counter()
    pipe.run_envelopes(envs, threads=threads)
    pipe.finish(None)
    return time.perf_counter() - t0, dict(clock.seconds), stages, pipe.thread_cpu_s


def _end_to_end(stages_fn: Callable[[], list[Stage]], bag: Path, topics: list[str],
                feed: str, threads: int = 1) -> float:
    """Read, decode (per message or as columns) and analyse the bag's ``topics`` (as
    :meth:`Pipeline.run_bag` does: threaded, the feed in chunks beside the workers)."""
    t0 = time.perf_counter()
    pipe = Pipeline(stages_fn())
    if feed == "columns" and threads > 1:
        with BagReader(bag) as r:
            counts = {t: n for t, n in r.message_counts.items() if t in topics}
            pipe.run_chunks(iter_column_envelopes(r, topics, THREADED_FEED_CHUNK), threads, counts)
    elif feed == "columns":
        pipe.run_envelopes(column_envelopes(bag, topics))
    else:
        with BagReader(bag) as r:
            pipe.run_envelopes(Envelope(m.topic, m.log_time_ns, r.decode(m))
                               for m in r.messages(topics))
    pipe.finish(None)
    return time.perf_counter() - t0


def _decode_s(bag: Path, topics: list[str] | None = None) -> float:
    t0 = time.perf_counter()
    with BagReader(bag) as r:
        for m in r.messages(topics):
            r.decode(m)
    return time.perf_counter() - t0


def _vision_split(stages: list[Stage]) -> tuple[int, float]:
    """(frames, seconds in the contour pipeline) of the vision stage, if one ran."""
    for st in stages:
        proc = getattr(st, "proc", None)
        if st.name == "vision" and proc is not None:
            return int(proc.frames), float(proc.process_s)
    return 0, 0.0


class _Setup(NamedTuple):
    analysis: Callable[[], list[Stage]]     # builds the analysis stages afresh
    inputs: list[str]                       # the bag's topics they read
    floor: AnalysisFloor
    params: dict[str, dict[str, Any]]       # the params with the floor's overrides
    feet: list[str]


def _setup(bag: Path, config: Path) -> _Setup:
    """The analysis stages of ``bag`` on its own floor (and its recorded changes), as
    ``shoe-floor analyze`` takes it."""
    with BagReader(bag) as r:
        all_topics = list(r.topics)
    feet = sorted({t.split("/")[1] for t in all_topics if t.split("/")[1] in ("left", "right")})
    cfg = load_params_file(config)
    floor = resolve(None, bag, cfg, str(config), feet)
    params = floor.params_for(cfg, feet)

    def analysis() -> list[Stage]:
        return build_stages(params, feet, ANALYSIS)

    produced = Pipeline(analysis()).produced
    wanted = {t for st in analysis() for t in st.inputs}
    return _Setup(analysis, [t for t in all_topics if t in wanted and t not in produced], floor,
                  params, feet)


def _per_bag(config: Path, repeat: int) -> list[dict[str, Any]]:
    """Every committed bag, no camera, serial: x real time beside its decode-only baseline."""
    rows = []
    for bag in sorted(p for p in bags_dir().iterdir() if (p / "metadata.yaml").is_file()):
        analysis, inputs, floor, _, _ = _setup(bag, config)
        sensor = [t for t in inputs if t not in CAMERA_TOPICS]
        decode_s = _decode_s(bag, sensor)      # the same topics as the pass: no camera frames
        envs, duration_s = _read(bag, sensor)
        _time_pass(analysis, envs)                        # warm-up
        wall = min(_time_pass(analysis, envs)[0] for _ in range(repeat))
        rows.append({"bag": bag.name, "floor": floor.describe(), "recorded_s": round(duration_s, 3),
                     "x_realtime_no_camera": round(duration_s / wall, 2),
                     "decode_sensor_x_realtime": round(duration_s / decode_s, 2)})
    return rows


def main(argv: list[str] | None = None, prog: str = "shoe-floor bench throughput") -> int:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bag", type=Path, default=None,
                    help=f"bag with camera frames (default: bags/{DEFAULT_BAG})")
    ap.add_argument("--config", type=Path, default=None, help="params file (default: config/graph.yaml)")
    ap.add_argument("--repeat", type=int, default=3, help="timed passes per configuration and way")
    ap.add_argument("--threads", type=int, default=2,
                    help="threads of the threaded passes (default 2; shoe-floor analyze runs "
                         f"{default_threads()} by default)")
    ap.add_argument("--all-bags", action="store_true",
                    help="also every committed bag, serial, without the camera (per_bag)")
    args = ap.parse_args(argv)
    args.bag = args.bag or bags_dir() / DEFAULT_BAG
    args.config = args.config or config_file("graph.yaml")

    with BagReader(args.bag) as r:
        n_messages = sum(r.message_counts.values())
    analysis, inputs, floor, params, feet = _setup(args.bag, args.config)
    sensor = [t for t in inputs if t not in CAMERA_TOPICS]
    has_camera = any(t in CAMERA_TOPICS for t in inputs)

    decode_s = _decode_s(args.bag)
    envs_all, duration_s = _read(args.bag, inputs)
    samples = sum(1 for e in envs_all if e.topic.endswith("/ft/total_wrench")) or 1

    threads = max(args.threads, 1)
    rows: list[tuple[str, float, float, float, float]] = []
    figures: dict[str, Any] = {"threads": threads, "floor": floor.describe()}
    breakdown: dict[str, dict[str, float]] = {}
    vision: dict[str, float] = {}
    plans: dict[str, str] = {}
    cpu_lines: dict[str, str] = {}
    for label, camera in (("no camera", False), ("camera", True)):
        if camera and not has_camera:
            nan = float("nan")
            rows.append((label, nan, nan, nan, nan))
            continue
        envs = [e for e in envs_all if camera or e.topic not in CAMERA_TOPICS]
        key = "camera" if camera else "no_camera"
        counts: dict[str, int] = defaultdict(int)
        for e in envs:
            counts[e.topic] += 1
        groups = Pipeline(analysis()).plan(threads, counts)
        plans[label] = describe_plan(analysis(), groups)
        split = len(groups) > 1        # one group: a "threaded" pass would be a second serial one
        ways = {"serial": 1, "threaded": threads} if split else {"serial": 1}
        for n in ways.values():
            _time_pass(analysis, envs, n)  # warm-up: numba compile, caches, threads
        passes: dict[str, list[Pass]] = {w: [] for w in ways}
        for _ in range(args.repeat):       # alternately: the machine's load hits both alike
            for way, n in ways.items():
                passes[way].append(_time_pass(analysis, envs, n))
        best = {w: min(p, key=lambda r: r[0]) for w, p in passes.items()}
        wall1, per_stage, stages, _ = best["serial"]
        figures[f"threaded_split_{key}"] = split
        if split:
            wall_t, per_stage_t, _, cpu = best["threaded"]
            cpu_lines[label] = (", ".join(f"{k} {1e3 * v:.1f}" for k, v in cpu.items())
                                + f"; {sum(cpu.values()) / wall_t:.2f} cores busy on average")
            figures[f"threads_{key}_cores_busy"] = round(sum(cpu.values()) / wall_t, 3)
        else:                          # not run: the plan keeps every stage in one thread
            wall_t, per_stage_t = float("nan"), {}
            cpu_lines[label] = "not run: one thread (no split predicted to gain threaded.MIN_GAIN)"
            figures[f"threads_{key}_cores_busy"] = None
        rows.append((label, 1e3 * wall1, duration_s / wall1, 1e3 * wall_t, duration_s / wall_t))
        default_wall = wall1 if default_threads() == 1 or not split else wall_t
        figures[f"x_realtime_{key}"] = round(duration_s / default_wall, 2)
        figures[f"x_realtime_{key}_serial"] = round(duration_s / wall1, 2)
        figures[f"x_realtime_{key}_threaded"] = round(duration_s / wall_t, 2) if split else None
        figures[f"threaded_speedup_{key}"] = round(wall1 / wall_t, 3) if split else None
        figures[f"x_decode_only_{key}"] = round(decode_s / default_wall, 3)
        per_stage["bus"] = max(wall1 - sum(per_stage.values()), 0.0)
        if split:
            per_stage_t["pass wall"] = wall_t
        frames, process_s = _vision_split(stages)
        if frames and "vision" in per_stage:
            vision = {"frames": frames,
                      "decode_resize_ms_per_frame": 1e3 * (per_stage["vision"] - process_s) / frames,
                      "pipeline_ms_per_frame": 1e3 * process_s / frames}
        breakdown[key] = per_stage
        if split:
            breakdown[f"{key} threaded"] = per_stage_t
        figures[f"stages_{key}_ms_per_sample"] = {k: round(1e3 * v / samples, 4)
                                                  for k, v in per_stage.items()}
        figures[f"stages_{key}_threaded_ms_per_sample"] = {k: round(1e3 * v / samples, 4)
                                                           for k, v in per_stage_t.items()} or None

    # end to end without camera: read + decode + analyse, messages vs columns, serial vs threaded
    ways_e2e = {"messages": ("messages", 1), "columns": ("columns", 1),
                "columns_threaded": ("columns", threads)}
    e2e_all: dict[str, list[float]] = {k: [] for k in ways_e2e}
    _end_to_end(analysis, args.bag, sensor, "columns", threads)      # warm-up
    for _ in range(args.repeat):
        for k, (feed, n) in ways_e2e.items():
            e2e_all[k].append(_end_to_end(analysis, args.bag, sensor, feed, n))
    e2e = {k: min(v) for k, v in e2e_all.items()}
    for feed, s in e2e.items():
        figures[f"x_realtime_no_camera_end_to_end_{feed}"] = round(duration_s / s, 2)
    t0 = time.perf_counter()
    column_envelopes(args.bag, sensor)
    col_decode_s = time.perf_counter() - t0
    msg_decode_s = _decode_s(args.bag, sensor)
    cam_decode_s = _decode_s(args.bag, [t for t in inputs if t in CAMERA_TOPICS]) if has_camera else 0.0

    with tempfile.TemporaryDirectory() as tmp:
        pipe = Pipeline(build_stages(params, feet))
        pipe.run_envelopes(e for e in envs_all if e.topic not in pipe.produced)
        t0 = time.perf_counter()
        pipe.finish(Path(tmp))
        report_s = time.perf_counter() - t0

    print(f"bag: {args.bag} ({duration_s:.2f} s recorded, {n_messages} messages, "
          f"{samples} shoe samples, feet {feet}); floor: {floor.describe()}")
    print(f"baseline, decode only (read + deserialise every message): {1e3 * decode_s:.1f} ms = "
          f"{duration_s / decode_s:.1f} x real time")
    print(f"threaded passes: {threads} threads; " + "; ".join(f"{k}: {v}" for k, v in plans.items()))
    print(f"{'configuration':<12} {'serial ms':>10} {'x real time':>12} {'threaded ms':>12} "
          f"{'x real time':>12} {'speedup':>8} {'default x decode-only':>22}")
    for label, ms1, x1, ms_t, x_t in rows:
        x_default = x1 if default_threads() == 1 or x_t != x_t else x_t
        print(f"{label:<12} {ms1:>10.1f} {x1:>12.2f} {ms_t:>12.1f} {x_t:>12.2f} "
              f"{ms1 / ms_t:>8.2f} {x_default * decode_s / duration_s:>22.2f}")
    names = sorted({k for b in breakdown.values() for k in b},
                   key=lambda k: (k in ("bus", "pass wall"), k))
    print("\nwhere the time goes (exclusive wall time per stage; ms per pass, us per shoe sample;"
          " threaded: each stage in its own thread, GIL waits included, overlapping, and the"
          " pass's wall time)")
    print(f"{'stage':<16}" + "".join(f"{k + ' ms':>22}{'us/sample':>11}" for k in breakdown))
    for name in names:
        cells = "".join(f"{1e3 * b.get(name, 0.0):>22.2f}{1e6 * b.get(name, 0.0) / samples:>11.1f}"
                        for b in breakdown.values())
        print(f"{name:<16}{cells}")
    for label, line in cpu_lines.items():
        print(f"threaded pass, {label}: CPU ms per thread: {line}")
    if vision:
        print(f"vision: {vision['frames']:.0f} frames, image decode + resize "
              f"{vision['decode_resize_ms_per_frame']:.2f} ms/frame, contour pipeline "
              f"{vision['pipeline_ms_per_frame']:.2f} ms/frame; camera messages deserialised "
              f"{1e3 * cam_decode_s / vision['frames']:.2f} ms/frame (not in the pass)")
    print(f"\nreport (figures + CSV): {1e3 * report_s:.0f} ms")
    print(f"sensor topics decoded: per message {1e3 * msg_decode_s:.1f} ms "
          f"({duration_s / msg_decode_s:.1f} x real time), as columns {1e3 * col_decode_s:.1f} ms "
          f"({duration_s / col_decode_s:.1f} x real time)")
    print("end to end, no camera (read + decode + analyse): "
          + ", ".join(f"{k} {1e3 * v:.1f} ms = {duration_s / v:.2f} x real time" for k, v in e2e.items()))
    speedup = {k: f"{v}x" if v is not None else "not run (one thread)"
               for k in ("no_camera", "camera") for v in [figures.get(f"threaded_speedup_{k}")]}
    print(f"threaded / serial, same run: no camera {speedup['no_camera']}, "
          f"camera {speedup['camera']}, end to end (columns) "
          f"{e2e['columns'] / e2e['columns_threaded']:.2f}x")
    figures.update({"bag": str(args.bag), "recorded_s": round(duration_s, 3), "samples": samples,
                    "decode_x_realtime": round(duration_s / decode_s, 2),
                    "sensor_decode_messages_x_realtime": round(duration_s / msg_decode_s, 2),
                    "sensor_decode_columns_x_realtime": round(duration_s / col_decode_s, 2),
                    "report_ms": round(1e3 * report_s, 1)})
    if args.all_bags:
        per_bag = _per_bag(args.config, args.repeat)
        print(f"\nevery committed bag, serial, no camera (best of {args.repeat} passes), each on its "
              "own floor:")
        print(f"{'bag':<22} {'recorded s':>10} {'x real time':>12} {'decode-only x':>14}  floor")
        for row in per_bag:
            print(f"{row['bag']:<22} {row['recorded_s']:>10.2f} {row['x_realtime_no_camera']:>12.2f} "
                  f"{row['decode_sensor_x_realtime']:>14.2f}  {row['floor']}")
        figures["per_bag"] = per_bag
    if vision:
        figures.update({f"vision_{k}": round(v, 3) for k, v in vision.items() if k != "frames"})
        figures["camera_deserialise_ms_per_frame"] = round(1e3 * cam_decode_s / vision["frames"], 3)
    print(json.dumps(figures))
    return 0
