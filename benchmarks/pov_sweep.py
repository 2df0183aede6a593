"""POV-Ray 3.7's sample scenes that scanray reads without an unsupported feature, rendered
by both and compared by PSNR (the measure of tests/pov/test_references.py):

    python benchmarks/pov_sweep.py SCENES              # every .pov under the folder
    python benchmarks/pov_sweep.py SCENES --limit 20 --size 160x120 --out sweep/

SCENES is POV-Ray 3.7's ``distribution/scenes`` folder (from its source tree), or any
folders or .pov files.

Each scene is first read by scanray (``load_pov``) with its warnings collected; one with
an "unsupported POV-Ray feature" warning is outside the supported subset and only listed.
The others are rendered by POV-Ray 3.7 (``+A0.0 +AM1 +R4 -J``: 16 samples a pixel on a
regular grid, the include files scanray ships) and by scanray (``spp=16, jitter=False``),
each in its own process with a time limit, and the table is printed worst PSNR first.
Scenes made for an animation (``+KFF`` or ``+KFI`` in their header) and scenes POV-Ray
itself fails on are skipped with a note. With ``--out`` the two PNGs of each compared
scene are kept (``folder_name.pov.png``, ``folder_name.scanray.png``).
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
INCLUDES = ROOT / "src" / "scanray" / "data" / "povray" / "include"
POVRAY_AA16 = ["+A0.0", "+AM1", "+R4", "-J"]
UNSUPPORTED = "unsupported POV-Ray feature"
ANIMATION = re.compile(r"\+KF[FI0-9]", re.I)


def psnr(a: np.ndarray, b: np.ndarray) -> float:
    mse = float(np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2))
    return 10 * np.log10(255.0 ** 2 / mse) if mse > 0 else float("inf")


def read_png(path: Path) -> np.ndarray:
    return np.asarray(Image.open(path).convert("RGB"))


def scanray_one(scene: str, out: str, width: int, height: int, render: bool) -> None:
    """Child process: read the scene, print its warnings as JSON, render if asked and it
    is in the supported subset."""
    sys.path.insert(0, str(ROOT / "src"))
    import scanray
    from scanray.scene.pov import load_pov

    notes: list[str] = []
    try:
        sc = load_pov(scene, warn=notes.append, width=width, height=height)
    except Exception as e:  # a scene scanray cannot read at all
        print(json.dumps({"error": f"{type(e).__name__}: {e}"[:300]}))
        return
    unsupported = [n for n in notes if UNSUPPORTED in n]
    print(json.dumps({"unsupported": unsupported}), flush=True)
    if render and not unsupported:
        scanray.render(sc, width=width, height=height, spp=16, jitter=False).save(out)


def run_scanray(scene: Path, out: Path, size: tuple[int, int], timeout: float,
                render: bool = True) -> dict:
    cmd = [sys.executable, __file__, "--child", str(scene), str(out), str(size[0]),
           str(size[1]), "1" if render else "0"]
    timeout *= 2  # the first render of a kind may compile Numba kernels
    try:
        cp = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"error": f"scanray timed out ({timeout:g} s)"}
    lines = [ln for ln in cp.stdout.splitlines() if ln.startswith("{")]
    if not lines:
        return {"error": "scanray: " + (cp.stderr.strip().splitlines() or ["no output"])[-1]}
    info = json.loads(lines[0])
    if render and not info.get("error") and not info["unsupported"] and not out.exists():
        info["error"] = "scanray: " + (cp.stderr.strip().splitlines() or ["no image"])[-1]
    return info


def run_povray(scene: Path, out: Path, size: tuple[int, int], timeout: float) -> str | None:
    """POV-Ray's render of the scene into ``out``; None, or why there is no image."""
    cmd = ["povray", f"+I{scene.name}", f"+O{out}", f"+W{size[0]}", f"+H{size[1]}",
           *POVRAY_AA16, f"+L{INCLUDES}", f"+L{scene.parent}", "-D", "+FN", "-V", "-P"]
    try:
        cp = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                            cwd=scene.parent)
    except subprocess.TimeoutExpired:
        return f"povray timed out ({timeout:g} s)"
    if cp.returncode != 0 or not out.exists():
        err = [ln for ln in cp.stderr.splitlines() if "rror" in ln] or ["failed"]
        return "povray: " + err[-1].strip()[:120]
    return None


