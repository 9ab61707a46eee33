"""psecr_reader as a real process fed by the PSECR emulator over UDP: calibrated forces, dead and
saturated flags, layout in the message, stamps, diagnostics; a stopped stream is ERROR within
100 ms and recovers."""

from __future__ import annotations

import numpy as np
import pytest
from ft_helpers import (
    STALE_REPORT_BOUND_NS,
    Collector,
    free_udp_port,
    freeze_until_error,
    listening_ports,
    node_cmd,
)
from shoe_floor_msgs.msg import PsecrReadings

from shoe_floor_ros.core.psecr.layout import default_layout
from shoe_floor_ros.core.timebase import stamp_to_ns

TOPIC = "/right/psecr/readings"


@pytest.fixture
def collector():
    c = Collector({TOPIC: PsecrReadings})
    yield c
    c.close()


def test_psecr_emulator_to_reader(spawn, shoe_floor, collector: Collector) -> None:
    port = free_udp_port()
    rd = spawn(*node_cmd("psecr_reader", "/right", f"listen_port:={port}", "foot:=right",
                         "diagnostics_period_s:=30.0"))
    listening_ports(rd)
    emu = spawn(*shoe_floor, "emulate", "psecr", "--foot", "right", "--dest-port", str(port),
                "--rate-hz", "100", "--dead-units", "4", "--saturate-units", "9")
    msgs = collector.msgs[TOPIC]
    collector.wait(lambda: len(msgs) >= 80, what="80 frames (a stance)")
    m = msgs[-1]
    lay = default_layout("right")
    assert m.header.frame_id == "shoe_right"
    assert len(m.force_n) == len(m.raw) == len(m.status) == 32
    assert tuple(m.unit_x_m) == lay.x_m and tuple(m.unit_y_m) == lay.y_m
    assert tuple(m.section_index) == lay.section_index
    assert m.status[4] == PsecrReadings.STATUS_DEAD and m.status[9] == PsecrReadings.STATUS_SATURATED
    forces = np.array([list(x.force_n) for x in msgs])
    assert np.all(np.isfinite(forces)) and np.all(forces >= 0)
    assert np.all(forces[:, [4, 9]] == 0.0)
    assert forces.sum(axis=1).max() > 100.0  # stance loads the sole
    seqs = [x.sequence for x in msgs]
    assert seqs == list(range(seqs[0], seqs[0] + len(seqs)))
    assert all(stamp_to_ns(x.header.stamp) <= stamp_to_ns(x.receive_stamp) for x in msgs)

    t_err = freeze_until_error(emu.p, collector, "psecr")
    last_before = max(r for r in (stamp_to_ns(x.receive_stamp) for x in list(msgs)) if r < t_err)
    assert t_err - last_before < STALE_REPORT_BOUND_NS, (t_err - last_before) / 1e6  # see test_ft_driver
    collector.wait(lambda: any(lv < 2 and t > t_err + 1 for t, lv in collector.diag_levels("psecr")),
                   what="recovery")
    # the recovery report (on change: the periodic one is 30 s away) carries the unit health
    d = collector.diag_values("psecr")
    assert d["dead_units"] == "1" and d["saturated_units"] == "1" and d["lost"] == "0"
