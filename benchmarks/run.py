"""scanray against its peers, in one run: POV-Ray 3.7 on the same scenes, Embree and
trimesh on the same rays, scanray's own accelerators and pipelines side by side.

    python benchmarks/run.py            # the full run (under 30 minutes on a quiet machine)
    python benchmarks/run.py --quick    # a few minutes: lower resolutions, 3 runs
    scanray bench [--quick]             # the same, from a checkout

Whole processes are timed (``python -m scanray render`` against ``povray``), alternating
A B A B, median of ``--runs`` (at least 3); scanray's own trace time and POV-Ray's are
reported beside the wall time, as are both renderers' ray and intersection counters.
The Numba cache is warm for every timed run; the first-run compile is measured on its own
(a fresh ``NUMBA_CACHE_DIR``). Output: tables on stdout, ``benchmarks/RESULTS.md`` and
PNG plots in ``benchmarks/plots/``. See benchmarks/README.md for the scenes and for how the
POV-Ray twins are made to agree with scanray's images.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import common  # noqa: E402
import models  # noqa: E402
import povray  # noqa: E402
from common import fmt, median_of, ratio  # noqa: E402
from scenes import make  # noqa: E402
from scenes.spheres import SIZES  # noqa: E402

ACCELS = ("bvh", "grid", "octree", "bsphere", "none")
#: largest spheres-N each contender is run on: brute force and the bounding-sphere
#: hierarchy take minutes beyond (bsphere: 54 s a frame at N = 100,000, 320x180, measured
#: here); the rasteriser's spheres are tessellated by their size on screen (20 to 1,280
#: triangles each at these sizes), so N = 10,000 is under a million triangles, but
#: N = 100,000 would hold several GB of triangle soup
MAX_N = {"none": 1_000, "bsphere": 10_000, "raster": 10_000}
#: --quick: bsphere at N = 10,000 alone takes 20-45 s here
QUICK_MAX_N = {**MAX_N, "bsphere": 1_000}
PSNR_TARGET_DB = 30.0
PIP_HINT = "pip install -e '.[benchmarks]'"


class Report:
    """Sections of tables, printed as they come and collected for RESULTS.md."""

    def __init__(self) -> None:
        self.md: list[str] = []
        self.data: dict[str, Any] = {}
        self.t_section: float | None = time.perf_counter()

    def section(self, title: str) -> None:
        now = time.perf_counter()
        if self.t_section is not None:
            print(f"(section took {now - self.t_section:.0f} s)", flush=True)
        self.t_section = now
        print(f"\n== {title} ==", flush=True)
        self.md.append(f"\n## {title}\n")

    def note(self, text: str) -> None:
        print(text, flush=True)
        self.md.append(text + "\n")

    def table(self, header: list[str], rows: list[list[str]]) -> None:
        text, md = common.table(header, rows)
        print(text, flush=True)
        self.md.append(md + "\n")


# ---------------------------------------------------------------- scanray as a process

def scanray_command(scene_file: Path, out: Path, stats: Path, width: int, height: int,
                    threads: int, accel: str = "bvh") -> list[str]:
    return [sys.executable, "-m", "scanray", "render", str(scene_file), "-o", str(out),
            "--width", str(width), "--height", str(height), "--threads", str(threads),
            "--accel", accel, "--quiet", "--stats", str(stats)]


def scanray_process(scene_file: Path, work: Path, width: int, height: int, threads: int,
                    env: dict[str, str] | None = None) -> dict[str, Any]:
    """One timed ``scanray render`` process: wall_seconds, trace_seconds (the render
    kernel), build_seconds and scanray's counters."""
    out = work / f"{scene_file.stem}-scanray.png"
    stats = work / f"{scene_file.stem}-scanray.json"
    wall, _ = common.timed_process(scanray_command(scene_file, out, stats, width, height,
                                                   threads), env=env)
    s = json.loads(stats.read_text())
    return {"wall_seconds": wall, "trace_seconds": s["seconds"],
            "build_seconds": s.get("build_seconds"), **{k: s[k] for k in (
                "rays_total", "rays_primary", "rays_shadow", "rays_reflected",
                "rays_refracted", "intersection_tests")}}


