"""Accelerators against scene size, and the cell-size trade-off of grid and octree.

    python benchmarks/accel.py            # spheres N = 10 .. 100,000; meshes 1.3k .. 1.1M
    python benchmarks/accel.py --quick    # about a minute (once the Numba cache is warm)

(a) Primary rays of a pinhole camera (scanray.camera.primary_ray) cast through
    accel.traverse.closest_hit in a prange kernel over image rows, for every accelerator
    (the kernel compiled for each one, ``traverse.specialised``: every query inlined alike):
    cast time per ray, intersection tests per ray and nodes (cells) visited per ray, against
    N random spheres and against meshes (an icosphere, Spot, the Stanford bunny, and the
    bunny subdivided with trimesh to 278k and 1.1M triangles), one line per accelerator.
    Brute force and bsphere are O(N) per ray and stop at N = 10,000 (quick: 1,000).
(b) The textbook trade-off (e.g. Glassner, An Introduction to Ray Tracing, ch. 6): smaller
    cells mean fewer tests per ray but more cells to step through; octree ``max_prims`` and
    grid ``grid_lambda`` are swept on the bunny and the 10k-sphere scene.

(c) ``--auto``: where the default ``accel = "auto"`` switches from brute force to the BVH
    (scanray.accel.BRUTE_FORCE_MAX): whole Whitted renders (shadows, mirrors, glass) of
    N = 2 .. 32 random spheres over a checkered plane, ``none`` against ``bvh``, one
    thread, best of ``--repeat``; only this part runs.

Timings are the best of ``--repeat`` (5) casts after one untimed cast (which also loads or
compiles the kernel); build time is one build. Casts of a few milliseconds are at the mercy
of the scheduler on a busy machine; the test and node counts per ray are exact and do not
depend on load. Prints tables, writes PNG plots into
benchmarks/plots/ (accel_vs_n.png, accel_cell_size.png). The bunny ships in
examples/models; Spot is read from ``--models DIR`` / ``$SCANRAY_MODELS`` (benchmarks/models.py)
and its rows are skipped with a message naming the missing file when it is not there.
"""

from __future__ import annotations

import argparse
import functools
import math
import sys
import time
from pathlib import Path

import numba
import numpy as np
from numba import prange

from scanray import stats
from scanray._jit import jit
from scanray.accel import traverse
from scanray.accel.traverse import closest_hit, specialised
from scanray.camera import pack_camera, primary_ray
from scanray.scene import model as m
from scanray.scene.pack import pack

sys.path.insert(0, str(Path(__file__).resolve().parent))
import models  # noqa: E402

PLOTS = Path(__file__).resolve().parent / "plots"
KINDS = ("none", "bsphere", "bvh", "grid", "octree")


@jit(parallel=True)
def cast_primary(A, S, cam, width, height, depth, C):
    """depth (height, width) float64 <- t of every pixel's primary ray (inf where missed);
    C (height, N_COUNTERS) int64 gets one counter row per image row."""
    for j in prange(height):
        c = C[j]
        for i in range(width):
            o, d = primary_ray(cam, i + 0.5, j + 0.5)
            t, _, _, _ = closest_hit(A, S, o, d, 0.0, math.inf, False, c)
            depth[j, i] = t
            c[stats.RAYS_PRIMARY] += 1


def framed_camera(lo, hi, width, height) -> np.ndarray:
    """A 40-degree camera in front of the box (lo, hi), framing it."""
    centre = (lo + hi) / 2
    size = float(np.linalg.norm(hi - lo))
    eye = centre + np.array([0.35, 0.25, 1.0]) * 1.4 * size
    cam = m.Camera(position=tuple(eye), look_at=tuple(centre), up=(0.0, 1.0, 0.0), fov=40.0,
                   width=width, height=height)
    return pack_camera(cam)


def sphere_scene(n: int, seed: int = 0):
    """n spheres in the unit cube, radii scaled so that they fill ~20% of its volume."""
    rng = np.random.default_rng(seed)
    r = (0.2 * 3 / (4 * math.pi * n)) ** (1 / 3)
    c = rng.uniform(0, 1, (n, 3))
    rad = r * rng.uniform(0.5, 1.5, n)
    objs = [m.Sphere("sphere", center=tuple(c[k]), radius=float(rad[k])) for k in range(n)]
    return pack(m.Scene(materials={"default": m.Material()}, objects=objs))


@functools.lru_cache(maxsize=2)
def mesh_scenes(quick: bool):
    """(name, packed) of the meshes, smallest first (spot only where models.find finds it)."""
    import trimesh

    from scanray.scene.pack import single_mesh

    out = []
    ico = trimesh.creation.icosphere(subdivisions=3)
    out.append(("icosphere", single_mesh(ico.vertices, ico.faces)))
    for name in ("spot", "stanford-bunny"):
        path = models.find(f"{name}.obj")
        if path is None:
            print(f"({models.missing(f'{name}.obj')})")
            continue
        mesh = trimesh.load(path, force="mesh", process=False)
        out.append((name, single_mesh(mesh.vertices, mesh.faces)))
    if not quick:
        v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
        for k in (1, 2):
            v, f = trimesh.remesh.subdivide(v, f)
            out.append((f"bunny/{4 ** k}", single_mesh(v, f)))
    return out


