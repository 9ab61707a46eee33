"""Synchronisation policy of the pressure estimator (core/pressure/sync.py, docs/pressure.md) and
the offline stage over a real MCAP bag, which runs the same core as the node."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from _pressure_bag import PERIOD_NS, T0_NS, stance_cases, write_stance_bag

from shoe_floor_ros.core.pressure.stream import FootPressure, PressureStreamConfig, Wrench3
from shoe_floor_ros.core.pressure.sync import StampSync, SyncConfig
from shoe_floor_ros.msgconv.pressure import field_from_msg, params_from_msg
from shoe_floor_ros.offline.pipeline import Pipeline
from shoe_floor_ros.offline.stages.pressure import build

MS = 1_000_000


def feed_partners(s: StampSync, t: int, skip: tuple[str, ...] = ()) -> list:
    out = []
    for k in ("total", "fore", "hind"):
        if k not in skip:
            out += s.add(k, t, k)
    return out


def test_psecr_first_then_partners_within_window() -> None:
    s = StampSync()
    assert s.add_psecr(T0_NS, "p0") == []
    assert s.pending == 1
    out = feed_partners(s, T0_NS + 2 * MS)           # 2 ms off: inside the 4 ms window
    assert len(out) == 1 and out[0].psecr == "p0" and out[0].stamp_ns == T0_NS
    assert set(out[0].partners) == {"total", "fore", "hind"} and out[0].contour is None


def test_partners_first_then_psecr_and_nearest_is_used() -> None:
    s = StampSync()
    s.add("total", T0_NS - 3 * MS, "far")
    s.add("total", T0_NS + 1 * MS, "near")
    s.add("fore", T0_NS, "f")
    s.add("hind", T0_NS, "h")
    out = s.add_psecr(T0_NS, "p")
    assert len(out) == 1 and out[0].partners["total"] == "near"


def test_lost_partner_gives_up_the_frame_once_a_newer_partner_arrives() -> None:
    s = StampSync()
    s.add_psecr(T0_NS, "p0")
    feed_partners(s, T0_NS, skip=("total",))
    assert s.pending == 1                                   # still waiting for its total wrench
    s.add_psecr(T0_NS + PERIOD_NS, "p1")
    feed_partners(s, T0_NS + PERIOD_NS, skip=("total",))
    out = s.add("total", T0_NS + PERIOD_NS, "t1")          # newer than p0 + window: p0 is lost
    assert [m.psecr for m in out] == ["p1"]
    assert s.counters.unmatched == 1 and s.counters.matched == 1


def test_late_psecr_frame_is_dropped_and_counted() -> None:
    s = StampSync()
    s.add_psecr(T0_NS + PERIOD_NS, "p1")
    feed_partners(s, T0_NS + PERIOD_NS)
    assert s.add_psecr(T0_NS, "p0-late") == []
    assert s.counters.late == 1 and s.pending == 0


def test_out_of_order_partner_still_completes_a_waiting_frame() -> None:
    s = StampSync()
    s.add_psecr(T0_NS, "p0")
    s.add("fore", T0_NS, "f")
    s.add("hind", T0_NS, "h")
    s.add("total", T0_NS + 50 * MS, "newer")  # a newer total first ... (p0 is then lost)
    assert s.counters.unmatched == 1
    s2 = StampSync()
    s2.add_psecr(T0_NS, "p0")
    s2.add("fore", T0_NS, "f")
    out = s2.add("total", T0_NS, "t")          # hind still missing: waits
    assert out == [] and s2.pending == 1
    assert len(s2.add("hind", T0_NS - MS, "h")) == 1


def test_pending_queue_is_bounded() -> None:
    s = StampSync(SyncConfig(max_pending=3))
    for i in range(5):
        s.add_psecr(T0_NS + i * PERIOD_NS, i)
    assert s.pending == 3 and s.counters.overflow == 2


def test_contour_age_policy() -> None:
    s = StampSync(SyncConfig(contour_max_age_s=0.02))
    s.add("contour", T0_NS - 30 * MS, "old")
    s.add_psecr(T0_NS, "p0")
    assert feed_partners(s, T0_NS)[0].contour is None              # older than 20 ms
    s.add("contour", T0_NS + PERIOD_NS - 5 * MS, "fresh")
    s.add("contour", T0_NS + PERIOD_NS + 30 * MS, "future")
    s.add_psecr(T0_NS + PERIOD_NS, "p1")
    assert feed_partners(s, T0_NS + PERIOD_NS)[0].contour == "fresh"


def test_foot_pressure_uses_stance_contour_without_vision() -> None:
    cases = stance_cases(5)
    fp = FootPressure(PressureStreamConfig())
    outs = []
    for i, c in enumerate(cases):
        t = T0_NS + i * PERIOD_NS
        outs += fp.add_psecr(t, c.psecr)
        f = c.forces
        outs += fp.add_wrench("total", t, Wrench3(f.normal_force_n, f.moment_x_nm, f.moment_y_nm))
        outs += fp.add_wrench("fore", t, Wrench3(f.toe_force_n))
        outs += fp.add_wrench("hind", t, Wrench3(f.heel_force_n))
    assert len(outs) == 5
    assert all(e.valid and e.contour_source == 1 for _, e in outs)     # STANCE_MODEL
    for (_, e), c in zip(outs, cases):
        assert abs(e.total_force_n - c.forces.normal_force_n) <= 1e-9 * c.forces.normal_force_n


def test_offline_stage_over_a_bag(tmp_path: Path) -> None:
    cases = stance_cases(12)
    bag = tmp_path / "in"
    stamps = write_stance_bag(bag, cases, drop_total=(4,))
    stages = build({}, ["left"])
    got: list = []

    class Sink:                                         # a downstream stage (like slip)
        name = "sink"
        inputs = ("/left/pressure/field",)
        outputs = ()

        def bind(self, bus): ...

        def on_message(self, env):
            got.append(env.payload)

        def finish(self, out_dir):
            return {}

    pipe = Pipeline([*stages, Sink()])
    n = pipe.run_bag(bag, progress=False)
    assert n == 12 * 4 - 1
    summary = pipe.finish(tmp_path / "out")
    assert len(got) == 11                                # frame 4 has no total wrench: unmatched
    s = summary["pressure_left"]
    assert s["unmatched"] == 1 and s["fields"] == 11 and s["valid"] == 11
    want = [t for i, t in enumerate(stamps) if i != 4]
    assert [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in got] == want
    for m, c in zip(got, [c for i, c in enumerate(cases) if i != 4]):
        f = field_from_msg(m)
        fz = c.forces.normal_force_n
        assert m.valid and np.all(np.isfinite(f.values))
        assert abs(float(np.sum(f.values[f.mask])) * f.grid.cell_area_m2 - fz) <= 1e-9 * fz
        assert m.total_force_n == pytest.approx(fz, rel=1e-9)
        assert params_from_msg(m).legendre_coefficients.shape[1] == m.legendre_order + 1
    csv = (tmp_path / "out" / "pressure_left.csv").read_text().splitlines()
    assert len(csv) == 12 and csv[0].startswith("t_s,valid")


@pytest.mark.parametrize("partners_first", [True, False])
def test_stamps_that_jump_back_restart_matching(partners_first: bool) -> None:
    """A replay looped / a device reconnected: stamps 10 s behind what the rings hold. Without a
    restart, the sorted rings (full of newer stamps) would drop every new sample as their lowest
    key and the in-order check would call every new frame late, for good."""
    from shoe_floor_ros.core.interfaces import StampedWrench
    from shoe_floor_ros.core.pairing import StampPairer

    s = StampSync(SyncConfig(buffer_depth=8))
    pairer: StampPairer[str] = StampPairer(history=8)
    for k in range(20):                                     # fills every ring
        t = T0_NS + k * PERIOD_NS
        feed_partners(s, t)
        s.add_psecr(t, f"a{k}")
        pairer.add_item(t, f"a{k}")
        pairer.add_wrench(StampedWrench(t, 0.0, 0.0, 600.0))
    got, paired = [], []
    for k in range(5):
        t = T0_NS - 10_000 * MS + k * PERIOD_NS
        w = StampedWrench(t, 0.0, 0.0, 600.0)
        if partners_first:
            got += feed_partners(s, t) + s.add_psecr(t, f"b{k}")
            paired += pairer.add_wrench(w) + pairer.add_item(t, f"b{k}")
        else:
            got += s.add_psecr(t, f"b{k}") + feed_partners(s, t)
            paired += pairer.add_item(t, f"b{k}") + pairer.add_wrench(w)
    assert [m.psecr for m in got] == [f"b{k}" for k in range(5)]
    assert [item for _, item, _ in paired] == [f"b{k}" for k in range(5)]
    assert s.counters.resets == 1 and s.counters.late == 0


def test_a_reset_counts_the_frames_it_gives_up() -> None:
    """Hard case: a field waiting for its wrench when the wrench stamps jump back > 1 s is
    dropped with the matcher's rings, and counted (it used to vanish from every counter)."""
    from shoe_floor_ros.core.interfaces import StampedWrench
    from shoe_floor_ros.core.pairing import StampPairer

    pairer: StampPairer[str] = StampPairer(10 * MS, history=8)
    for k in range(5):
        pairer.add_wrench(StampedWrench(T0_NS + k * PERIOD_NS, 0.0, 0.0, 600.0))
    assert pairer.add_item(T0_NS + 10 * PERIOD_NS, "waiting") == []
    assert pairer.dropped == 0
    pairer.add_wrench(StampedWrench(T0_NS - 5_000 * MS, 0.0, 0.0, 600.0))
    assert pairer._m.counters.resets == 1
    assert pairer.dropped == 1
