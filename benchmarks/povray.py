"""POV-Ray 3.7 as a benchmark peer: the command line, a timed run, its statistics parsed.

    povray +I scene.pov +O out.png +W640 +H480 -D -V +FN +WT2 -A  (antialiasing off)
    ... +A0.0 +AM1 +R4 -J   (16 samples a pixel on a regular 4x4 grid, for image agreement)

``File_Gamma=sRGB`` (with ``assumed_gamma 1.0`` in the twin) writes sRGB-encoded PNGs from
linear shading, the encoding scanray writes. POV-Ray prints its statistics on stderr: the
parse and trace times, rays by kind and ray-object intersection tests per shape.
Debian/Ubuntu: ``apt-get install povray`` (3.7).
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path
from typing import Any

from common import timed_process

INSTALL_HINT = "install POV-Ray 3.7: apt-get install povray (Debian/Ubuntu)"


def find() -> str | None:
    """Path of the ``povray`` binary, or None."""
    return shutil.which("povray")


def version(exe: str) -> str:
    """'POV-Ray 3.7.0.10...' as the binary reports it."""
    cp = subprocess.run([exe, "--version"], capture_output=True, text=True)
    for line in (cp.stdout + cp.stderr).splitlines():
        if line.startswith("POV-Ray"):
            return line.strip()
    return "POV-Ray (unknown version)"


def command(exe: str, pov: Path, out: Path, width: int, height: int, threads: int,
            aa16: bool = False, library: tuple[Path, ...] = ()) -> list[str]:
    """The POV-Ray command line for one render (no display, no verbose, PNG out)."""
    cmd = [exe, f"+I{pov}", f"+O{out}", f"+W{width}", f"+H{height}", "-D", "-V", "+FN",
           f"+WT{threads}", "Display_Gamma=sRGB", "File_Gamma=sRGB"]
    cmd += ["+A0.0", "+AM1", "+R4", "-J"] if aa16 else ["-A"]
    cmd += [f"+L{p}" for p in (pov.parent, *library)]
    return cmd


_SECONDS = re.compile(r"^\s*(Parse|Bounding|Trace) Time:.*\(([\d.]+) seconds\)", re.M)
_COUNTS = {
    "pixels": r"Pixels:\s+(\d+)",
    "samples": r"Samples:\s+(\d+)",
    "rays": r"Rays:\s+(\d+)",
    "shadow_rays": r"Shadow Ray Tests:\s+(\d+)",
    "reflected_rays": r"Reflected Rays:\s+(\d+)",
    "refracted_rays": r"Refracted Rays:\s+(\d+)",
    "transmitted_rays": r"Transmitted Rays:\s+(\d+)",
}
_SHAPE_ROW = re.compile(r"^([A-Za-z][A-Za-z \-]+?)\s{2,}(\d+)\s+(\d+)\s+[\d.]+\s*$", re.M)


def parse_stats(text: str) -> dict[str, Any]:
    """POV-Ray's statistics output as numbers.

    Returns parse_seconds, bounding_seconds, trace_seconds, pixels, samples, rays (camera,
    reflected and refracted: POV-Ray's 'Rays'), shadow_rays, reflected_rays, refracted_rays,
    tests_by_shape {shape: tests}, intersection_tests (all shapes, bounding boxes excluded)
    and bbox_tests. Missing entries are 0.
    """
    out: dict[str, Any] = {"parse_seconds": 0.0, "bounding_seconds": 0.0, "trace_seconds": 0.0}
    for m in _SECONDS.finditer(text):
        out[f"{m.group(1).lower()}_seconds"] = float(m.group(2))
    for k, pat in _COUNTS.items():
        m = re.search(pat, text)
        out[k] = int(m.group(1)) if m else 0
    by_shape = {}
    if "Ray->Shape Intersection" in text:
        block = text.split("Ray->Shape Intersection", 1)[1].split("Shadow Ray Tests", 1)[0]
        for m in _SHAPE_ROW.finditer(block):
            by_shape[m.group(1).strip()] = int(m.group(2))
    out["tests_by_shape"] = by_shape
    out["bbox_tests"] = sum(v for k, v in by_shape.items() if "Bounding" in k)
    out["intersection_tests"] = sum(v for k, v in by_shape.items() if "Bounding" not in k)
    return out


def render(exe: str, pov: Path, out: Path, width: int, height: int, threads: int,
           aa16: bool = False, library: tuple[Path, ...] = ()) -> dict[str, Any]:
    """One timed POV-Ray run: ``wall_seconds`` (whole process) plus :func:`parse_stats`."""
    wall, cp = timed_process(command(exe, pov, out, width, height, threads, aa16, library))
    s = parse_stats(cp.stdout + cp.stderr)
    s["wall_seconds"] = wall
    return s