def measure(packed, kind, width, height, repeat, **options) -> dict:
    t0 = time.perf_counter()
    A = traverse.build(packed, kind, **options)
    build_s = time.perf_counter() - t0
    lo, hi = packed.bounds
    cam = framed_camera(lo, hi, width, height)
    S = packed.arrays
    C = stats.new(height)
    depth = np.empty((height, width))
    kernel = specialised(cast_primary, A)
    kernel(A, S, cam, width, height, depth, C)  # loads (or compiles) the kernel
    best = math.inf
    for _ in range(repeat):
        C[:] = 0
        t0 = time.perf_counter()
        kernel(A, S, cam, width, height, depth, C)
        best = min(best, time.perf_counter() - t0)
    tot = C.sum(axis=0)
    rays = width * height
    return {"kind": kind, "n": packed.n_prims, "build_s": build_s, "cast_s": best,
            "us_per_ray": 1e6 * best / rays, "tests_per_ray": tot[stats.TESTS] / rays,
            "nodes_per_ray": tot[stats.NODES] / rays,
            "hit_fraction": float(np.isfinite(depth).mean()), "depth": depth}


def print_rows(title, rows, extra=""):
    print(f"\n{title}")
    print(f"{'scene':>16} {'N':>9} {'accel':>8} {extra:>10} {'build s':>8} {'us/ray':>9} "
          f"{'tests/ray':>10} {'nodes/ray':>10} {'hit %':>6}")
    for r in rows:
        print(f"{r['scene']:>16} {r['n']:>9} {r['kind']:>8} {str(r.get('param', '')):>10} "
              f"{r['build_s']:>8.3f} {r['us_per_ray']:>9.2f} {r['tests_per_ray']:>10.1f} "
              f"{r['nodes_per_ray']:>10.1f} {100 * r['hit_fraction']:>6.1f}")


def check_same(rows):
    """Every accelerator's depth image equals brute force's (or bvh's beyond brute force)."""
    by_scene = {}
    for r in rows:
        by_scene.setdefault(r["scene"], []).append(r)
    for scene, rs in by_scene.items():
        ref = next((r for r in rs if r["kind"] == "none"), rs[0])
        for r in rs:
            if not np.array_equal(r["depth"], ref["depth"]):
                print(f"WARNING: {scene}: {r['kind']} differs from {ref['kind']}")


def part_a(args, width, height):
    ns = [10, 100, 1000, 10000] if args.quick else [10, 100, 1000, 10000, 100000]
    linear_max = 1000 if args.quick else 10000
    rows = []
    for n in ns:
        packed = sphere_scene(n)
        for kind in KINDS:
            if kind in ("none", "bsphere") and n > linear_max:
                continue
            rows.append({"scene": f"spheres-{n}", **measure(packed, kind, width, height,
                                                            args.repeat)})
    print_rows(f"(a) spheres, {width}x{height} primary rays", rows)
    check_same(rows)
    mrows = []
    for name, packed in mesh_scenes(bool(args.quick)):
        for kind in KINDS:
            if kind in ("none", "bsphere") and packed.n_prims > linear_max:
                continue
            mrows.append({"scene": name, **measure(packed, kind, width, height, args.repeat)})
    print_rows(f"(a) meshes, {width}x{height} primary rays", mrows)
    check_same(mrows)
    return rows, mrows


def part_b(args, width, height, meshes):
    scenes = [("spheres-10000", sphere_scene(10000))]
    bunny = [p for name, p in meshes if name == "stanford-bunny"]
    if bunny:
        scenes.append(("stanford-bunny", bunny[0]))
    mps = [1, 2, 4, 8, 16, 32, 64] if not args.quick else [1, 4, 16, 64]
    lams = [0.125, 0.5, 1, 2, 4, 8, 16, 32] if not args.quick else [0.125, 1, 4, 32]
    rows = []
    for scene, packed in scenes:
        for mp in mps:
            r = measure(packed, "octree", width, height, args.repeat, max_prims=mp)
            rows.append({"scene": scene, "param": f"mp={mp}", "x": mp, **r})
        for lam in lams:
            r = measure(packed, "grid", width, height, args.repeat, grid_lambda=lam)
            rows.append({"scene": scene, "param": f"lam={lam}", "x": lam, **r})
    print_rows(f"(b) cell size, {width}x{height} primary rays", rows, extra="param")
    return rows


