"""Reading POV-Ray scenes: scanray's parse + interpret time against POV-Ray's own
"Parse Time" on the same files, measured in the same run.

    python benchmarks/pov_parse.py [--runs 3]

scanray's time is ``scanray.scene.pov.load_pov`` (lexing, the interpreter, the Scene
built), in this process: "first" is the first read (every include file lexed), "again"
the median of later reads (lexed files are cached by path and mtime). POV-Ray's is the
"Parse Time" line of a 32x24 render (POV-Ray 3.7, ``-D -V``), median of the runs. The
10,000-sphere scene (benchmarks/scenes/spheres_10k.pov, two nested #while loops) is the
issue's target: <= 1 s on a quiet machine. The load average is printed: on a shared machine
both sides slow down, the ratio less so.
"""

from __future__ import annotations

import argparse
import re
import statistics
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(HERE))

import povray as pov  # noqa: E402
from common import fmt, machine, table, timed_process  # noqa: E402

from scanray.scene.pov import load_pov  # noqa: E402
from scanray.scene.pov.includes import SHIPPED  # noqa: E402

SCENES = [ROOT / "tests" / "pov" / "scenes" / f"{n}.pov"
          for n in ("polygon", "fillite", "chesmsh", "atten1")] + [HERE / "scenes" /
                                                                   "spheres_10k.pov"]


def scanray_seconds(path: Path, runs: int) -> tuple[float, float, float, int]:
    """(first read, median later read, median later read's CPU seconds, objects)."""
    t0 = time.perf_counter()
    sc = load_pov(path, warn=None)
    first = time.perf_counter() - t0
    again, cpu = [], []
    for _ in range(max(runs - 1, 1)):
        t0, c0 = time.perf_counter(), time.process_time()
        load_pov(path, warn=None)
        again.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return first, statistics.median(again), statistics.median(cpu), len(sc.objects)


_CPU = re.compile(r"Parse Time:.*\n\s*using \d+ thread\(s\) with ([\d.]+) CPU-seconds")


def povray_seconds(exe: str, path: Path, runs: int) -> tuple[float, float | None]:
    """POV-Ray's Parse Time (wall) and the CPU seconds it reports beside it, medians."""
    out = Path(tempfile.mkdtemp()) / "x.png"
    walls, cpus = [], []
    for _ in range(runs):
        wall, cp = timed_process(pov.command(exe, path, out, 32, 24, 1, library=(SHIPPED,)))
        text = cp.stdout + cp.stderr
        walls.append(pov.parse_stats(text)["parse_seconds"])
        m = _CPU.search(text)
        if m:
            cpus.append(float(m.group(1)))
    return statistics.median(walls), (statistics.median(cpus) if cpus else None)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    m = machine()
    print(f"{m['cpu']}, {m['cores']} cores, load average {m['load average at start']}")
    exe = pov.find()
    if exe is None:
        print(f"POV-Ray not found ({pov.INSTALL_HINT}): scanray's times only")
    else:
        print(pov.version(exe))
    rows = []
    for path in SCENES:
        first, again, cpu, n = scanray_seconds(path, args.runs)
        p, pc = povray_seconds(exe, path, args.runs) if exe else (None, None)
        rows.append([path.name, str(n), fmt(first), fmt(again), fmt(cpu), fmt(p), fmt(pc),
                     fmt(again / p if p else None, ".1f")])
    text, _ = table(["scene", "objects", "scanray first s", "again s", "again CPU s",
                     "POV-Ray parse s", "its CPU s", "ratio (again)"], rows)
    print(text)


if __name__ == "__main__":
    main()
