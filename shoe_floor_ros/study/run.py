"""Run a study's trials on ``dask.distributed``: one task per trial, results into the manifest.

The cluster is a :class:`~distributed.LocalCluster` on loopback sized to the machine (one worker
process per usable core, one thread each: each trial's analysis runs serially, ``threads=1``, the
cores go to the trials) or, with ``scheduler``, an existing cluster
(``dask scheduler`` / ``dask worker tcp://HOST:8786`` on hosts that have this package installed).

Failure handling:

- a trial whose analysis raises (corrupt bag, unreadable lab file, bad values) is caught in the
  task: it comes back as ``failed`` with the error and the others go on;
- a worker that dies (killed, out of memory) loses its running task; the scheduler reruns it on
  another worker (the nanny of a local cluster restarts the dead one). A task that has been on
  ``distributed.scheduler.allowed-failures`` (default 3) dying workers is given up as failed
  (``KilledWorker``): one poisonous input cannot take the study down.
"""

from __future__ import annotations

import logging
import os
import socket
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from shoe_floor_ros.study.inputs import Trial, config_hash, input_hash
from shoe_floor_ros.study.manifest import Entry, Manifest


def machine_workers() -> int:
    """Usable cores of this process (affinity mask), at least 1."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # pragma: no cover - not Linux
        return max(os.cpu_count() or 1, 1)


@contextmanager
def open_client(scheduler: str | None = None, workers: int | None = None) -> Iterator[Any]:
    """A ``distributed.Client``: of a new local cluster, or connected to ``scheduler``."""
    from dask.distributed import Client, LocalCluster

    if scheduler:
        with Client(scheduler, timeout="20s") as client:
            if workers:
                client.wait_for_workers(workers, timeout=60)
            yield client
        return
    with LocalCluster(n_workers=workers or machine_workers(), threads_per_worker=1, processes=True,
                      host="127.0.0.1", scheduler_port=0, dashboard_address=None,
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        yield client


def run_trial(path: str, out_dir: str, config: dict[str, dict[str, Any]], floor: str | None,
              feet: tuple[str, ...]) -> dict[str, Any]:
    """The task: one trial through :func:`analyze_trial`; an analysis error is a ``failed`` result."""
    from shoe_floor_ros.offline.analyze_trial import analyze_trial

    where = f"{socket.gethostname()}:{os.getpid()}"
    try:
        res = analyze_trial(path, out_dir, config, floor, feet, threads=1)  # a worker per core
    except Exception as exc:  # noqa: BLE001 - any analysis error is this trial's result
        return {"status": "failed", "error": f"{type(exc).__name__}: {exc}", "worker": where}
    return {"status": "ok", "result": asdict(res), "worker": where}


@dataclass
class Outcome:
    """One trial of the study: its status, error and (when ok) its result as a dict."""

    trial: Trial
    status: str                 # ok / failed
    error: str
    cached: bool                # skipped: done before with the same input and config
    result: dict[str, Any] | None


def hashes(trials: list[Trial], threads: int = 4) -> list[str]:
    with ThreadPoolExecutor(threads) as pool:   # hashlib releases the GIL on large buffers
        return list(pool.map(input_hash, trials))


@dataclass
class Plan:
    """What a study has to do: the trials done before (skipped) and the ones to analyse."""

    manifest: Manifest
    config_hash: str
    cached: dict[str, Outcome]
    todo: list[tuple[Trial, str]]           # (trial, input hash)


def plan_study(trials: list[Trial], out_dir: Path, config: dict[str, dict[str, Any]],
               floor: str | None, feet: tuple[str, ...], force: bool = False) -> Plan:
    manifest = Manifest(out_dir)
    chash = config_hash(config, floor, feet)
    cached: dict[str, Outcome] = {}
    todo: list[tuple[Trial, str]] = []
    for t, ihash in zip(trials, hashes(trials), strict=True):
        prev = None if force else manifest.done(t.trial_id, ihash, chash)
        if prev is not None:
            cached[t.trial_id] = Outcome(t, "ok", "", True, prev)
        else:
            todo.append((t, ihash))
    return Plan(manifest, chash, cached, todo)


def run_study(client: Any, trials: list[Trial], out_dir: Path, config: dict[str, dict[str, Any]],
              floor: str | None, feet: tuple[str, ...], force: bool = False,
              progress: bool = True, plan: Plan | None = None) -> list[Outcome]:
    """Analyse every trial not already done (manifest), return all outcomes in ``trials`` order.
    ``client`` may be None when ``plan`` has nothing to do."""
    from dask.distributed import as_completed
    from tqdm import tqdm

    plan = plan or plan_study(trials, out_dir, config, floor, feet, force)
    manifest, chash, outcomes = plan.manifest, plan.config_hash, dict(plan.cached)
    futures = {}
    for t, ihash in plan.todo:
        fut = client.submit(run_trial, str(t.path), str(out_dir / "trials" / t.trial_id), config,
                            floor, feet, key=f"trial-{t.trial_id}-{ihash[:12]}-{chash[:8]}", pure=False)
        futures[fut] = (t, ihash)
    bar = tqdm(total=len(futures), desc="study", unit="trial", disable=not progress)
    for fut in as_completed(list(futures)) if futures else ():
        t, ihash = futures[fut]
        if fut.status == "error":       # the task itself failed: its workers kept dying
            exc = fut.exception()
            got: dict[str, Any] = {"status": "failed", "error": f"{type(exc).__name__}: {exc}"}
        else:
            got = fut.result()
        fut.release()
        res = got.get("result")
        entry = Entry(input=str(t.path), input_hash=ihash, config_hash=chash, status=got["status"],
                      error=got.get("error", ""), elapsed_s=float((res or {}).get("elapsed_s", 0.0)),
                      worker=got.get("worker", ""))
        manifest.record(t.trial_id, entry, res)
        outcomes[t.trial_id] = Outcome(t, got["status"], entry.error, False, res)
        bar.update(1)
        if entry.error:
            bar.write(f"  {t.trial_id}: FAILED: {entry.error}")
    bar.close()
    return [outcomes[t.trial_id] for t in trials]
