"""Big meshes: bytes a triangle, the BVH build against Embree's, and a whole render's time
and peak memory.

    python benchmarks/memory.py               # 15 bunnies: 1.04M triangles
    python benchmarks/memory.py --copies 50   # 3.5M triangles
    python benchmarks/memory.py --quick       # 3 bunnies, seconds

The mesh is the shipped ``examples/models/stanford-bunny.obj`` (69,451 triangles) tiled on a
grid, so the script runs on any clone. Rows:

- bytes a triangle of the packed scene and of the BVH (what ``scanray info`` reports);
- ``RayCaster(V, F)`` (packing + build) on one CPU against Embree's build (embreex, scene
  commit on the first query), one CPU, alternated A B A B, best of ``--repeat``;
- ``scanray.render`` of a dict scene holding the mesh (faces as lists of indices, as a
  user's script writes them), at 96x72, in a fresh process: its seconds split into scene
  checks + packing, build, trace and the rest, and the process's peak resident memory
  beyond what it held before the call (Linux: ``VmHWM`` after resetting it).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

BUNNY = Path(__file__).resolve().parents[1] / "examples" / "models" / "stanford-bunny.obj"


def bunnies(copies: int) -> tuple[np.ndarray, np.ndarray]:
    """``copies`` bunnies on a square grid, one bunny's width apart: (V (nv, 3), F (nf, 3))."""
    from scanray.scene.meshfiles.read import load_mesh_file

    mesh = load_mesh_file(BUNNY).meshes[0]
    v, f = np.asarray(mesh.vertices, np.float64), np.asarray(mesh.faces, np.int64)
    side = math.ceil(math.sqrt(copies))
    step = 1.2 * (v.max(axis=0) - v.min(axis=0))
    vs, fs = [], []
    for k in range(copies):
        vs.append(v + np.array([k % side * step[0], 0.0, k // side * step[2]]))
        fs.append(f + k * len(v))
    return np.concatenate(vs), np.concatenate(fs)


def _vm(key: str) -> int:
    """A ``/proc/self/status`` figure in bytes (VmRSS, VmHWM), 0 where unavailable."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith(key + ":"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


def render_child(copies: int) -> None:
    """In a fresh process: render the tiled mesh as a dict scene; print JSON figures."""
    import scanray

    v, f = bunnies(copies)
    scene = {"camera": {"position": [0.3, 0.4, 1.2], "look_at": [0.3, 0.1, 0.3],
                        "width": 96, "height": 72},
             "lights": [{"kind": "point", "position": [2.0, 3.0, 3.0]}],
             "objects": [{"kind": "mesh", "vertices": v.tolist(), "faces": f.tolist()}]}
    del v
    scanray.render(None, width=8, height=8, quiet=True)  # load the kernels outside the timing
    try:  # reset the peak to the current resident size (Linux >= 4.0)
        Path("/proc/self/clear_refs").write_text("5")
    except OSError:
        pass
    before = _vm("VmRSS")
    t0 = time.perf_counter()
    r = scanray.render(scene, quiet=True)
    total = time.perf_counter() - t0
    print(json.dumps({"triangles": len(f), "total": total,
                      "build": r.stats["build_seconds"], "trace": r.stats["seconds"],
                      "peak_beyond_input": _vm("VmHWM") - before}))


def one_cpu() -> set[int] | None:
    """Pin this process to one CPU (threads started later inherit it); the old set."""
    if not hasattr(os, "sched_setaffinity"):
        return None
    cpus = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {min(cpus)})
    return cpus


def measure(copies: int, repeat: int) -> dict:
    """Print and return the figures of ``copies`` bunnies: {"triangles", "packed_bytes",
    "accel_bytes" (scanray's packed scene and BVH), "build": {name: best s, one CPU},
    "render": the child's JSON (total, build, trace s, peak_beyond_input bytes) or None,
    "error": the child's last stderr line where it failed}. Embree's build is left out of
    "build" when embreex does not import."""
    from scanray.accel import bvh
    from scanray.raycaster import RayCaster

    v, f = bunnies(copies)
    print(f"scanray big-mesh benchmark: {copies} bunnies, {len(f):,} triangles, "
          f"{len(v):,} vertices, {os.cpu_count()} CPUs")
    cpus = one_cpu()
    RayCaster(np.eye(3), [[0, 1, 2]])  # load the build kernels
    caster = RayCaster(v, f)
    packed_b = caster._packed.nbytes
    accel_b = bvh.describe(caster.accelerator)["memory_bytes"]
    print(f"\nmemory: packed scene {packed_b / len(f):.1f} B a triangle, BVH "
          f"{accel_b / len(f):.1f} B, together {(packed_b + accel_b) / len(f):.1f} B "
          f"({(packed_b + accel_b) / 2**20:.0f} MiB)")
    del caster

    runs = {"scanray RayCaster(V, F)": lambda: RayCaster(v, f)}
    try:
        from embreex import rtcore_scene
        from embreex.mesh_construction import TriangleMesh

        v32, f32 = v.astype(np.float32), f.astype(np.int32)
        o = np.zeros((1, 3), np.float32)

        def embree():
            s = rtcore_scene.EmbreeScene()
            TriangleMesh(s, v32, f32)
            s.run(o, o + 1)  # embreex commits (builds) on the first query

        runs["embree build (embreex)"] = embree
    except ImportError:
        print("embree: embreex not importable, skipped (pip install embreex)")
    best = dict.fromkeys(runs, math.inf)
    for _ in range(repeat):
        for name, fn in runs.items():
            t = time.perf_counter()
            fn()
            best[name] = min(best[name], time.perf_counter() - t)
    print("\nbuild, one CPU, best of", repeat)
    ref = best.get("embree build (embreex)")
    for name, s in best.items():
        print(f"  {name:28s} {s:7.3f} s" + (f"   {s / ref:5.2f}x Embree" if ref else ""))
    if cpus:
        os.sched_setaffinity(0, cpus)
    result = {"triangles": len(f), "packed_bytes": packed_b, "accel_bytes": accel_b,
              "build": best}

    out = subprocess.run([sys.executable, __file__, "--child", str(copies)],
                         capture_output=True, text=True, env=os.environ)
    if out.returncode != 0:
        print("render run failed:", out.stderr.strip().splitlines()[-1:])
        return {**result, "render": None,
                "error": (out.stderr.strip().splitlines() or ["?"])[-1]}
    r = json.loads(out.stdout.strip().splitlines()[-1])
    n = r["triangles"]
    rest = r["total"] - r["build"] - r["trace"]
    print(f"\nscanray.render of a dict scene, 96x72, {n:,} triangles, both CPUs: "
          f"{r['total']:.2f} s = build {r['build']:.2f} + trace {r['trace']:.2f} + "
          f"checks, packing and the rest {rest:.2f}")
    print(f"  peak memory beyond the input {r['peak_beyond_input'] / 2**20:.0f} MiB = "
          f"{r['peak_beyond_input'] / n:.0f} B a triangle; at that rate 50M triangles need "
          f"{r['peak_beyond_input'] / n * 50e6 / 2**30:.1f} GiB beyond the mesh")
    return {**result, "render": r}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--copies", type=int, default=15, help="bunnies (default 15)")
    ap.add_argument("--quick", action="store_true", help="3 bunnies")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--child", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        render_child(args.child)
        return 0
    return 0 if measure(3 if args.quick else args.copies, args.repeat)["render"] else 1


if __name__ == "__main__":
    sys.exit(main())
