"""Render POV-Ray's own sample scenes, and scanray's test scenes beside them, with POV-Ray
3.7, deliberately (never to make a failing test pass), as the references
tests/pov/test_references.py compares scanray with:

    python tests/pov/make_references.py          # all; needs povray (apt-get install povray)
    python tests/pov/make_references.py skygrad  # only the scenes named

320x240, ``+A0.0 +AM1 +R4 -J``: every pixel supersampled on a regular 4x4 grid, no jitter
(16 samples a pixel); scanray's side is ``--spp 16 --no-jitter``. The include files are the
ones scanray ships (scanray/data/povray/include), so both read the same text. POV-Ray 3.7
writes an sRGB PNG (its default File_Gamma; the file carries an sRGB chunk), as scanray
does, so the two PNGs compare like for like. Look at each image after regenerating.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).parent
SCENES = HERE / "scenes"
OUT = HERE / "references"
INCLUDES = HERE.parents[1] / "src" / "scanray" / "data" / "povray" / "include"
#: the four sample scenes (CC BY 3.0, see scenes/README.md), then scanray's own
NAMES = ("polygon", "fillite", "chesmsh", "atten1", "skygrad", "elliptic", "lights")
WIDTH, HEIGHT = 320, 240
POVRAY_ARGS = ["+A0.0", "+AM1", "+R4", "-J"]


def povray_command(scene: Path, out: Path, width: int = WIDTH, height: int = HEIGHT) -> list:
    return ["povray", f"+I{scene}", f"+O{out}", f"+W{width}", f"+H{height}", *POVRAY_ARGS,
            f"+L{INCLUDES}", f"+L{scene.parent}", "-D", "+FN", "-V"]


def parse_seconds(log: str) -> float | None:
    """POV-Ray's own "Parse Time: ... (0.016 seconds)" from its statistics output."""
    m = re.search(r"Parse Time:.*\(([\d.]+) seconds\)", log)
    return float(m.group(1)) if m else None


def render(name: str) -> dict:
    out = OUT / f"{name}.png"
    r = subprocess.run(povray_command(SCENES / f"{name}.pov", out), capture_output=True,
                       text=True, check=False)
    if r.returncode != 0 or not out.exists():
        sys.exit(f"povray failed on {name}:\n{r.stderr[-2000:]}")
    return {"parse_seconds": parse_seconds(r.stderr)}


if __name__ == "__main__":
    if shutil.which("povray") is None:
        sys.exit("povray is not installed (Debian: apt-get install povray)")
    OUT.mkdir(exist_ok=True)
    names = sys.argv[1:] or NAMES
    unknown = sorted(set(names) - set(NAMES))
    if unknown:
        sys.exit(f"unknown scene(s) {unknown}; expected some of {NAMES}")
    info_file = OUT / "povray.json"
    info = json.loads(info_file.read_text()) if info_file.exists() else {}
    for n in names:
        info[n] = render(n)
        print("wrote", OUT / f"{n}.png", info[n])
    version = subprocess.run(["povray", "--version"], capture_output=True, text=True).stderr
    info["povray"] = next((ln for ln in version.splitlines() if ln.startswith("POV-Ray")), "?")
    info = {k: info[k] for k in (*NAMES, "povray") if k in info}
    info_file.write_text(json.dumps(info, indent=2) + "\n")
