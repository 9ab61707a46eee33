"""The one CLI: every subcommand is listed and answers --help."""

import subprocess
import sys

import pytest

from shoe_floor_ros.cli.main import SUBCOMMANDS


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "shoe_floor_ros.cli.main", *args],
                          capture_output=True, text=True, timeout=60)


def test_help_lists_every_subcommand() -> None:
    res = _run("--help")
    assert res.returncode == 0
    for name in ("graph", "record", "replay", "analyze", "simulate", "import", "bench"):
        assert name in res.stdout
    assert set(SUBCOMMANDS) >= {"graph", "record", "replay", "analyze", "simulate", "import", "bench"}


@pytest.mark.parametrize("name", ["graph", "record", "replay", "analyze", "bench", "emulate"])
def test_subcommand_help(name: str) -> None:
    res = _run(name, "--help")
    assert res.returncode == 0, res.stderr
    assert "usage" in res.stdout.lower()
