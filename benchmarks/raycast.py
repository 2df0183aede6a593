"""Ray casting throughput: scanray's BVH against Intel Embree (embreex) and trimesh's NumPy
ray engine, on the same rays, plus BVH build times.

    python benchmarks/raycast.py            # bunny 1920x1080 primary + 2M incoherent rays
    python benchmarks/raycast.py --quick    # 480x270 primary, 200k incoherent rays

The bunny ships in ``examples/models`` (benchmarks/models.py). Every rate is Mrays/s over
the public call (validation included), best of
``--repeat`` runs; Embree's ``run`` is single-threaded in embreex. The million-triangle
build uses the bunny subdivided twice (trimesh.remesh.subdivide).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

import numba
import numpy as np

from scanray.accel import bvh
from scanray.raycaster import RayCaster
from scanray.scene.pack import single_mesh

sys.path.insert(0, str(Path(__file__).resolve().parent))
import models  # noqa: E402

#: the folder of the shipped bunny
MODELS = models.SHIPPED


def load_mesh(name: str):
    import trimesh

    m = trimesh.load(models.find(name) or MODELS / name, force="mesh", process=False)
    return np.asarray(m.vertices, dtype=np.float64), np.asarray(m.faces, dtype=np.int64)


def primary_rays(v: np.ndarray, width: int, height: int, fov: float = 40.0):
    """A pinhole camera on +z of the mesh framing its bounding box: (eye (3,), dirs)."""
    lo, hi = v.min(axis=0), v.max(axis=0)
    centre = (lo + hi) / 2
    tan = math.tan(math.radians(fov) / 2)
    aspect = width / height
    half = (hi - lo) / 2
    dist = 1.1 * max(half[1] / tan, half[0] / (tan * aspect)) + half[2]
    eye = centre + np.array([0.0, 0.0, dist])
    x = (2 * (np.arange(width) + 0.5) / width - 1) * tan * aspect
    y = (1 - 2 * (np.arange(height) + 0.5) / height) * tan
    d = np.empty((height, width, 3))
    d[..., 0] = x[None, :]
    d[..., 1] = y[:, None]
    d[..., 2] = -1.0
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    return eye, d.reshape(-1, 3)


def incoherent_rays(v: np.ndarray, n: int, seed: int = 1):
    """Origins on a sphere around the mesh aimed at random points of its box."""
    rng = np.random.default_rng(seed)
    lo, hi = v.min(axis=0), v.max(axis=0)
    centre = (lo + hi) / 2
    radius = np.linalg.norm(hi - lo) / 2
    o = rng.normal(size=(n, 3))
    o = centre + 2 * radius * o / np.linalg.norm(o, axis=1, keepdims=True)
    target = lo + rng.random((n, 3)) * (hi - lo)
    d = target - o
    return o, d / np.linalg.norm(d, axis=1, keepdims=True)


def best_time(fn, repeat: int) -> float:
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def embree_scene(v, f):
    try:
        from embreex import rtcore_scene
        from embreex.mesh_construction import TriangleMesh
    except ImportError:
        return None
    scene = rtcore_scene.EmbreeScene()
    TriangleMesh(scene, v.astype(np.float32), f.astype(np.int32))
    # embreex commits (builds) on the first query
    scene.run(np.zeros((1, 3), np.float32), np.ones((1, 3), np.float32))
    return scene


def embree_build_seconds(v, f, repeat: int) -> float | None:
    try:
        from embreex import rtcore_scene
        from embreex.mesh_construction import TriangleMesh
    except ImportError:
        return None
    vv = v.astype(np.float32)
    ff = f.astype(np.int32)
    o = np.zeros((1, 3), np.float32)

    def go():
        s = rtcore_scene.EmbreeScene()
        TriangleMesh(s, vv, ff)
        s.run(o, o + 1)

    return best_time(go, repeat)


def row(name: str, n_rays: int, seconds: float, ref: float | None) -> None:
    rate = n_rays / seconds / 1e6
    ratio = f"{rate / ref:7.3f}x" if ref else "      -"
    print(f"  {name:34s} {rate:9.4f} Mrays/s  {ratio} of Embree")


def bench_rays(label, v, f, caster, origins, dirs, repeat, trimesh_rays, threads=None):
    """Print and return the best seconds of ``repeat`` runs on the same rays, by contender:
    ``{"rays": n, "seconds": {name: s}, "mrays": {name: Mrays/s}}``. The names are
    ``scanray bvh, K thread(s)`` for K in ``threads`` (default 1 and all of Numba's) and
    ``embree (embreex, 1 thread)`` where embreex imports; ``trimesh_rays=0`` skips trimesh."""
    n = len(dirs)
    o_full = np.ascontiguousarray(np.broadcast_to(origins, dirs.shape))
    print(f"\n{label}: {n:,} rays, {len(f):,} triangles")
    t_hit, prim = caster.closest(origins, dirs)
    print(f"  hit fraction {(prim >= 0).mean():.3f}; nodes/ray "
          f"{caster.stats()['nodes_visited'] / n:.1f}, tests/ray "
          f"{caster.stats()['intersection_tests'] / n:.1f}")
    all_threads = numba.config.NUMBA_NUM_THREADS

    def scanray_with(threads):
        def go():
            numba.set_num_threads(threads)
            caster.closest(origins, dirs)
            numba.set_num_threads(all_threads)
        return go

    # the candidates run in turn within every repeat, so that a load that comes and goes
    # on a shared machine weighs on all of them alike
    runs = {f"scanray bvh, {k} thread(s)": scanray_with(k)
            for k in sorted(threads or {1, all_threads})}
    scene = embree_scene(v, f)
    if scene is not None:
        o32 = o_full.astype(np.float32)
        d32 = dirs.astype(np.float32)
        prim_e = scene.run(o32, d32)
        runs["embree (embreex, 1 thread)"] = lambda: scene.run(o32, d32)
    best = dict.fromkeys(runs, math.inf)
    for _ in range(repeat):
        for name, fn in runs.items():
            t = time.perf_counter()
            fn()
            best[name] = min(best[name], time.perf_counter() - t)
    ref = n / best["embree (embreex, 1 thread)"] / 1e6 if scene is not None else None
    for name, secs in best.items():
        row(name, n, secs, ref)
    if scene is not None:
        print(f"  same triangle as embree (float32) on {100 * np.mean(prim_e == prim):.2f}% "
              "of rays")
    else:
        print("  embree: embreex not importable, skipped (pip install embreex)")
    result = {"rays": n, "seconds": best, "mrays": {k: n / s / 1e6 for k, s in best.items()}}
    if not trimesh_rays:
        return result
    try:
        import trimesh
        from trimesh.ray.ray_triangle import RayMeshIntersector

        mesh = trimesh.Trimesh(v, f, process=False)
        sel = np.linspace(0, n - 1, min(n, trimesh_rays)).astype(np.int64)
        eng = RayMeshIntersector(mesh)
        eng.intersects_first(o_full[sel[:10]], dirs[sel[:10]])  # builds its r-tree
        tt = best_time(lambda: eng.intersects_first(o_full[sel], dirs[sel]), 1)
        row(f"trimesh numpy engine ({len(sel):,} rays)", len(sel), tt, ref)
    except ImportError as e:
        print(f"  trimesh numpy engine: skipped ({e})")
    return result


def bench_build(name, v, f, repeat):
    """Print and return the best build seconds: {"scanray": s, "embree": s or None}."""
    packed = single_mesh(v, f)
    tb = best_time(lambda: bvh.build(packed), repeat)
    te = embree_build_seconds(v, f, repeat)
    info = bvh.describe(bvh.build(packed))
    line = f"  {name:24s} {len(f):>10,} tris  scanray {tb:7.3f} s"
    if te is not None:
        line += f"   embree {te:7.3f} s   ratio {tb / te:5.2f}"
    print(line + f"   ({info['nodes']:,} nodes, depth {info['depth']}, "
          f"{info['memory_bytes'] / 2**20:.1f} MiB; "
          f"{(packed.nbytes + info['memory_bytes']) / len(f):.0f} B a triangle with the mesh)")
    return {"scanray": tb, "embree": te}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small run (seconds)")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    if not (MODELS / "stanford-bunny.obj").exists():
        print(f"benchmark skipped: no meshes at {MODELS}")
        return 0
    w, h = (480, 270) if args.quick else (1920, 1080)
    n_inc = 200_000 if args.quick else 2_000_000
    v, f = load_mesh("stanford-bunny.obj")
    print(f"scanray ray casting benchmark, {os.cpu_count()} CPUs, numba "
          f"{numba.__version__}, {numba.config.NUMBA_NUM_THREADS} threads")
    # builds first, pinned to one CPU before Embree or Numba start any worker threads
    # (new threads inherit the affinity of the thread that starts them)
    print("\nBVH build (one CPU)")
    cpus = os.sched_getaffinity(0) if hasattr(os, "sched_setaffinity") else None
    if cpus:
        os.sched_setaffinity(0, {min(cpus)})
    bench_build("bunny", v, f, args.repeat)
    if not args.quick:
        import trimesh

        vv, ff = v, f
        for _ in range(2):
            vv, ff = trimesh.remesh.subdivide(vv, ff)
        bench_build("bunny subdivided x2", vv, ff, args.repeat)
    if cpus:
        os.sched_setaffinity(0, cpus)

    caster = RayCaster(v, f, accel="bvh")
    caster.closest(np.zeros(3), np.ones((4, 3)))  # compile / load the kernels
    eye, dirs = primary_rays(v, w, h)
    bench_rays(f"bunny primary {w}x{h}", v, f, caster, eye, dirs, args.repeat, 500)
    o, d = incoherent_rays(v, n_inc)
    bench_rays("bunny incoherent", v, f, caster, o, d, args.repeat, 500)
    return 0


if __name__ == "__main__":
    sys.exit(main())
