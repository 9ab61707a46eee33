"""``shoe-floor bench vision``: frame rate on one core, accuracy vs time, images through DDS.

1. **fps_1core**: the default pipeline on a sequence of rendered 1024x1024 mono8 walking frames,
   the process pinned to one core (``os.sched_setaffinity``) and OpenCV single-threaded. Needs
   112 fps (8.9 ms/frame), target 2x. Baseline in the same run: the naive configuration (full
   frame, contour at full resolution, per-blob ``cv2.moments`` centroids).
2. **Accuracy vs time**: downsampling of the contour search (1, 2, 4), region of interest (on /
   off) and sub-pixel method (binary, weighted, moments): ms/frame, contour IoU, median centroid
   error [px], identified dots [%] against the renderer's ground truth; the default with the NumPy
   references of its numba loops (weighted centroids, dots in the contact: ``use_numba = False``)
   as a same-run baseline, and the default's cost per step (check, contour, blobs, registration,
   dots) for both.
3. **DDS at 112 Hz**: a ``camera_source`` process publishes rendered frames at 112 Hz to a
   subscriber process (best effort, as the graph does) with the Fast DDS 16 MiB SHM profile
   (``config/fastdds_shm.xml``) and, as the baseline, with the default profile; loss and latency.

Last stdout line: JSON with ``fps_1core``, ``contour_iou``, ``dot_error_px_median``,
``dds_loss_112hz`` and the rest of the figures.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

from shoe_floor_ros.core.vision.contour import ContourConfig, polygon_iou
from shoe_floor_ros.core.vision.dots import DotConfig
from shoe_floor_ros.core.vision.pipeline import DOT_LOST, STEPS, VisionConfig, VisionPipeline
from shoe_floor_ros.core.vision.render import GroundTruth, walking_sequence

FRAME_HZ = 112.0
REQUIRED_MS = 1e3 / FRAME_HZ


def walking_frames(n: int, seed: int = 0) -> list[tuple[np.ndarray, GroundTruth]]:
    return walking_sequence(n, seed=seed)


def _pin_one_core() -> int | None:
    try:
        cpu = min(os.sched_getaffinity(0))
        os.sched_setaffinity(0, {cpu})
        return cpu
    except (AttributeError, OSError):
        return None


def accuracy(pipe: VisionPipeline, frames: list) -> dict:
    """Accuracy of one configuration over the sequence (in order: tracking as live)."""
    ious, errs, ident = [], [], []
    for k, (img, truth) in enumerate(frames):
        res = pipe.process(img, k * 8_928_571)
        if truth.has_contact:
            ious.append(polygon_iou(res.contour_px, truth.contour_px) if res.contour.valid else 0.0)
        found = res.state != DOT_LOST
        ids = res.dot_ids[found]
        e = np.hypot(*(res.dot_px[found] - truth.dot_px[ids]).T)
        vis = truth.dot_visible[ids]
        errs.append(e[vis])
        ident.append(np.count_nonzero(vis & (e < 1.0)) / max(int(truth.dot_visible.sum()), 1))
    err = np.concatenate(errs) if errs else np.zeros(0)
    return {"iou": float(np.mean(ious)) if ious else float("nan"),
            "err_px": float(np.median(err)) if err.size else float("nan"),
            "identified": float(np.mean(ident))}


def measure_all(cfgs: list[VisionConfig], frames: list, rounds: int) -> list[dict]:
    """Accuracy, then per-frame times in interleaved rounds (every configuration sees the same
    machine load: the figures are comparable even on a shared machine)."""
    pipes = [VisionPipeline(config=c) for c in cfgs]
    out = [accuracy(p, frames) for p in pipes]
    times: list[list[float]] = [[] for _ in cfgs]
    k = len(frames)
    for _ in range(rounds):
        for p, t in zip(pipes, times):
            for img, _ in frames:
                t0 = time.perf_counter()
                p.process(img, k * 8_928_571)
                t.append(time.perf_counter() - t0)
                k += 1
    for o, t in zip(out, times):
        ms = float(np.median(t) * 1e3)
        o.update(ms=ms, fps=1e3 / ms, p99_ms=float(np.percentile(t, 99) * 1e3), frames=len(t))
    return out


def step_breakdown(cfgs: list[VisionConfig], frames: list, rounds: int) -> list[dict[str, float]]:
    """ms of each step of :meth:`VisionPipeline.process`: per frame the best of the rounds
    (preemption on the shared machine only adds time), mean over the frames."""
    pipes = [VisionPipeline(config=c) for c in cfgs]
    best = [np.full((len(frames), len(STEPS)), np.inf) for _ in cfgs]
    k = 0
    for r in range(rounds + 1):          # round 0 warms up (numba loading)
        for p, b in zip(pipes, best):
            p.reset()
            for i, (img, _) in enumerate(frames):
                p.step_s = dict.fromkeys(STEPS, 0.0)
                p.process(img, k * 8_928_571)
                k += 1
                if r:
                    b[i] = np.minimum(b[i], [p.step_s[s] for s in STEPS])
    return [{s: 1e3 * float(b[:, j].mean()) for j, s in enumerate(STEPS)} for b in best]


def _config(ds: int, roi: bool, sub: str) -> VisionConfig:
    return VisionConfig(contour=ContourConfig(downsample=ds), dots=DotConfig(subpixel=sub), use_roi=roi)


# ----------------------------------------------------------------------------- DDS
def dds_subscriber(expect: int, timeout_s: float) -> int:
    """Child process: count /camera/image_raw frames, latency from stamps; prints a JSON line."""
    import rclpy
    from rclpy.node import Node
    from sensor_msgs.msg import Image

    from shoe_floor_ros.ros.qos import for_topic

    rclpy.init()
    node = Node("vision_dds_bench_sub")
    got: list[float] = []
    stamps: set[int] = set()
    bad = [0]

    def on_image(msg: Image) -> None:
        now = time.time_ns()
        st = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
        data = np.frombuffer(msg.data, np.uint8)
        if data.size != msg.height * msg.step:
            bad[0] += 1
        stamps.add(st)
        got.append((now - st) * 1e-6)

    node.create_subscription(Image, "/camera/image_raw", on_image, for_topic("/camera/image_raw"))
    print("[dds_sub] ready", flush=True)
    deadline = time.monotonic() + timeout_s
    last_n, last_t = 0, time.monotonic()
    while rclpy.ok() and len(got) < expect and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
        if len(got) != last_n:
            last_n, last_t = len(got), time.monotonic()
        elif last_n and time.monotonic() - last_t > 1.5:
            break   # stream ended
    lat = np.array(got) if got else np.zeros(1)
    print(json.dumps({"received": len(got), "unique": len(stamps), "bad": bad[0],
                      "latency_ms_median": float(np.median(lat)),
                      "latency_ms_p99": float(np.percentile(lat, 99))}), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


def run_dds(frame_dir: Path, seconds: float, profile: str | None, timeout_s: float = 30.0) -> dict:
    """Publisher (camera_source) + subscriber processes at 112 Hz; loss = 1 - received/published."""
    n = round(seconds * FRAME_HZ)
    env = dict(os.environ)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env["FASTRTPS_DEFAULT_PROFILES_FILE"] = profile or ""
    if profile is None:   # baseline: Fast DDS defaults (512 KiB shared-memory segments)
        tmp = frame_dir / "fastdds_default.xml"
        tmp.write_text('<?xml version="1.0" encoding="UTF-8" ?>\n<dds xmlns="http://www.eprosima.com/'
                       'XMLSchemas/fastRTPS_Profiles"><profiles><participant profile_name="d" '
                       'is_default_profile="true"><rtps/></participant></profiles></dds>\n')
        env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(tmp)
    sub = subprocess.Popen([sys.executable, "-m", "shoe_floor_ros.bench.vision", "--dds-subscriber",
                            "--expect", str(n), "--timeout", str(timeout_s)], env=env,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert sub.stdout is not None
    line = sub.stdout.readline()
    if "ready" not in line:
        sub.kill()
        raise RuntimeError(f"DDS subscriber did not start: {line}")
    pub = subprocess.Popen([sys.executable, "-m", "shoe_floor_ros.nodes.camera_source", "--ros-args",
                            "-p", f"source:={frame_dir}", "-p", f"rate_hz:={FRAME_HZ}",
                            "-p", f"max_frames:={n}", "-p", "wait_subscribers:=1"],
                           env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        out, _ = sub.communicate(timeout=timeout_s + 10)
        pub_out, _ = pub.communicate(timeout=10)
    finally:
        for proc in (sub, pub):
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    res = json.loads([ln for ln in out.splitlines() if ln.startswith("{")][-1])
    published = [ln for ln in pub_out.splitlines() if "published" in ln]
    res["published"] = int(published[-1].split("published")[1].split()[0]) if published else n
    res["loss"] = 1.0 - res["unique"] / max(res["published"], 1)
    return res


def write_frames(frames: list, folder: Path, k: int = 8) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for i, (img, _) in enumerate(frames[:k]):
        cv2.imwrite(str(folder / f"frame_{i:03d}.png"), img)


# ----------------------------------------------------------------------------- main
def main(argv: list[str] | None = None, prog: str = "shoe-floor bench vision") -> int:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0])
    ap.add_argument("--frames", type=int, default=24, help="rendered walking frames")
    ap.add_argument("--rounds", type=int, default=4, help="timing rounds over all frames")
    ap.add_argument("--dds-seconds", type=float, default=2.0, help="DDS stream length [s]")
    ap.add_argument("--no-dds", action="store_true")
    ap.add_argument("--no-sweep", action="store_true")
    ap.add_argument("--dds-subscriber", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--expect", type=int, default=0, help=argparse.SUPPRESS)
    ap.add_argument("--timeout", type=float, default=30.0, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.dds_subscriber:
        return dds_subscriber(a.expect, a.timeout)

    frames = walking_frames(a.frames)
    cpu = _pin_one_core()
    cv2.setNumThreads(1)
    print(f"vision bench: {len(frames)} rendered 1024x1024 mono8 frames, pinned to cpu {cpu}, "
          f"OpenCV threads {cv2.getNumThreads()}")
    keys = [] if a.no_sweep else [(ds, roi, sub) for ds in (1, 2, 4) for roi in (False, True)
                                  for sub in ("binary", "weighted", "moments")]
    reference = VisionConfig(dots=DotConfig(use_numba=False))
    res = measure_all([VisionConfig(), _config(1, False, "moments"), reference]
                      + [_config(*key) for key in keys], frames, a.rounds)
    default, baseline, numpy_ref = res[0], res[1], res[2]
    rows = list(zip(keys, res[3:]))
    harsh_frames = walking_sequence(max(a.frames // 3, 4), seed=100, noise_std=8.0,
                                    blur_sigma_px=1.5, lighting_amplitude=0.3)
    harsh = measure_all([VisionConfig()], harsh_frames, a.rounds)[0]
    print(f"\n{'downsample':>10} {'roi':>5} {'subpixel':>9} {'ms/frame':>9} {'p99 ms':>7} "
          f"{'fps':>7} {'IoU':>7} {'err px':>7} {'ident %':>8}")
    for (ds, roi, sub), m in [(("2*", "on*", "weighted*"), default), ((1, "off", "moments"), baseline),
                              *rows]:
        roi_s = roi if isinstance(roi, str) else ("on" if roi else "off")
        print(f"{ds!s:>10} {roi_s:>5} {sub:>9} {m['ms']:9.2f} {m['p99_ms']:7.2f} {m['fps']:7.0f} "
              f"{m['iou']:7.4f} {m['err_px']:7.3f} {100 * m['identified']:8.2f}")
    m = harsh
    print(f"{'2':>10} {'on':>5} {'weighted':>9} {m['ms']:9.2f} {m['p99_ms']:7.2f} {m['fps']:7.0f} "
          f"{m['iou']:7.4f} {m['err_px']:7.3f} {100 * m['identified']:8.2f}   harsh: noise 8, "
          "blur 1.5 px, lighting +-30 %")
    m = numpy_ref
    print(f"{'2':>10} {'on':>5} {'weighted':>9} {m['ms']:9.2f} {m['p99_ms']:7.2f} {m['fps']:7.0f} "
          f"{m['iou']:7.4f} {m['err_px']:7.3f} {100 * m['identified']:8.2f}   default with the "
          "NumPy references of its numba loops")
    print("(* = default configuration; second row = baseline)")
    steps = step_breakdown([VisionConfig(), reference], frames, a.rounds)
    print(f"\n{'ms/frame (best of rounds)':<34}" + "".join(f"{s:>13}" for s in STEPS) + f"{'total':>9}")
    for name, st in (("default (numba loops)", steps[0]), ("default, NumPy references", steps[1])):
        print(f"{name:<34}" + "".join(f"{st[s]:13.3f}" for s in STEPS)
              + f"{sum(st.values()):9.3f}")
    print(f"\nfps on one core: {default['fps']:.0f} (needs {FRAME_HZ:.0f}: margin "
          f"{default['fps'] / FRAME_HZ:.2f}x, target 2x); baseline {baseline['fps']:.0f} fps, "
          f"speed-up {default['fps'] / baseline['fps']:.2f}x; NumPy references "
          f"{numpy_ref['ms']:.2f} ms/frame (numba loops {numpy_ref['ms'] / default['ms']:.2f}x)")
    dds: dict = {}
    dds_base: dict = {}
    if not a.no_dds:
        os.sched_setaffinity(0, os.sched_getaffinity(0) | set(range(os.cpu_count() or 1)))
        from shoe_floor_ros.ros.fastdds_profile import profile_path

        with tempfile.TemporaryDirectory() as td:
            write_frames(frames, Path(td))
            dds = run_dds(Path(td), a.dds_seconds, str(profile_path()))
            dds_base = run_dds(Path(td), a.dds_seconds, None)
        print(f"\n{'DDS 112 Hz, 1 MiB frames':<34} {'published':>9} {'received':>9} {'loss':>7} "
              f"{'lat med ms':>10} {'lat p99 ms':>10}")
        for name, r in (("16 MiB SHM profile", dds), ("default Fast DDS (baseline)", dds_base)):
            print(f"{name:<34} {r['published']:9d} {r['unique']:9d} {100 * r['loss']:6.1f}% "
                  f"{r['latency_ms_median']:10.2f} {r['latency_ms_p99']:10.2f}")
    out = {"fps_1core": round(default["fps"], 1), "ms_per_frame": round(default["ms"], 3),
           "p99_ms_per_frame": round(default["p99_ms"], 3),
           "margin_vs_112fps": round(default["fps"] / FRAME_HZ, 2),
           "contour_iou": round(default["iou"], 4), "dot_error_px_median": round(default["err_px"], 4),
           "dots_identified": round(default["identified"], 4),
           "baseline_fps_1core": round(baseline["fps"], 1),
           "speedup_vs_baseline": round(default["fps"] / baseline["fps"], 2),
           "ms_per_frame_numpy_references": round(numpy_ref["ms"], 3),
           "speedup_vs_numpy_references": round(numpy_ref["ms"] / default["ms"], 3),
           "numpy_references_dot_error_px_median": round(numpy_ref["err_px"], 4),
           "ms_per_step": {s: round(steps[0][s], 3) for s in STEPS},
           "ms_per_step_numpy_references": {s: round(steps[1][s], 3) for s in STEPS},
           "harsh_fps_1core": round(harsh["fps"], 1), "harsh_contour_iou": round(harsh["iou"], 4),
           "harsh_dot_error_px_median": round(harsh["err_px"], 4),
           "harsh_dots_identified": round(harsh["identified"], 4),
           "dds_loss_112hz": round(dds["loss"], 4) if dds else None,
           "dds_latency_ms_median": round(dds["latency_ms_median"], 3) if dds else None,
           "dds_loss_112hz_default_profile": round(dds_base["loss"], 4) if dds_base else None}
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