def sweep(scenes: list[Path], size: tuple[int, int], timeout: float,
          keep: Path | None) -> list[dict]:
    rows = []
    tmp = Path(tempfile.mkdtemp(prefix="pov_sweep_"))
    out_dir = keep or tmp
    out_dir.mkdir(parents=True, exist_ok=True)
    for scene in scenes:
        name = f"{scene.parent.name}/{scene.name}"
        row = {"scene": name, "path": str(scene), "psnr": None, "note": ""}
        rows.append(row)
        stem = f"{scene.parent.name}_{scene.stem}"
        if ANIMATION.search(scene.read_text(errors="replace")):
            row["note"] = "skipped: animation (+KFF)"
            print(f"{name:45s} {row['note']}", flush=True)
            continue
        ours = out_dir / f"{stem}.scanray.png"
        theirs = out_dir / f"{stem}.pov.png"
        info = run_scanray(scene, ours, size, timeout, render=False)
        if info.get("error"):
            row["note"] = f"not read: {info['error']}"
        elif info["unsupported"]:
            feats = sorted({re.sub(r".*feature '(.*)' ignored", r"\1", n)
                            for n in info["unsupported"]})
            row["note"] = "unsupported: " + ", ".join(feats)[:100]
        else:
            why = run_povray(scene, theirs, size, timeout)
            if why:
                row["note"] = f"skipped: {why}"
            else:
                info = run_scanray(scene, ours, size, timeout)
                if info.get("error"):
                    row["note"] = info["error"]
                else:
                    row["psnr"] = psnr(read_png(ours), read_png(theirs))
        shown = f"{row['psnr']:6.1f} dB" if row["psnr"] is not None else row["note"]
        print(f"{name:45s} {shown}", flush=True)
    if keep is None:
        shutil.rmtree(tmp, ignore_errors=True)
    return rows


def table(rows: list[dict]) -> str:
    compared = sorted((r for r in rows if r["psnr"] is not None), key=lambda r: r["psnr"])
    lines = ["| scene | PSNR (dB) |", "|---|---:|"]
    lines += [f"| {r['scene']} | {r['psnr']:.1f} |" for r in compared]
    below = sum(r["psnr"] < 30 for r in compared)
    lines.append(f"\n{len(compared)} compared, {below} below 30 dB; "
                 f"{len(rows) - len(compared)} not compared:")
    lines += [f"- {r['scene']}: {r['note']}" for r in rows if r["psnr"] is None]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--child"]:
        scene, out, w, h, render = argv[1:6]
        scanray_one(scene, out, int(w), int(h), render == "1")
        return
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("folders", nargs="+", type=Path,
                    help="folders searched for .pov scenes (recursively), or .pov files "
                         "(e.g. POV-Ray 3.7's distribution/scenes)")
    ap.add_argument("--limit", type=int, default=None, help="at most this many scenes")
    ap.add_argument("--size", default="160x120", help="WxH (default 160x120)")
    ap.add_argument("--timeout", type=float, default=60.0,
                    help="seconds per POV-Ray render (twice that for scanray's)")
    ap.add_argument("--match", default=None, help="only scenes whose path contains this")
    ap.add_argument("--out", type=Path, default=None, help="keep the PNGs in this folder")
    ap.add_argument("--json", type=Path, default=None, help="write the rows as JSON")
    a = ap.parse_args(argv)
    if shutil.which("povray") is None:
        sys.exit("povray is not installed (Debian: apt-get install povray)")
    w, h = (int(v) for v in a.size.lower().split("x"))
    scenes = sorted(p for f in a.folders for p in ([f] if f.suffix == ".pov"
                                                   else f.rglob("*.pov")))
    if a.match:
        scenes = [p for p in scenes if a.match in str(p)]
    scenes = scenes[:a.limit] if a.limit else scenes
    rows = sweep(scenes, (w, h), a.timeout, a.out)
    print()
    print(table(rows))
    if a.json:
        a.json.write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
