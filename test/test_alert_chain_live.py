"""The fused alert_chain node live: real emulators stream a committed bag over UDP on loopback into
one alert_chain process, which publishes the alerts and every topic of the separate graph, and
reports its per-stage timing and its scheduling on /diagnostics."""

from __future__ import annotations

import math
import time
from pathlib import Path

import pytest

from shoe_floor_ros.ros.livegraph import LiveGraph

ROOT = Path(__file__).resolve().parents[1]
BAG = ROOT / "bags" / "delayed_slip_soap"
TOPICS = ("slip/alerts", "friction/field", "pressure/field", "rcof/state", "psecr/readings",
          "ft/total_wrench", "ft/forefoot/wrench", "ft/hindfoot/sample")


def _diag(m) -> dict[str, dict[str, str]]:
    return {st.name: {kv.key: kv.value for kv in st.values} for st in m.status}


@pytest.mark.skipif(not BAG.exists(), reason="committed bag missing")
def test_alert_chain_publishes_alerts_and_every_topic(tmp_path: Path) -> None:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from shoe_floor_ros.ros.probe import Probe

    rclpy.init(args=[])
    probe = Probe({**{f"/left/{t}": (lambda m: m) for t in TOPICS}, "/diagnostics": _diag,
                   "/floor/condition": lambda m: (m.mu_static, m.source)})
    ex = SingleThreadedExecutor()
    ex.add_node(probe)
    try:
        with LiveGraph(tmp_path, "left", "soap", fused=True) as g:
            deadline = time.monotonic() + 60
            while not probe.matched() and time.monotonic() < deadline:
                ex.spin_once(timeout_sec=0.05)
            assert probe.matched(), "alert_chain did not come up on every topic"
            g.replay(f"bag:{BAG}", 100.0, 4.0, lambda: ex.spin_once(timeout_sec=0.02),
                     lambda: probe.last_ns)
            g.check_alive()
            log = (tmp_path / "alert_chain.log").read_text()
    finally:
        ex.shutdown()
        probe.destroy_node()
        rclpy.try_shutdown()
    rec = probe.records
    missing = [t for t in TOPICS if not rec[f"/left/{t}"]]
    assert not missing, f"nothing on {missing}; log:\n{log}"
    # the floor it uses, as the separate slip predictor and RCOF monitor announce it (soap: 0.1)
    floors = {src.split(":")[0]: mu for _, (mu, src) in rec["/floor/condition"]}
    assert floors.get("/left/alert_chain") == pytest.approx(0.1), floors
    alerts = [m for _, m in rec["/left/slip/alerts"]]
    assert alerts, "the delayed-slip bag raised no slip alert"
    assert {a.type for a in alerts} <= {1, 2, 3}
    assert all(math.isfinite(a.slip_fraction) and math.isfinite(a.rcof) for a in alerts)
    assert "reader thread:" in log
    reports = [d for _, ds in rec["/diagnostics"] for n, d in ds.items()
               if n.endswith("alert_chain: alert chain")]
    assert reports, "no /diagnostics from alert_chain"
    last = reports[-1]
    for stage in ("decode", "pressure_compute", "friction_compute", "alert_publish"):
        assert float(last[f"stage_{stage}_n"]) > 0, last
    assert last["ft_malformed"] == "0" and last["psecr_malformed"] == "0"