# ---------------------------------------------------------------- sections

def section_compile(rep: Report, cat, work: Path, threads: int) -> None:
    rep.section("First run: Numba compile (fresh cache) against a warm cache")
    bs = cat["whitted"]
    with tempfile.TemporaryDirectory(prefix="scanray-numba-") as cache:
        t0 = time.perf_counter()
        try:
            cold = scanray_process(bs.scene_file, work, 640, 480, threads,
                                   env={"NUMBA_CACHE_DIR": cache})
        except RuntimeError as e:
            rep.note(f"cold run failed: {e}")
            return
        cold_total = time.perf_counter() - t0
    warm = scanray_process(bs.scene_file, work, 640, 480, threads)
    rep.data["compile"] = {"cold": cold, "warm": warm}
    rep.table(["whitted 640x480", "whole process s", "trace s"],
              [["first run (compile)", fmt(cold_total), fmt(cold["trace_seconds"])],
               ["warm cache", fmt(warm["wall_seconds"]), fmt(warm["trace_seconds"])]])


def peer_cases(quick: bool) -> list[tuple[str, int, int]]:
    """(scene, width, height) of the POV-Ray comparison."""
    sw, sh = (640, 360) if quick else (1280, 720)
    cases = [("whitted", 640, 480), ("whitted", 1920, 1080)]
    cases += [(f"spheres-{n}", sw, sh) for n in SIZES]
    cases += [("bunny", 640, 480)] if quick else [("bunny", 1280, 720), ("dragon", 1280, 720)]
    return cases


def section_peers(rep: Report, cat, work: Path, threads: int, runs: int, quick: bool,
                  pov: str | None) -> None:
    rep.section(f"scanray against POV-Ray, whole process, {threads} thread(s), "
                f"median of {runs} alternating runs")
    if pov is None:
        rep.note(f"POV-Ray: not found, skipped ({povray.INSTALL_HINT}); scanray alone below")
    rows, counters, results = [], [], {}
    for name, w, h in peer_cases(quick):
        bs = cat[name]
        if not bs.available:
            rep.note(f"{name}: {models.missing(bs.needs)}")
            continue
        lib = (work,)
        contenders = {"scanray": lambda bs=bs, w=w, h=h: scanray_process(
            bs.scene_file, work, w, h, threads)}
        if pov is not None:
            contenders["povray"] = lambda bs=bs, w=w, h=h, lib=lib: povray.render(
                pov, bs.pov_file, work / f"{bs.name}-povray.png", w, h, threads, library=lib)
        res = common.alternate(contenders, runs, warmup=0 if quick else 1)
        results[f"{name} {w}x{h}"] = res
        s, p = res["scanray"], res.get("povray", [{}])
        if "error" in s[0]:
            rows.append([f"{name} {w}x{h}", s[0]["error"][:60]] + [""] * 6)
            continue
        sw, st = median_of(s, "wall_seconds"), median_of(s, "trace_seconds")
        pw, pt = median_of(p, "wall_seconds"), median_of(p, "trace_seconds")
        rows.append([f"{name} {w}x{h}", fmt(sw), fmt(st), fmt(pw), fmt(pt),
                     fmt(ratio(sw, pw), ".2f"), fmt(ratio(st, pt), ".2f"),
                     fmt(median_of(s, "build_seconds"))])
        print(f"  {name} {w}x{h}: scanray {fmt(sw)} s, POV-Ray {fmt(pw)} s", flush=True)
        c = s[0]
        pc = p[0] if p and "error" not in p[0] else {}
        counters.append([f"{name} {w}x{h}",
                         f"{c['rays_total']:,}", f"{c['rays_shadow']:,}",
                         f"{c['intersection_tests']:,}",
                         f"{pc['rays']:,}" if pc else "-",
                         f"{pc['shadow_rays']:,}" if pc else "-",
                         f"{pc['intersection_tests']:,}" if pc else "-",
                         f"{pc['bbox_tests']:,}" if pc else "-"])
        if pc == {} and pov is not None and "error" in p[0]:
            rep.note(f"{name}: POV-Ray failed: {p[0]['error']}")
    rep.data["peers"] = results
    rep.table(["scene", "scanray s", "trace s", "POV-Ray s", "trace s", "ratio",
               "trace ratio", "scanray build s"], rows)
    rep.note("ratio = scanray / POV-Ray (whole process; < 1: scanray faster). scanray's trace "
             "is its render kernel (Numba cache loading on first call included); POV-Ray's "
             "is its 'Trace Time'. scanray build = accelerator build inside the process.")
    rep.note("\nCounters (one run): scanray rays (all kinds, shadow included), shadow rays, "
             "ray-primitive tests; POV-Ray 'Rays' (camera + reflected + refracted), shadow ray "
             "tests, ray-shape tests, bounding-box tests.")
    rep.table(["scene", "scanray rays", "shadow", "tests", "POV rays", "shadow", "tests",
               "bbox tests"], counters)
    growth(rep, results)