def plot(a_rows, m_rows, b_rows, out: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(2, 2, figsize=(11, 8))
    for col, (rows, label) in enumerate(((a_rows, "spheres"), (m_rows, "triangles"))):
        for kind in KINDS:
            rs = [r for r in rows if r["kind"] == kind]
            if not rs:
                continue
            n = [r["n"] for r in rs]
            ax[0, col].loglog(n, [r["us_per_ray"] for r in rs], "o-", label=kind)
            ax[1, col].loglog(n, [max(r["tests_per_ray"], 1e-2) for r in rs], "o-", label=kind)
        ax[0, col].set_title(f"primary rays vs number of {label}")
        ax[0, col].set_ylabel("cast time per ray (us)")
        ax[1, col].set_ylabel("intersection tests per ray")
        ax[1, col].set_xlabel(f"N ({label})")
        ax[0, col].legend()
        ax[0, col].grid(True, which="both", alpha=0.3)
        ax[1, col].grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "accel_vs_n.png", dpi=110)
    plt.close(fig)

    scenes = sorted({r["scene"] for r in b_rows})
    fig, ax = plt.subplots(len(scenes), 2, figsize=(11, 4 * len(scenes)), squeeze=False)
    for i, scene in enumerate(scenes):
        for j, (kind, xlabel) in enumerate((("octree", "octree max_prims"),
                                            ("grid", "grid lambda (cells per primitive)"))):
            rs = [r for r in b_rows if r["scene"] == scene and r["kind"] == kind]
            x = [r["x"] for r in rs]
            a = ax[i, j]
            a.semilogx(x, [r["us_per_ray"] for r in rs], "o-", color="k", label="us / ray")
            a.set_xlabel(xlabel)
            a.set_ylabel("cast time per ray (us)")
            a.set_title(f"{scene}: {kind}")
            b = a.twinx()
            b.semilogx(x, [r["tests_per_ray"] for r in rs], "s--", color="tab:blue",
                       label="tests / ray")
            b.semilogx(x, [r["nodes_per_ray"] for r in rs], "^--", color="tab:red",
                       label="cells or nodes / ray")
            b.set_ylabel("per ray")
            lines = a.get_lines() + b.get_lines()
            a.legend(lines, [ln.get_label() for ln in lines], loc="upper center")
    fig.tight_layout()
    fig.savefig(out / "accel_cell_size.png", dpi=110)
    plt.close(fig)


AUTO_NS = (2, 3, 4, 6, 8, 12, 16, 32)


def auto_scene(n: int) -> dict:
    """N random spheres (mirror, glass or checkered) over the Whitted scene's floor."""
    import copy

    from scanray.scene.builtin import DEFAULT_SCENE

    scene = copy.deepcopy(DEFAULT_SCENE)
    rng = np.random.default_rng(n)
    objs = [o for o in scene["objects"] if o["kind"] == "plane"]
    for _ in range(n):
        objs.append({"kind": "sphere", "radius": float(rng.uniform(0.2, 0.6)),
                     "center": [float(rng.uniform(-2.5, 2.5)), float(rng.uniform(0.3, 2.5)),
                                float(rng.uniform(-1, 4))],
                     "material": str(rng.choice(["mirror", "glass", "floor"]))})
    scene["objects"] = objs
    return scene


def part_c(args) -> None:
    import scanray
    from scanray.accel import BRUTE_FORCE_MAX

    w, h = (240, 180) if args.quick else (480, 360)
    print(f"\n(c) Whitted renders {w}x{h}, 1 thread: brute force against the BVH "
          f"(auto picks none up to {BRUTE_FORCE_MAX} bounded primitives)")
    print(f"{'spheres':>8} {'none ms':>9} {'bvh ms':>9} {'none/bvh':>9}")
    for n in AUTO_NS:
        scene = auto_scene(n)
        best = {}
        for kind in ("none", "bvh"):
            scanray.render(scene, accel=kind, threads=1, width=w, height=h)  # kernel load
            best[kind] = min(scanray.render(scene, accel=kind, threads=1, width=w,
                                            height=h).stats["seconds"]
                             for _ in range(args.repeat))
        print(f"{n:>8} {best['none'] * 1e3:>9.1f} {best['bvh'] * 1e3:>9.1f} "
              f"{best['none'] / best['bvh']:>9.2f}")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="smaller images and scenes (~1 min)")
    ap.add_argument("--repeat", type=int, default=None, help="timed casts per case (best of)")
    ap.add_argument("--out", type=Path, default=PLOTS, help="folder for the PNG plots")
    ap.add_argument("--threads", type=int, default=None, help="Numba threads (default: all)")
    ap.add_argument("--auto", action="store_true",
                    help="only (c): where auto switches from brute force to the BVH")
    models.add_argument(ap)
    args = ap.parse_args(argv)
    models.use(args)
    args.repeat = args.repeat or 5
    if args.auto:
        part_c(args)
        return
    if args.threads:
        numba.set_num_threads(args.threads)
    width, height = (128, 96) if args.quick else (320, 240)
    print(f"threads: {numba.get_num_threads()}")
    t0 = time.perf_counter()
    a_rows, m_rows = part_a(args, width, height)
    meshes = mesh_scenes(True)
    b_rows = part_b(args, width, height, meshes)
    plot(a_rows, m_rows, b_rows, args.out)
    print(f"\nplots in {args.out}; {time.perf_counter() - t0:.0f} s in all")


if __name__ == "__main__":
    main()
