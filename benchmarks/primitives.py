"""Cylinders, cones and discs against POV-Ray's own: ``examples/primitives.toml`` and its
POV-Ray twin (``scenes/povwriter.py``), the same picture from both renderers and the time
each takes.

    python benchmarks/primitives.py              # 320x240, 16 samples a pixel, 3 runs
    python benchmarks/primitives.py --width 640 --height 480 --runs 5

Prints the image agreement (PSNR of the 8-bit sRGB images, scanray spp 16 jitter off
against POV-Ray +A0.0 +AM1 +R4 -J, as ``run.py`` compares the Whitted scene) and whole
process times (``python -m scanray render`` against ``povray``, alternating, median) with
their ratio, plus each one's own trace time. The Numba cache is filled by one untimed
scanray render first.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import common  # noqa: E402
import povray  # noqa: E402
from run import image_difference  # noqa: E402
from scenes.povwriter import write_twin  # noqa: E402

SCENE = HERE.parent / "examples" / "primitives.toml"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--width", type=int, default=320)
    ap.add_argument("--height", type=int, default=240)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    a = ap.parse_args(argv)
    import numpy as np
    from PIL import Image

    import scanray
    from scanray.image.tonemap import to_8bit
    from scanray.scene.pack import pack

    exe = povray.find()
    if exe is None:
        print(f"POV-Ray not found ({povray.INSTALL_HINT})")
        return 1
    work = Path(tempfile.mkdtemp(prefix="scanray-prims-"))
    sc = scanray.load_scene(SCENE)
    pov = work / "primitives.pov"
    write_twin(sc, pack(sc), pov)
    w, h, t = a.width, a.height, a.threads
    opts = {"width": w, "height": h, "threads": t}
    img = scanray.render(sc, spp=16, aa="stratified", jitter=False, **opts).image
    ours = to_8bit(img).astype(np.float64)
    out = work / "povray.png"
    povray.render(exe, pov, out, w, h, t, aa16=True)
    theirs = np.asarray(Image.open(out).convert("RGB"), dtype=np.float64)
    mad, psnr = image_difference(ours, theirs)
    print(f"{povray.version(exe)}; {w}x{h}, 16 samples a pixel, {t} threads")
    print(f"image agreement: mean |diff| {mad:.3f} of 255, PSNR {psnr:.1f} dB")
    Image.fromarray(np.concatenate([ours, theirs], axis=1).astype(np.uint8)).save(
        work / "scanray_vs_povray.png")

    stats = work / "stats.json"
    ours_cmd = [sys.executable, "-m", "scanray", "render", str(SCENE), "-o",
                str(work / "scanray.png"), "--width", str(w), "--height", str(h), "--spp", "16",
                "--threads", str(t), "--stats", str(stats), "--quiet"]

    def run_ours():
        wall, _ = common.timed_process(ours_cmd)
        return {"wall_seconds": wall,
                "trace_seconds": json.loads(stats.read_text()).get("seconds")}

    def run_theirs():
        return povray.render(exe, pov, out, w, h, t, aa16=True)

    run_ours()  # fills the Numba cache
    res = common.alternate({"scanray": run_ours, "povray": run_theirs}, a.runs)
    med = {k: (statistics.median(r["wall_seconds"] for r in v),
               statistics.median(r["trace_seconds"] or 0.0 for r in v)) for k, v in res.items()}
    (sw, st), (pw, pt) = med["scanray"], med["povray"]
    print(f"whole process: scanray {sw:.2f} s, POV-Ray {pw:.2f} s, ratio {sw / pw:.2f}")
    print(f"trace time:    scanray {st:.2f} s, POV-Ray {pt:.2f} s, ratio {st / pt:.2f}")
    print(f"images in {work}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