def growth(rep: Report, results: dict) -> None:
    """Time growth from spheres-100 (and -10) to spheres-100,000."""
    keys = {int(k.split()[0].split("-")[1]): k for k in results if k.startswith("spheres-")}
    if 100 not in keys or 100_000 not in keys:
        return
    rows = []
    for who, col in (("scanray", "wall_seconds"), ("scanray", "trace_seconds"),
                     ("povray", "wall_seconds"), ("povray", "trace_seconds")):
        r = [median_of(results[keys[n]].get(who, [{}]), col) for n in (10, 100, 100_000)]
        rows.append([f"{who} {col.split('_')[0]}", fmt(ratio(r[2], r[1]), ".2f"),
                     fmt(ratio(r[2], r[0]), ".2f")])
    rep.note("\nTime growth with N (target: spheres-100,000 within 2x of spheres-100):")
    rep.table(["", "100k / 100", "100k / 10"], rows)


def section_accels(rep: Report, cat, threads: int, runs: int, quick: bool) -> None:
    import scanray
    from scanray.scene.load import load_scene

    w, h = (640, 360) if quick else (1280, 720)
    rep.section(f"scanray accelerators on spheres-N, in one process, {w}x{h}, "
                f"{threads} thread(s), median of {runs}")
    limits = QUICK_MAX_N if quick else MAX_N
    rows, data = [], {}
    for n in SIZES:
        scene = load_scene(cat[f"spheres-{n}"].scene_file)
        row = [f"spheres-{n}"]
        for accel in ACCELS:
            if n > limits.get(accel, n):
                row.append("-")
                continue
            try:
                ts = []
                for _ in range(runs):
                    r = scanray.render(scene, width=w, height=h, threads=threads, accel=accel)
                    ts.append(r.stats["seconds"] + r.stats["build_seconds"])
                t = sorted(ts)[len(ts) // 2]
                data.setdefault(accel, {})[n] = t
                row.append(fmt(t))
            except Exception as e:  # accelerators still in progress are reported, not fatal
                row.append(f"failed ({type(e).__name__})")
                rep.data.setdefault("accel_errors", []).append(f"{accel} N={n}: {e}")
        if n > limits["raster"]:
            row.append("-")
            print("  " + "  ".join(row), flush=True)
            rows.append(row)
            continue
        try:
            r = scanray.render(scene, width=w, height=h, threads=threads, renderer="raster")
            data.setdefault("raster", {})[n] = r.stats["seconds"]
            row.append(fmt(r.stats["seconds"]))
        except Exception as e:
            row.append(f"failed ({type(e).__name__})")
            rep.data.setdefault("accel_errors", []).append(f"raster N={n}: {e}")
        print("  " + "  ".join(row), flush=True)
        rows.append(row)
    rep.data["accels"] = data
    rep.table(["scene", *[f"{a} s" for a in ACCELS], "raster s"], rows)
    rep.note("seconds = accelerator build + render kernel, warm (the same process rendered "
             "before); raster = the z-buffer pipeline (no reflections), one frame. '-': not "
             f"run at this N (limits {limits}: minutes a frame, or memory).")
    for e in rep.data.get("accel_errors", []):
        rep.note(f"  error: {e}")


def section_raycast(rep: Report, threads: int, quick: bool) -> None:
    """Ray casting alone, with benchmarks/raycast.py's meshes, rays and timer."""
    rep.section("Ray casting: scanray BVH against Embree (embreex) and trimesh")
    try:
        import raycast as rc
    except ImportError as e:
        rep.note(f"skipped: benchmarks/raycast.py not importable ({e})")
        return
    if not (rc.MODELS / "stanford-bunny.obj").exists():
        rep.note(f"skipped: no meshes at {rc.MODELS}")
        return
    import numba
    import numpy as np

    v, f = rc.load_mesh("stanford-bunny.obj")
    caster = rc.RayCaster(v, f, accel="bvh")
    caster.closest(np.zeros(3), np.ones((4, 3)))  # load the kernels
    w, h = (480, 270) if quick else (1920, 1080)
    n_inc = 200_000 if quick else 2_000_000
    eye, dirs = rc.primary_rays(v, w, h)
    o, d = rc.incoherent_rays(v, n_inc)
    sets = [(f"primary {w}x{h}", np.ascontiguousarray(np.broadcast_to(eye, dirs.shape)), dirs),
            (f"incoherent {n_inc:,}", o, d)]
    emb = rc.embree_scene(v, f)
    if emb is None:
        rep.note(f"Embree: embreex not importable, skipped ({PIP_HINT} or pip install embreex)")
    rows, data = [], {}
    repeat = 3
    for label, oo, dd in sets:
        n = len(dd)
        rates = {}
        for t in sorted({1, threads}):
            numba.set_num_threads(t)
            rates[f"scanray {t}t"] = n / rc.best_time(
                lambda oo=oo, dd=dd: caster.closest(oo, dd), repeat) / 1e6
        numba.set_num_threads(threads)
        if emb is not None:
            o32, d32 = oo.astype(np.float32), dd.astype(np.float32)
            rates["embree 1t"] = n / rc.best_time(
                lambda o32=o32, d32=d32: emb.run(o32, d32), repeat) / 1e6
        try:
            from trimesh import Trimesh
            from trimesh.ray.ray_triangle import RayMeshIntersector

            eng = RayMeshIntersector(Trimesh(v, f, process=False))
            sel = np.linspace(0, n - 1, min(n, 2_000)).astype(np.int64)
            eng.intersects_first(oo[sel[:10]], dd[sel[:10]])
            os_, ds_ = oo[sel], dd[sel]
            rates["trimesh"] = len(sel) / rc.best_time(
                lambda e=eng, o_=os_, d_=ds_: e.intersects_first(o_, d_), 1) / 1e6
        except ImportError:
            pass
        data[label] = rates
        e = rates.get("embree 1t")
        for k, r in rates.items():
            rows.append([label, k, fmt(r, ".3f"), fmt(ratio(r, e), ".3f")])
    rep.data["raycast"] = data
    rep.table(["rays", "engine", "Mrays/s", "x Embree"], rows)
    rep.note("bunny (69,451 triangles), closest hit; Embree through embreex's single-thread "
             "run(); trimesh's NumPy engine on 2,000 of the rays. Target: scanray 1 thread "
             ">= 0.5x Embree on primary rays.")


def section_raster(rep: Report, threads: int, quick: bool) -> None:
    """The rasteriser against OpenGL (moderngl), with benchmarks/raster.py's scene/timers."""
    rep.section("Rasteriser: scanray raster against OpenGL (moderngl), bunny")
    try:
        import raster as rb
    except ImportError as e:
        rep.note(f"skipped: benchmarks/raster.py not importable ({e})")
        return
    if not rb.BUNNY.exists():
        rep.note(f"skipped: {rb.BUNNY} not found")
        return
    import statistics

    w, h = (640, 360) if quick else (1920, 1080)
    frames = 3 if quick else 10
    sc = rb.bunny_scene(w, h)
    rows = []
    for shadows in (False, True):
        opts = {"shadows": shadows, "shadow_map_size": 2048}
        times, _, _, _ = rb.time_ours(sc, frames, opts)
        ours = statistics.median(times)
        gl = rb.time_gl(sc, frames, 2048, shadows)
        if isinstance(gl, str):
            rows.append([f"shadows {shadows}", fmt(ours * 1e3, ".1f"), "-", "-"])
            rep.note(f"OpenGL skipped: {gl} (pip install moderngl; EGL driver)")
        else:
            g = statistics.median(gl[0])
            rows.append([f"shadows {shadows}", fmt(ours * 1e3, ".1f"), fmt(g * 1e3, ".1f"),
                         fmt(ours / g, ".2f")])
    rep.table([f"bunny {w}x{h}", "scanray ms", "OpenGL ms", "ratio"], rows)


def section_images(rep: Report, cat, work: Path, threads: int, quick: bool,
                   pov: str | None, plots: Path | None) -> None:
    rep.section("Image agreement with POV-Ray (16 samples a pixel, regular 4x4 grid)")
    if pov is None:
        rep.note(f"skipped: POV-Ray not found ({povray.INSTALL_HINT})")
        return
    import numpy as np
    from PIL import Image

    import scanray
    from scanray.image.tonemap import to_8bit

    w, h = (320, 240) if quick else (640, 480)
    rows = []
    for name in ("whitted", "bunny"):
        bs = cat[name]
        if not bs.available:
            continue
        opts = {"width": w, "height": h, "threads": threads}
        s16 = scanray.render(bs.scene_file, spp=16, aa="stratified", jitter=False, **opts)
        s1 = scanray.render(bs.scene_file, **opts)
        a = to_8bit(s16.image).astype(np.float64)
        # POV-Ray's +AM1 averages the pixel-centre sample it traced first with the 4x4 grid
        a17 = to_8bit((16 * s16.image + s1.image) / 17).astype(np.float64)
        out = work / f"{name}-povray-aa.png"
        povray.render(pov, bs.pov_file, out, w, h, threads, aa16=True, library=(work,))
        b = np.asarray(Image.open(out).convert("RGB"), dtype=np.float64)
        out1 = work / f"{name}-povray-1spp.png"
        povray.render(pov, bs.pov_file, out1, w, h, threads, library=(work,))
        b1 = np.asarray(Image.open(out1).convert("RGB"), dtype=np.float64)
        mad, psnr = image_difference(a, b)
        _, psnr17 = image_difference(a17, b)
        _, psnr1 = image_difference(to_8bit(s1.image).astype(np.float64), b1)
        rows.append([f"{name} {w}x{h}", fmt(mad, ".3f"), fmt(psnr, ".1f"),
                     "yes" if psnr >= PSNR_TARGET_DB else "NO", fmt(psnr17, ".1f"),
                     fmt(psnr1, ".1f")])
        rep.data.setdefault("images", {})[name] = {"mad": mad, "psnr": psnr,
                                                   "psnr_17": psnr17, "psnr_1spp": psnr1}
        if plots is not None:
            side_by_side(plots / f"{name}_scanray_vs_povray.png", a, b, name, psnr)
    rep.table(["scene", "mean |diff| (0-255)", "PSNR dB", f">= {PSNR_TARGET_DB:.0f} dB",
               "PSNR, 17-sample mix", "PSNR at 1 spp"], rows)
    rep.note("sRGB 8-bit images compared as written: scanray spp=16 jitter off against "
             "POV-Ray +A0.0 +AM1 +R4 -J. '17-sample mix': scanray's (16 x 16-spp + 1-spp) / "
             "17, the average POV-Ray's method 1 takes (its first, pixel-centre sample "
             "included). '1 spp': both without antialiasing.")


def image_difference(a, b) -> tuple[float, float]:
    """(mean absolute difference, PSNR in dB) of two 8-bit-valued float images."""
    import numpy as np

    mad = float(np.mean(np.abs(a - b)))
    mse = float(np.mean((a - b) ** 2))
    return mad, (10 * float(np.log10(255.0 ** 2 / mse)) if mse > 0 else float("inf"))


# ---------------------------------------------------------------- plots

def _plt():
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        return plt
    except ImportError:
        return None


def side_by_side(path: Path, a, b, name: str, psnr: float) -> None:
    import numpy as np

    plt = _plt()
    if plt is None:
        return
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
    diff = np.clip(np.abs(a - b).mean(axis=2) * 8, 0, 255)
    for k, (img, title) in enumerate(((a, "scanray"), (b, "POV-Ray 3.7"),
                                      (diff, "|difference| x 8"))):
        ax[k].imshow(img.astype(np.uint8), cmap="magma" if k == 2 else None)
        ax[k].set_title(title)
        ax[k].axis("off")
    fig.suptitle(f"{name}: 16 samples a pixel, PSNR {psnr:.1f} dB")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def plot_growth(path: Path, rep: Report) -> None:
    plt = _plt()
    if plt is None:
        return
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    for accel, d in rep.data.get("accels", {}).items():
        ns = sorted(d)
        ax[0].plot(ns, [d[n] for n in ns], "o-", label=accel)
    ax[0].set_title("scanray in one process: build + render")
    peers = rep.data.get("peers", {})
    keys = sorted((int(k.split()[0].split("-")[1]), k) for k in peers if k.startswith("spher"))
    for who, col, style in (("scanray", "wall_seconds", "o-"), ("scanray", "trace_seconds",
                                                               "o--"),
                            ("povray", "wall_seconds", "s-"), ("povray", "trace_seconds",
                                                               "s--")):
        pts = [(n, median_of(peers[k].get(who, [{}]), col)) for n, k in keys]
        pts = [(n, t) for n, t in pts if t is not None]
        if pts:
            ax[1].plot([q[0] for q in pts], [q[1] for q in pts], style,
                       label=f"{who} {col.split('_')[0]}")
    ax[1].set_title("whole process against POV-Ray")
    for a in ax:
        a.set_xscale("log")
        a.set_yscale("log")
        a.set_xlabel("spheres N")
        a.set_ylabel("seconds")
        a.grid(True, which="both", alpha=0.3)
        if a.lines:
            a.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


# ---------------------------------------------------------------- main

def versions(pov: str | None) -> dict[str, str]:
    import numba
    import numpy

    import scanray

    v = {"scanray": scanray.__version__, "numba": numba.__version__, "numpy": numpy.__version__,
         "POV-Ray": povray.version(pov) if pov else "not installed"}
    for mod in ("embreex", "trimesh", "moderngl", "matplotlib"):
        try:
            m = __import__(mod)
            v[mod] = getattr(m, "__version__", "installed")
        except ImportError:
            v[mod] = f"not installed ({PIP_HINT})"
    return v


def write_results(path: Path, rep: Report, mode: str, facts: dict, vers: dict,
                  seconds: float) -> None:
    head = [f"# Benchmark results ({mode})\n",
            "Generated by `python benchmarks/run.py`; do not edit by hand.\n",
            f"- date: {datetime.datetime.now().isoformat(timespec='seconds')}",
            *[f"- {k}: {v}" for k, v in facts.items()],
            *[f"- {k}: {v}" for k, v in vers.items()],
            f"- whole benchmark: {seconds:.0f} s\n"]
    path.write_text("\n".join(head) + "\n".join(rep.md) + "\n")


SECTIONS = ("compile", "peers", "accels", "raycast", "raster", "images")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="a few minutes: small images, 3 runs")
    ap.add_argument("--runs", type=int, default=None,
                    help="timed runs per contender (default 5, --quick 3; at least 3)")
    ap.add_argument("--threads", type=int, default=os.cpu_count() or 1,
                    help="threads for every renderer (default: all cores)")
    ap.add_argument("--only", default=",".join(SECTIONS),
                    help=f"comma-separated sections: {','.join(SECTIONS)}")
    ap.add_argument("--compile", dest="compile", action="store_true", default=None,
                    help="measure the first-run compile in --quick too (it takes minutes)")
    ap.add_argument("--workdir", type=Path,
                    default=Path(tempfile.gettempdir()) / "scanray-bench",
                    help="generated scenes and images (default: <tmp>/scanray-bench)")
    ap.add_argument("--results", type=Path, default=HERE / "RESULTS.md")
    ap.add_argument("--plots", type=Path, default=HERE / "plots")
    models.add_argument(ap)
    a = ap.parse_args(argv)
    models.use(a)
    runs = a.runs or (3 if a.quick else 5)
    if runs < 3:
        ap.error("--runs must be at least 3 (the medians need them)")
    only = {s.strip() for s in a.only.split(",") if s.strip()}
    if unknown := only - set(SECTIONS):
        ap.error(f"unknown section(s): {', '.join(sorted(unknown))}")
    if a.quick and not a.compile:
        only.discard("compile")
    t_start = time.perf_counter()
    a.workdir.mkdir(parents=True, exist_ok=True)
    a.plots.mkdir(parents=True, exist_ok=True)
    pov = povray.find()
    facts, vers = common.machine(), versions(pov)
    mode = "--quick" if a.quick else "full"
    print(f"scanray peer benchmarks ({mode}), {a.threads} thread(s)")
    for k, v in {**facts, **vers}.items():
        print(f"  {k}: {v}")
    if pov is None:
        print(f"  POV-Ray: skipped ({povray.INSTALL_HINT})")
    print("  writing scenes ...", flush=True)
    cat = make.ensure(a.workdir)
    rep = Report()
    # one warm-up render so that no timed run loads or compiles kernels the first time
    scanray_process(cat["whitted"].scene_file, a.workdir, 64, 48, a.threads)
    if "compile" in only:
        section_compile(rep, cat, a.workdir, a.threads)
    elif a.quick:
        rep.note("\n(first-run compile not measured in --quick; add --compile)")
    if "peers" in only:
        section_peers(rep, cat, a.workdir, a.threads, runs, a.quick, pov)
    if "accels" in only:
        section_accels(rep, cat, a.threads, 1 if a.quick else 3, a.quick)
    if "raycast" in only:
        section_raycast(rep, a.threads, a.quick)
    if "raster" in only:
        section_raster(rep, a.threads, a.quick)
    if "images" in only:
        section_images(rep, cat, a.workdir, a.threads, a.quick, pov, a.plots)
    if "peers" in only or "accels" in only:
        plot_growth(a.plots / "spheres_time_vs_n.png", rep)
    if _plt() is None:
        print(f"\nplots skipped: matplotlib not installed ({PIP_HINT})")
    seconds = time.perf_counter() - t_start
    write_results(a.results, rep, mode, facts, vers, seconds)
    print(f"\nwhole benchmark {seconds:.0f} s; wrote {a.results} and {a.plots}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
