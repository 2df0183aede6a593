"""docs/algorithms.md names files and functions: every one of them must exist."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MAP = ROOT / "docs" / "algorithms.md"
#: `path.py::name` in backticks, path under src/scanray/ or the repository root
CITE = re.compile(r"`([\w/]+\.py)::(\w+)")


def _resolve(path: str) -> Path:
    for base in (ROOT / "src" / "scanray", ROOT):
        if (base / path).is_file():
            return base / path
    raise AssertionError(f"docs/algorithms.md names {path}, which does not exist")


def test_algorithm_map_names_only_what_exists():
    cites = CITE.findall(MAP.read_text())
    assert len(cites) > 40  # the table is there and the pattern still reads it
    missing = []
    for path, name in cites:
        src = _resolve(path).read_text()
        if not re.search(rf"^\s*(?:def|class)\s+{name}\b", src, re.M):
            missing.append(f"{path}::{name}")
    assert not missing, f"docs/algorithms.md cites what does not exist: {missing}"
