"""The threaded offline pipeline (offline/threaded.py, ``Pipeline.run_bag(threads=N)``) gives
exactly the serial run's files and summary on every committed bag (timing fields aside); a stage
raising in a worker thread is one error naming the stage, and nothing hangs."""

from __future__ import annotations

import csv
import io
import json
import sys
import threading
from pathlib import Path
from typing import Any

import pytest
from _pressure_bag import stance_cases, write_stance_bag

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.config import load_params_file
from shoe_floor_ros.offline import threaded
from shoe_floor_ros.offline.floor import resolve
from shoe_floor_ros.offline.pipeline import Envelope, Pipeline, Stage
from shoe_floor_ros.offline.stages import build_stages
from shoe_floor_ros.offline.threaded import StageError

ROOT = Path(__file__).resolve().parents[1]
BAGS = sorted(p for p in (ROOT / "bags").iterdir() if (p / "metadata.yaml").exists())
CAMERA_BAG = ROOT / "bags" / "delayed_slip_soap"
FEET = ["left", "right"]
#: wall-time figures, different in every run (serial ones too)
TIMING = {"solve_ms", "process_ms", "ms_per_frame", "solve_ms_mean", "mean_process_ms", "report"}


class Spy(Stage):
    """Last stage, on every bag topic and every output: what it got in which order, and the
    threads it ran in (a threaded run must not run it in the caller's)."""

    name = "spy"

    def __init__(self, inputs: tuple[str, ...]) -> None:
        super().__init__()
        self.inputs = inputs
        self.got: list[tuple[str, int]] = []
        self.seen: set[str] = set()

    def on_message(self, env: Envelope) -> None:
        self.got.append((env.topic, env.log_time_ns))
        self.seen.add(threading.current_thread().name)


def _params(bag: Path) -> dict[str, dict[str, Any]]:
    cfg = load_params_file(ROOT / "config" / "graph.yaml")
    return resolve(None, bag, cfg, None, FEET).params_for(cfg, FEET)


def _strip(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _strip(v) for k, v in obj.items() if k not in TIMING}
    if isinstance(obj, list):
        return [_strip(v) for v in obj]
    return obj


def _csv(path: Path) -> list[list[str]]:
    rows = list(csv.reader(io.StringIO(path.read_text())))
    keep = [i for i, c in enumerate(rows[0]) if c not in TIMING] if rows else []
    return [[r[i] for i in keep] for r in rows]


def _analyze(bag: Path, out: Path, threads: int) -> tuple[dict[str, Any], dict[str, Any], set[str]]:
    """(CSV files + the last stage's input sequence, summary, threads the last stage ran in
    before ``finish``) of the full analysis of ``bag``."""
    stages = build_stages(_params(bag), FEET)
    with BagReader(bag) as r:
        topics = set(r.topics)
    spy = Spy(tuple(sorted(topics | {t for st in stages for t in st.outputs})))
    pipe = Pipeline([*stages, spy])
    n = pipe.run_bag(bag, progress=False, threads=threads)
    seen = set(spy.seen)                                    # finish runs in the caller's thread
    summary = json.loads(json.dumps(pipe.finish(out), default=str))
    files = {p.name: _csv(p) for p in sorted(out.glob("*.csv"))}
    files["spy order"] = spy.got                            # what the last stage got, in order
    return files, {"messages": n, **_strip(summary)}, seen


@pytest.fixture(scope="module")
def serial(tmp_path_factory: pytest.TempPathFactory) -> Any:
    """The serial analysis of a bag, once per bag."""
    done: dict[Path, tuple[dict[str, Any], dict[str, Any], set[str]]] = {}

    def get(bag: Path) -> tuple[dict[str, Any], dict[str, Any], set[str]]:
        if bag not in done:
            done[bag] = _analyze(bag, tmp_path_factory.mktemp(f"serial_{bag.name}"), 1)
        return done[bag]
    return get


CASES = [(b, 2) for b in BAGS] + [(CAMERA_BAG, 4)]   # 4: the vision stage in a thread of its own


