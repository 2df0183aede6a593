"""The one place Numba options live.

``cache=True`` so a second process loads compiled kernels from disk instead of compiling;
``error_model="numpy"`` so that ``1/0`` in the slab test gives inf instead of raising;
``fastmath`` stays off: the accelerators must reproduce brute force bit for bit, and
reassociation would let the same intersection give different t on different code paths.

Kernels are compiled WITHOUT Numba's reference-counting runtime (``_nrt=False``) unless
they ask for it with ``@jit(nrt=True)``: with it, every call that passes the scene tuple
increfs and decrefs each of its ~20 arrays (measured: 350 ns a call instead of 10 ns,
which was most of a ray's cost). The price: such kernels cannot allocate arrays, so
scratch memory (ray stacks, traversal stacks) is allocated in NumPy by the caller and
passed in. Only build kernels and one-off entry points use ``nrt=True``.

Even without NRT, a call that LLVM does not inline and that passes the scene tuple costs
~65 ns (the tuple's array structs are copied); the few functions called once per
primitive test or per ray with it (``intersect_prim``, the accelerator dispatch) are
inlined by Numba itself with ``@jit(inline="always")`` (measured: 13 ns a sphere test
through ``intersect_prim`` instead of 77 ns).

The on-disk cache lives in a folder named by a hash of the package's source files
(``~/.cache/scanray/numba-<hash>``, or under ``$SCANRAY_CACHE_DIR``): Numba only checks
the file of the function itself, so after an edit (or an upgrade) that changes a function
a cached kernel inlines, the kernel would otherwise load stale code. Modules that no
kernel reads are left out of the hash (:data:`NOT_KERNEL`) so that editing them does not
recompile; leaving one in only costs a recompile, never a stale kernel. Folders unused
for a week are removed. ``NUMBA_CACHE_DIR``, when set, is respected as it is.
"""

import fnmatch
import hashlib
import os
import shutil
import time
from pathlib import Path

import numba
from numba import njit as _njit

#: front-end modules (paths relative to the package, glob patterns) that no kernel uses
NOT_KERNEL = ("__init__.py", "__main__.py", "cli.py", "commands/*", "api.py", "job.py",
              "options.py", "compare.py", "distributed.py", "checkpoint.py", "animation.py",
              "tiled.py", "tileblocks.py", "frames.py", "video.py", "_worker_signals.py",
              "info.py", "heatmap.py", "scene/load.py", "scene/meshes.py", "scene/gltf.py",
              "scene/obj_mtl.py", "scene/framing.py", "scene/builtin.py", "image/*",
              "raytrace/explain*.py")
#: cache folders not used for this long are removed
STALE_SECONDS = 7 * 24 * 3600


def _source_hash() -> str:
    """sha1 over the kernel modules' sources (names and contents) and the Numba version."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha1(numba.__version__.encode())
    for p in sorted(root.rglob("*.py")):
        rel = p.relative_to(root).as_posix()
        if any(fnmatch.fnmatchcase(rel, pat) for pat in NOT_KERNEL):
            continue
        h.update(rel.encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


def _set_cache_dir() -> None:
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    base = Path(os.environ.get("SCANRAY_CACHE_DIR") or Path.home() / ".cache" / "scanray")
    folder = base / f"numba-{_source_hash()}"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        os.utime(folder)  # mark as used
        now = time.time()
        for old in base.glob("numba-*"):
            if old != folder and now - old.stat().st_mtime > STALE_SECONDS:
                shutil.rmtree(old, ignore_errors=True)
    except OSError:
        return  # unwritable home: Numba's default (beside the sources) still works
    numba.config.CACHE_DIR = str(folder)


_set_cache_dir()

OPTIONS = {"cache": True, "error_model": "numpy", "fastmath": False, "nogil": True}


def jit(fn=None, *, nrt: bool = False, **extra):
    """``@jit`` / ``@jit(parallel=True)`` / ``@jit(nrt=True)``: numba.njit with the
    project's options; ``nrt=True`` for kernels that allocate arrays."""
    opts = dict(OPTIONS, _nrt=nrt, **extra)
    if fn is None:
        return lambda f: _njit(**opts)(f)
    return _njit(**opts)(fn)
