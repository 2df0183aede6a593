"""Radiosity on the Cornell box (examples/cornell_radiosity.toml), measured:

1. the box at 512 x 512 to threshold 0.001: seconds by stage, elements, shots;
2. against Mitsuba 3's path tracer (scalar_rgb) at 256 x 256: PSNR of each against a
   converged Mitsuba reference (``--ref-spp``, 4096 by default), the time each needs, and
   the time to 30 dB (first setting at or over it); then another view of the solved box,
   drawn at rasteriser speed;
3. time against shots x elements over several mesh sizes, plotted to
   benchmarks/plots/radiosity_time_vs_work.png.

    PYTHONPATH=src python benchmarks/radiosity.py [--ref-spp 4096] [--quick]

Wall seconds and CPU seconds (all threads) are both printed: on a shared machine the wall
time includes waiting for the cores.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "examples" / "cornell_radiosity.toml"
PSNR_TARGET_DB = 30.0


def timed(fn):
    t, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - t, time.process_time() - c


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ref-spp", type=int, default=4096)
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--quick", action="store_true", help="fewer settings")
    a = ap.parse_args()

    import scanray
    from scanray.inspect.compare import psnr
    from scanray.radiosity.mitsuba import render_mitsuba
    from scanray.radiosity.render import draw_view, solve_scene
    from scanray.scene.load import load_scene
    from scanray.scene.pack import pack

    scene = load_scene(SCENE)
    scanray.render(scene, renderer="radiosity", width=16, height=16, max_shots=2)  # kernels

    print("== 1. Cornell box, 512 x 512, threshold 0.001 (the example's mesh)")
    r, wall, cpu = timed(lambda: scanray.render(scene, renderer="radiosity"))
    s = r.stats
    print(f"total {wall:.2f} s wall, {cpu:.2f} s CPU; {s['elements']} elements, "
          f"{s['patches']} patches, {s['shots']} shots, unshot {s['unshot_energy']:.2e}")
    print("stages (s): " + ", ".join(f"{k[2:]} {s[k]:.3f}" for k in
                                      ("t_mesh", "t_direct", "t_solve", "t_hemicubes",
                                       "t_shoot", "t_vertices", "t_display")))

    n = a.size
    print(f"\n== 2. against Mitsuba 3 (scalar_rgb), {n} x {n}; reference {a.ref_spp} spp")
    ref, wref, _ = timed(lambda: render_mitsuba(scene, a.ref_spp, n, n, seed=7))
    print(f"reference: {wref:.1f} s")
    rows = []
    for spp in ((4, 16) if a.quick else (4, 16, 64, 256)):
        img, w, c = timed(lambda spp=spp: render_mitsuba(scene, spp, n, n, seed=1))
        rows.append(("mitsuba", f"{spp} spp", psnr(img, ref), w, c))
    settings = [(150.0, 2, 0.01), (50.0, 4, 0.001)] if a.quick else \
        [(150.0, 2, 0.01), (100.0, 2, 0.003), (50.0, 4, 0.001), (30.0, 4, 0.001)]
    for ps, k, thr in settings:
        res, w, c = timed(lambda ps=ps, k=k, thr=thr: scanray.render(
            scene, renderer="radiosity", width=n, height=n, spp=4, patch_size=ps,
            elements_per_patch=k, threshold=thr))
        rows.append(("radiosity", f"patch {ps:g} k {k} thr {thr:g} ({res.stats['elements']} "
                     f"el)", psnr(res.image, ref), w, c))
    print(f"{'renderer':10} {'setting':40} {'PSNR dB':>8} {'wall s':>8} {'CPU s':>8}")
    for name, setting, db, w, c in rows:
        print(f"{name:10} {setting:40} {db:8.2f} {w:8.2f} {c:8.2f}")
    for name in ("mitsuba", "radiosity"):
        hit = [w for nm, _, db, w, _ in rows if nm == name and db >= PSNR_TARGET_DB]
        print(f"time to {PSNR_TARGET_DB:g} dB, {name}: " +
              (f"{min(hit):.2f} s" if hit else "not reached in these settings"))

    packed = pack(scene)
    solved = solve_scene(scene, packed, {"patch_size": 50.0, "elements_per_patch": 4})
    cam = dataclasses.replace(scene.camera, position=(450.0, 400.0, 60.0),
                              look_at=(200.0, 150.0, 400.0), width=512, height=512)
    draw_view(solved, cam)
    (_, _, st), w, c = timed(lambda: draw_view(solved, cam))
    print(f"another view of the solved box, 512 x 512: {w * 1e3:.1f} ms "
          f"({st['triangles_drawn']} triangles)")

    print("\n== 3. time against shots x elements")
    pts = []
    for ps, k in ((200.0, 2), (150.0, 2), (100.0, 2)) if a.quick else \
            ((200.0, 2), (150.0, 2), (100.0, 2), (70.0, 2), (50.0, 4), (50.0, 2)):
        sv, w, c = timed(lambda ps=ps, k=k: solve_scene(
            scene, packed, {"patch_size": ps, "elements_per_patch": k, "threshold": 0.01}))
        work = sv.stats["shots"] * sv.stats["elements"]
        pts.append((work, w, c))
        print(f"patch {ps:5g} k {k}: {sv.stats['elements']:6d} elements, "
              f"{sv.stats['shots']:5d} shots, {w:7.2f} s wall {c:7.2f} s CPU, "
              f"{c / work * 1e9:.0f} ns CPU per shot-element")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        x, yw, yc = (np.array(v) for v in zip(*pts, strict=True))
        fig, ax = plt.subplots(figsize=(5, 3.5))
        ax.loglog(x, yw, "o-", label="wall")
        ax.loglog(x, yc, "s--", label="CPU (all threads)")
        ax.set_xlabel("shots x elements")
        ax.set_ylabel("seconds to threshold 0.01")
        ax.set_title("Cornell box radiosity")
        ax.legend()
        out = ROOT / "benchmarks" / "plots" / "radiosity_time_vs_work.png"
        fig.tight_layout()
        fig.savefig(out, dpi=110)
        print(f"wrote {out}")
    except ImportError:
        print("(matplotlib not installed: no plot)")


if __name__ == "__main__":
    main()