@pytest.mark.parametrize(("bag", "threads"), CASES, ids=[f"{b.name}-{n}" for b, n in CASES])
def test_threaded_equals_serial_on_every_bag(bag: Path, threads: int, serial: Any,
                                             tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(threaded, "MIN_GAIN", 1.0)          # a split even where it cannot pay
    files1, summary1, seen1 = serial(bag)
    stages = build_stages(_params(bag), FEET)
    with BagReader(bag) as r:
        groups = Pipeline(stages).plan(threads, dict(r.message_counts))
    assert len(groups) == threads
    if threads == 4:
        assert any(stages[lo].name == "vision" for lo, _ in groups)
    files2, summary2, seen2 = _analyze(bag, tmp_path, threads)
    assert seen1 == {threading.current_thread().name}
    assert seen2 and threading.current_thread().name not in seen2     # it did run in workers
    assert {"alerts.csv", "steps.csv", "pressure_left.csv", "friction_left.csv"} <= set(files1)
    if bag == CAMERA_BAG:
        assert len(files1["vision_left.csv"]) > 10
    assert files1.keys() == files2.keys()
    for name in files1:
        assert files1[name] == files2[name], name
    assert summary1 == summary2


class Boom(Stage):
    """Raises on its ``after``-th input."""

    def __init__(self, name: str, inputs: tuple[str, ...], after: int) -> None:
        super().__init__()
        self.name, self.inputs, self.after, self.n = name, inputs, after, 0

    def on_message(self, env: Envelope) -> None:
        self.n += 1
        if self.n == self.after:
            raise ZeroDivisionError("boom")


def _offline_threads() -> list[threading.Thread]:
    return [t for t in threading.enumerate() if t.name.startswith("offline-")]


@pytest.mark.parametrize("where", ["first", "last"])
def test_stage_error_in_a_worker_names_the_stage_and_nothing_hangs(
        where: str, monkeypatch: pytest.MonkeyPatch) -> None:
    # tiny queues: the feed and the workers before the failing one are blocked on full queues
    monkeypatch.setattr(threaded, "CHUNK", 1)
    monkeypatch.setattr(threaded, "QUEUE_CHUNKS", 1)
    stages = build_stages(_params(CAMERA_BAG), ["left"], ["rcof", "pressure", "slip"])
    boom = Boom("boom", ("/left/ft/total_wrench",) if where == "first" else
                ("/left/friction/field",), after=5)
    pipe = Pipeline([stages[0], boom, *stages[1:]] if where == "first" else [*stages, boom])
    groups = pipe.plan(3)
    assert len(groups) == 3
    failed: list[BaseException] = []
    switch = sys.getswitchinterval()

    def run() -> None:
        try:
            pipe.run_bag(CAMERA_BAG, progress=False, threads=3)
        except BaseException as exc:  # noqa: BLE001 - looked at below
            failed.append(exc)

    t = threading.Thread(target=run)
    t.start()
    t.join(60)
    assert not t.is_alive(), "the threaded run hung after a stage error"
    assert len(failed) == 1 and isinstance(failed[0], StageError), failed
    err = failed[0]
    assert err.stage == "boom" and "'boom'" in str(err) and "ZeroDivisionError: boom" in str(err)
    assert isinstance(err.__cause__, ZeroDivisionError)
    assert not _offline_threads()
    assert boom.n == 5                                      # nothing after the failure
    assert sys.getswitchinterval() == switch                # restored after the failed run
    pipe.finish(None)                                       # the pipeline is serial again


def test_plan_balances_and_stays_serial_where_a_split_cannot_pay() -> None:
    stages = build_stages(_params(CAMERA_BAG), ["left"], ["rcof", "vision", "pressure", "slip"])
    names = [st.name for st in stages]
    with BagReader(CAMERA_BAG) as r:
        counts = dict(r.message_counts)
    sensors = {t: n for t, n in counts.items() if not t.startswith("/camera/")}
    pipe = Pipeline(stages)
    # no camera: pressure and slip, the two heavy stages, in a thread each
    assert [names[lo] for lo, _ in pipe.plan(2, sensors)] == ["rcof_left", "slip_left"]
    # camera: the vision stage carries most of the work, a split would not gain MIN_GAIN
    assert pipe.plan(2, counts) == [(0, len(stages))]
    assert pipe.plan(1, sensors) == [(0, len(stages))]


def test_feed_error_stops_the_workers(tmp_path: Path) -> None:
    """An error of the feed (the caller's thread) is re-raised as it is, workers stopped."""
    stages = build_stages(_params(CAMERA_BAG), ["left"], ["rcof", "pressure", "slip"])
    pipe = Pipeline(stages)

    def chunks() -> Any:
        with BagReader(CAMERA_BAG) as r:
            msgs = list(r.messages(["/left/ft/total_wrench"]))
            yield [Envelope(m.topic, m.log_time_ns, r.decode(m)) for m in msgs[:10]]
        raise OSError("disk went away")

    with pytest.raises(OSError, match="disk went away"):
        pipe.run_chunks(chunks(), threads=2)
    assert not _offline_threads()


def test_malformed_messages_counted_and_dropped_alike(tmp_path: Path) -> None:
    bag = tmp_path / "bad"
    write_stance_bag(bag, stance_cases(30), malformed_psecr=(4, 11), nan_total=(7,))
    params = load_params_file(ROOT / "config" / "graph.yaml")
    out = []
    for threads in (1, 2):
        pipe = Pipeline(build_stages(params, ["left"], ["rcof", "pressure", "slip"]))
        assert len(pipe.plan(threads)) == threads
        n = pipe.run_bag(bag, progress=False, threads=threads)
        assert bool(pipe.thread_cpu_s) == (threads > 1)     # it ran threaded
        out.append((n, _strip(json.loads(json.dumps(pipe.finish(None), default=str)))))
    assert out[0] == out[1]
    assert out[0][1]["pressure_left"]["malformed"] == 2
