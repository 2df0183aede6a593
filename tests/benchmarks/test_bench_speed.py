"""benchmarks/speed.py: its command line and the formatting of its table, without timing
anything (the rows' measurements belong to the scripts it calls)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "benchmarks"


@pytest.fixture
def speed(monkeypatch):
    """benchmarks/speed.py imported for one test, off the path again after."""
    monkeypatch.syspath_prepend(str(BENCH))
    import speed

    yield speed
    for name in ("speed", "common", "povray"):
        sys.modules.pop(name, None)


def test_help_names_the_options():
    out = subprocess.run([sys.executable, str(BENCH / "speed.py"), "--help"],
                         capture_output=True, text=True, check=True).stdout
    for opt in ("--quick", "--first-run", "--runs", "--write"):
        assert opt in out


def test_a_ceiling_and_a_floor(speed):
    ceiling = speed.Row("start-up", "0.400 s", "POV-Ray 0.800 s", 0.4, " s", 0.45)
    assert ceiling.cells() == ["start-up", "0.400 s", "POV-Ray 0.800 s", "0.400 s",
                               "<= 0.45 s", "0.89", "yes"]
    floor = speed.Row("rays", "6.8 Mrays/s", "Embree 15 Mrays/s", 0.45, "x", 0.7, at_least=True)
    assert floor.cells()[3:] == ["0.45x", ">= 0.7x", "0.64", "no"]
    assert speed.Row("memory", "", "", 194.2, " B", 100.0).cells()[3:] == [
        "194 B", "<= 100 B", "1.94", "no"]


def test_a_missing_peer_leaves_dashes(speed):
    row = speed.Row("rays", "6.8 Mrays/s", "-", None, "x", 0.7, at_least=True,
                    note=speed.EMBREE_HINT)
    assert row.cells()[2:] == ["-", "-", ">= 0.7x", "-", "-"]
    assert len(row.cells()) == len(speed.HEADER)
