"""The default graph's driver entries (config/graph.yaml: non-identity 6x6 calibration, sensor
poses, per-unit PSECR gains and the layout file) driven by the emulators reading the same params
file: the recorded values come back through calibration inversion, UDP and the nodes."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from ft_helpers import Collector, free_udp_port, listening_ports
from geometry_msgs.msg import WrenchStamped
from shoe_floor_msgs.msg import PsecrReadings

from shoe_floor_ros.config import config_from_dict, load_params_file, node_params
from shoe_floor_ros.core.ft.driver import FtDriverConfig
from shoe_floor_ros.core.ft.wrench_transform import SensorPose, sum_wrenches
from shoe_floor_ros.core.psecr.layout import load_layout

ROOT = Path(__file__).resolve().parents[1]
GRAPH = ROOT / "config" / "graph.yaml"
HIND = (-20.0, 5.0, 300.0, 1.5, -2.0, 0.3)
FORE = (15.0, -3.0, 120.0, -0.5, 1.0, -0.2)


def _node(module: str, ns: str, name: str, port: int) -> list[str]:
    return [sys.executable, "-m", f"shoe_floor_ros.nodes.{module}", "--ros-args", "-r", f"__node:={name}",
            "-r", f"__ns:={ns}", "--params-file", str(GRAPH), "-p", f"listen_port:={port}"]


def test_graph_yaml_drivers_with_emulators(spawn, shoe_floor, tmp_path: Path) -> None:
    cfg = config_from_dict(FtDriverConfig, node_params(load_params_file(GRAPH), "/right/ft_driver"))
    assert cfg.hindfoot.calibration_matrix != cfg.forefoot.calibration_matrix  # a real matrix each
    cols = ["t_s"] + [f"{s}_{c}" for s in ("hindfoot", "forefoot")
                      for c in ("fx_n", "fy_n", "fz_n", "tx_nm", "ty_nm", "tz_nm")]
    row = ",".join(str(v) for v in (*HIND, *FORE))
    ft_csv = tmp_path / "ft.csv"
    ft_csv.write_text(",".join(cols) + f"\n0,{row}\n1,{row}\n")
    unit_n = np.linspace(0.5, 60.0, 32)
    ps_csv = tmp_path / "psecr.csv"
    ps_csv.write_text("t_s," + ",".join(f"unit{i:02d}_n" for i in range(32)) + "\n"
                      + "\n".join(f"{t}," + ",".join(f"{v:.4f}" for v in unit_n) for t in (0, 1)) + "\n")
    c = Collector({"/right/ft/total_wrench": WrenchStamped, "/right/ft/hindfoot/wrench": WrenchStamped,
                   "/right/psecr/readings": PsecrReadings})
    try:
        fp, pp = free_udp_port(), free_udp_port()
        listening_ports(spawn(*_node("ft_driver", "/right", "ft_driver", fp)))
        listening_ports(spawn(*_node("psecr_reader", "/right", "psecr_reader", pp)))
        spawn(*shoe_floor, "emulate", "ft", "--params-file", str(GRAPH), "--foot", "right",
              "--dest-port", str(fp), "--rate-hz", "200", "--source", f"csv:{ft_csv}")
        spawn(*shoe_floor, "emulate", "psecr", "--params-file", str(GRAPH), "--foot", "right",
              "--dest-port", str(pp), "--source", f"csv:{ps_csv}")
        m = c.msgs
        c.wait(lambda: all(len(v) > 5 for v in m.values()), timeout_s=20.0, what="data from both nodes")
        w = m["/right/ft/hindfoot/wrench"][-1].wrench
        assert [w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z] == pytest.approx(
            HIND, abs=2e-3)
        want = sum_wrenches([
            SensorPose(tuple(cfg.hindfoot.position_m), tuple(cfg.hindfoot.rpy_rad)).to_shoe(HIND),
            SensorPose(tuple(cfg.forefoot.position_m), tuple(cfg.forefoot.rpy_rad)).to_shoe(FORE)])
        t = m["/right/ft/total_wrench"][-1]
        assert t.header.frame_id == "shoe_right"
        got = [t.wrench.force.x, t.wrench.force.y, t.wrench.force.z,
               t.wrench.torque.x, t.wrench.torque.y, t.wrench.torque.z]
        assert got == pytest.approx(want, abs=5e-3)
        r = m["/right/psecr/readings"][-1]
        assert np.allclose(r.force_n, unit_n, atol=0.05)  # 12-bit ADC quantisation
        lay = load_layout(ROOT / "config" / "psecr_layout.yaml", "right")
        assert tuple(r.unit_y_m) == lay.y_m and r.header.frame_id == "shoe_right"
    finally:
        c.close()
