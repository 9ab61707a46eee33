"""The code stays ruff clean and the topic doc matches the contract in code."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_ruff_clean() -> None:
    ruff = Path(sys.executable).parent / "ruff"
    res = subprocess.run([str(ruff), "check", "shoe_floor_ros", "test", "tools"], cwd=ROOT,
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr


def test_topics_doc_matches_contract() -> None:
    res = subprocess.run([sys.executable, "tools/gen_topics_doc.py", "--check"], cwd=ROOT, check=False)
    assert res.returncode == 0, "docs/topics.md is stale: run python tools/gen_topics_doc.py"


def test_core_never_imports_rclpy() -> None:
    code = ("import sys, pkgutil, importlib, shoe_floor_ros.core as c\n"
            "for m in pkgutil.walk_packages(c.__path__, 'shoe_floor_ros.core.'):\n"
            "    importlib.import_module(m.name)\n"
            "import shoe_floor_ros.bag.reader, shoe_floor_ros.config, shoe_floor_ros.topics\n"
            "assert 'rclpy' not in sys.modules, 'core imported rclpy'\n")
    res = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
