"""Tiles on dask.distributed: speed-up of N worker processes over the single-process render,
and what one task costs.

    python benchmarks/distributed.py                 # showcase 400x250 spp 4, 1 and 2 workers
    python benchmarks/distributed.py --workers 1,2,4,8 --width 960 --height 600
    python benchmarks/distributed.py --cold          # also: a worker's first task, cold cache

Every contender renders the same heavy scene (examples/showcase.toml: the teapot, glass and
mirrors, ray trees 8 deep) and must give the single-process image bit for bit. The
single-process render uses all cores (Numba threads); ``local:N`` runs N worker processes,
each task's kernel on cores/N threads, so the speed-up on one machine shows the price of the
cluster path, while several machines would add their cores. Times are the best of
``--repeat`` runs after a warm-up that loads the kernels on every worker (Numba's on-disk
cache). The per-task overhead is the slope of render time against the number of tasks for a
light render cut into ever more tasks. ``--cold`` starts workers with an empty
``NUMBA_CACHE_DIR`` and times their first task (the compile a worker without the shared
cache pays once).
"""

from __future__ import annotations

import argparse
import os
import pickle
import platform
import sys
import tempfile
import time
from pathlib import Path

# this file is named like the dask package it measures: keep its folder off the import path
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]

import numpy as np  # noqa: E402

from scanray.job import prepare  # noqa: E402
from scanray.tiles.distributed import connect, slim_job  # noqa: E402
from scanray.tiles.tiled import render_job  # noqa: E402

SCENE = Path(__file__).resolve().parents[1] / "examples" / "showcase.toml"


def best(fn, repeat: int) -> tuple[float, object]:
    out, secs = None, []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        secs.append(time.perf_counter() - t0)
    return min(secs), out


def local_render(job) -> np.ndarray:
    img, aov = job.new_buffers()
    job.run_tiles(job.tiles, img, aov)
    return img


def speedups(args, cores: int) -> None:
    import numba

    job = prepare(str(SCENE), width=args.width, height=args.height, spp=args.spp,
                  tile_size=args.tile_size, quiet=True)
    payload = len(pickle.dumps(slim_job(job), protocol=5))
    print(f"scene {SCENE.name} {args.width}x{args.height} spp {args.spp}, "
          f"{len(job.tiles)} tiles of {args.tile_size}px, {job.packed.n_prims} primitives, "
          f"scattered job {payload / 1e6:.2f} MB")
    local_render(job)  # warm (compile or load from the cache)
    t_all, ref = best(lambda: local_render(job), args.repeat)
    numba.set_num_threads(1)
    t_one, _ = best(lambda: local_render(job), args.repeat)
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    rows = [("single process", cores, t_all, True), ("single process", 1, t_one, True)]
    for n in args.workers:
        t0 = time.perf_counter()
        with connect(f"local:{n}") as cl:
            cl.client.wait_for_workers(n, timeout=120)
            start = time.perf_counter() - t0
            t0 = time.perf_counter()
            render_job(job, cluster=cl)  # every worker loads the kernels
            warm = time.perf_counter() - t0
            t, r = best(lambda cl=cl: render_job(job, cluster=cl), args.repeat)
            same = bool(np.array_equal(r.image, ref))
            rows.append((f"local:{n} ({cl.threads} thr/worker)", n, t, same))
            print(f"  local:{n}: cluster start {start:.2f} s, first render (kernels load on "
                  f"each worker) {warm:.2f} s")
    print(f"\n| contender | processes or threads | seconds | vs {cores} threads | vs 1 thread "
          "| identical |")
    print("|---|---|---|---|---|---|")
    for name, n, t, same in rows:
        print(f"| {name} | {n} | {t:.3f} | {t_all / t:.2f}x | {t_one / t:.2f}x | "
              f"{'yes' if same else 'NO'} |")


def overhead(args) -> None:
    """Render time against task count for a light render: the slope is one task's cost."""
    job = prepare(str(SCENE), width=200, height=125, spp=1, tile_size=4, quiet=True)
    ref = local_render(job)
    n = len(job.tiles)
    counts = sorted({2, 8, 32, 128, 512, n})
    print(f"\nper-task overhead: showcase 200x125, {n} tiles of 4px, local:2")
    print("| tasks | tiles a task | seconds | ms a task |")
    print("|---|---|---|---|")
    with connect("local:2") as cl:
        cl.client.wait_for_workers(2, timeout=120)
        render_job(job, cluster=cl)
        pts = []
        for k in counts:
            per = -(-n // k)
            t, r = best(lambda cl=cl, per=per: render_job(job, cluster=cl,
                                                          tiles_per_task=per), args.repeat)
            assert np.array_equal(r.image, ref)
            tasks = -(-n // per)
            pts.append((tasks, t))
            print(f"| {tasks} | {per} | {t:.3f} | {1000 * t / tasks:.2f} |")
    x, y = np.array(pts, dtype=float).T
    slope, icpt = np.polyfit(x, y, 1)
    print(f"fit: {icpt:.3f} s + {1000 * slope:.2f} ms a task")


def cold(args) -> None:
    """A worker's first task with an empty Numba cache: the compile it pays once."""
    job = prepare(str(SCENE), width=64, height=40, spp=1, quiet=True)
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["NUMBA_CACHE_DIR"] = tmp  # the spawned workers inherit it
        try:
            with connect("local:1") as cl:
                cl.client.wait_for_workers(1, timeout=120)
                t0 = time.perf_counter()
                render_job(job, cluster=cl)
                first = time.perf_counter() - t0
                t0 = time.perf_counter()
                render_job(job, cluster=cl)
                second = time.perf_counter() - t0
        finally:
            del os.environ["NUMBA_CACHE_DIR"]
    print(f"\ncold worker: first task {first:.1f} s (compiles the kernels), next render "
          f"{second:.2f} s")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--width", type=int, default=400)
    ap.add_argument("--height", type=int, default=250)
    ap.add_argument("--spp", type=int, default=4)
    ap.add_argument("--tile-size", dest="tile_size", type=int, default=16)
    ap.add_argument("--workers", default=None, help="comma list (default 1, 2, 4, .. cores)")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--cold", action="store_true", help="time a cold worker's first task")
    args = ap.parse_args()
    cores = os.cpu_count() or 1
    if args.workers is None:
        args.workers = [n for n in (1, 2, 4, 8, 16, 32, 64) if n <= cores]
    else:
        args.workers = [int(w) for w in args.workers.split(",")]
    print(f"{platform.processor() or platform.machine()}, {cores} cores, "
          f"python {platform.python_version()}\n")
    speedups(args, cores)
    overhead(args)
    if args.cold:
        cold(args)


if __name__ == "__main__":  # LocalCluster spawns workers that import this file
    main()
