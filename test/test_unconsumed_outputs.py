"""An output no later stage consumes is only recorded, never handed over nor built as a message
(``offline/processor_stage.py``): skipping it changes nothing. On every committed bag the
analysis stages (no report stage, so ``friction/field``, ``rcof/state``, ... have no consumer)
give the same files and summary as the same stages with a last stage consuming every output."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from test_threaded_pipeline import BAGS, FEET, Spy, _csv, _params, _strip

from shoe_floor_ros.offline.pipeline import Pipeline
from shoe_floor_ros.offline.processor_stage import ProcessorStage
from shoe_floor_ros.offline.stages import build_stages

ANALYSIS = ["rcof", "vision", "pressure", "slip"]


def _run(bag: Path, out: Path, spy: bool) -> tuple[dict[str, Any], dict[str, Any], set[str]]:
    """(files, summary, outputs skipped as unconsumed) of the analysis of ``bag``."""
    stages = build_stages(_params(bag), FEET, ANALYSIS)
    extra = [Spy(tuple(sorted(t for st in stages for t in st.outputs)))] if spy else []
    pipe = Pipeline([*stages, *extra])
    pipe.run_bag(bag, progress=False, threads=1)
    skipped = {t for st in stages if isinstance(st, ProcessorStage)
               for t, consumed in st._consumed.items() if not consumed}
    summary = json.loads(json.dumps(pipe.finish(out), default=str))
    summary.pop("spy", None)
    return {p.name: _csv(p) for p in sorted(out.glob("*.csv"))}, _strip(summary), skipped


@pytest.mark.parametrize("bag", BAGS, ids=lambda b: b.name)
def test_skipping_unconsumed_outputs_changes_nothing(bag: Path, tmp_path: Path) -> None:
    files, summary, skipped = _run(bag, tmp_path / "skip", spy=False)
    files_all, summary_all, skipped_all = _run(bag, tmp_path / "all", spy=True)
    assert skipped, "no output was skipped: the test would not test the skip"
    assert not skipped_all, f"consumed by the spy, yet skipped: {skipped_all}"
    assert files.keys() == files_all.keys() and files, sorted(files)
    for name in files:
        assert files[name] == files_all[name], name
    assert summary == summary_all
