"""A first run's compile on two cores: a second process compiles part of the ray tracer's
kernels while this one builds the accelerator or compiles the rest.

Numba compiles on one thread, and a first render spent ~18.5 s of CPU compiling the tile
loop, ``trace`` and the functions ``trace`` calls, with the machine's other core idle
(docs/startup.md). The functions ``trace`` calls are compiled, one after the other, while
``trace`` is typed; their signatures do not depend on the scene, only on the accelerator
and scene tuples' types, which are the same for every scene and accelerator. So, when the
tile loop is not in the on-disk cache (:func:`begin`, before the accelerator is built):

1. a helper process (``python -m scanray._compile_ahead``) is started on the list
   :data:`CALLEES`, for the types of this render's tuples;
2. the helper takes callees from the front of the list, this process -- once it has built
   the accelerator, whose own kernels may be compiling meanwhile -- from the back; each
   claims a callee by creating its claim file (``O_EXCL``: one of the two wins), compiles
   it, which writes it to the on-disk cache, and marks it done. A callee waits for those
   it shares expensive code with (:data:`AFTER`: ``shadow_transmittance`` calls
   ``surface_color`` and, through the shadow rays' ``any_hit``, ``intersect_prim``, which
   ``closest`` calls too);
3. with every callee done, this process compiles the tile loop (:func:`finish`): typing
   ``trace`` finds each callee compiled here or in the helper's cache entries;
4. the helper then compiles the parallel kernel ``render_tiles``, which the render loads.

A first default render (brute force, nothing to build) shares the list about evenly; a
first BVH render leaves most of it to the helper while it compiles the build kernels. A
signature that has gone stale (a call site changed its arguments) costs time, never
correctness: this process then compiles what it needs itself, as it would without a
helper. What happened is returned (``--stats``: ``compile_helper``), ``compiled_again``
naming the planned callees this process compiled while typing the tile loop:
tests/test_compile_ahead.py checks that it is empty for the default scene.

``SCANRAY_COMPILE_AHEAD=0`` turns the helper off; it is not used on one core, under
NUMBA_DISABLE_JIT, without an on-disk cache, or where ``sys.executable`` is not a Python
interpreter (an application embedding Python).
"""

from __future__ import annotations

import importlib
import os
import pickle
import sys
import time
from pathlib import Path

from numba import config
from numba.core import event
from numba.core import types as nb
from numba.core.compiler_lock import global_compiler_lock

from scanray._jit import jit_only
from scanray._native_call import body_signature

#: how long this process waits for the helper at most, in seconds: a helper slower than
#: that (a loaded machine) is left to finish on its own and its work found in the cache
WAIT_S = 300.0

_V3 = nb.UniTuple(nb.float64, 3)
_UV = nb.UniTuple(nb.float64, 2)
_F, _I, _I32, _B = nb.float64, nb.int64, nb.int32, nb.boolean


def _arr(dtype, ndim: int):
    return nb.Array(dtype, ndim, "C")


def _callees(A, S) -> dict[str, tuple[str, bool, tuple]]:
    """The functions the tile loop and ``trace`` call that take a tenth of a second or more
    to compile, by name: (module the call site imports it into, whether it is specialised
    per accelerator, its argument types for accelerator tuple type ``A`` and scene tuple
    type ``S``)."""
    it, kt = "scanray.raytrace.integrator", "scanray.raytrace.kernel"
    cnt = _arr(_I, 1)
    return {
        "closest_hit": (it, True, (A, S, _V3, _V3, _F, _F, _B, cnt)),
        "surface_color": (it, False, (S, _I32, _V3, _UV)),
        "shadow_transmittance": (it, True, (A, S, _arr(_F, 1), _V3, _V3, _F, cnt)),
        "_record": (it, False, (_arr(_F, 2), _I, _I, _I, _I, _V3, _V3, _V3)),
        "surface_at": (it, False, (S, _I, _V3, _V3, _F, _F, _F)),
        "radiosity_at": (it, False, (S, _V3, _V3)),
        "sample_emitter": (it, False, (S, _I, _I, _I, _I, _I, _V3)),
        "finish_terms": (it, False, (_V3, _V3, _V3, _V3, _arr(_F, 2), _I32, _V3)),
        "sky_color": (it, False, (_arr(_F, 2), _V3, _V3)),
        "_record_area": (it, False, (_arr(_F, 2), _I, _I, _I, _V3, _V3, _I, _arr(_F, 1), _F)),
        "stratified_offset": (kt, False, (_I, _I, _I, _I, _B, _I)),
        "primary_ray": (kt, False, (_arr(_F, 1), _F, _F)),
        "_write_aov": (kt, False, (S, _arr(nb.float32, 3), _I, _I, _F, _I, _V3, _V3, _I, _I,
                                   _I)),
        # a block's packets (BVH only; the stub that walks none for the others)
        "block_packets": (kt, True, (A, S, _arr(_F, 1), _arr(_F, 1), _I, _I, _I, _I, _I,
                                     _arr(_F, 1), _arr(_I, 1), _arr(_F, 1), _arr(_I, 1),
                                     _arr(_I, 1), cnt)),
    }


#: the callees in the order the helper takes them; this process takes them from the end,
#: the largest (the accelerator's ``closest``) first, while the helper starts up
CALLEES = ("block_packets", "surface_color", "surface_at", "radiosity_at", "sample_emitter",
           "finish_terms", "sky_color", "shadow_transmittance", "_record", "_record_area",
           "stratified_offset", "primary_ray", "_write_aov", "closest_hit")
#: a callee taken only once these are done (they share code that is expensive to compile)
AFTER = {"shadow_transmittance": ("closest_hit", "surface_color")}
#: how often a process waiting for the other looks at the claim folder, in seconds
POLL_S = 0.01


def _resolve(name: str, module: str, per_kind: bool, kind: int):
    """The dispatcher jitted code calls for ``module.name`` (its twin, for accelerator
    ``kind`` when it is specialised per accelerator)."""
    from scanray.accel.traverse import for_kind

    fn = getattr(importlib.import_module(module), name)
    return jit_only(for_kind(fn, kind) if per_kind else fn)


def _loaded(disp, sig: tuple) -> bool:
    """Whether ``disp`` has ``sig`` compiled, in memory or loaded now from the on-disk
    cache (what ``Dispatcher.compile`` does first, without compiling on a miss)."""
    if sig in disp.overloads:
        return True
    with global_compiler_lock:
        cres = disp._cache.load_overload(sig, disp.targetctx)
        if cres is None:
            return False
        disp._cache_hits[sig] += 1
        disp.targetctx.insert_user_function(cres.entry_point, cres.fndesc, [cres.library])
        disp.add_overload(cres)
    return True


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def wanted() -> bool:
    """Whether a first run may start a helper (module doc): on, two cores, a cache to share,
    and an interpreter to start it with (an application embedding Python may name its own
    program as ``sys.executable``)."""
    return (os.environ.get("SCANRAY_COMPILE_AHEAD", "1") != "0" and not config.DISABLE_JIT
            and bool(config.CACHE_DIR) and _cores() >= 2
            and Path(sys.executable or "").name.lower().startswith("python"))


class _Compiles(event.Listener):
    """The names of the dispatchers of ``watched`` that start compiling: a planned callee
    compiled again while the tile loop is typed has a stale signature in the plan."""

    def __init__(self, watched: set) -> None:
        self.watched = watched
        self.names: set[str] = set()

    def on_start(self, ev) -> None:
        d = ev.data["dispatcher"]
        if d in self.watched:
            self.names.add(d.py_func.__name__)

    def on_end(self, ev) -> None:
        pass


class _Shared:
    """The list of callees shared by the two processes through a claim folder: a callee is
    claimed by creating ``NAME.claim`` (``O_EXCL``: one process wins) and done once
    ``NAME.done`` exists (after its compile, which wrote it to the cache)."""

    def __init__(self, folder: str, kind: int, calls: dict) -> None:
        self.folder = Path(folder)
        self.kind = kind
        self.calls = calls

    def _claim(self, name: str) -> bool:
        try:
            os.close(os.open(self.folder / f"{name}.claim", os.O_CREAT | os.O_EXCL))
        except FileExistsError:
            return False
        return True

    def done(self, name: str) -> bool:
        return (self.folder / f"{name}.done").exists()

    def work(self, order, alive, tolerate: bool = False) -> list[str]:
        """Claim and compile the callees of ``order``: each time the first one still
        unclaimed whose :data:`AFTER` are done, waiting while none is and ``alive()``; the
        names compiled here. ``tolerate``: a callee that fails to compile is passed over
        (it is left to the render, which then shows the error)."""
        todo, mine = [n for n in order if n in self.calls], []
        while todo and alive():
            ready = [n for n in todo if all(self.done(d) for d in AFTER.get(n, ()))]
            if not ready:
                time.sleep(POLL_S)
                continue
            name = ready[0]
            todo.remove(name)
            if not self._claim(name):
                continue
            module, per_kind, argtys = self.calls[name]
            try:
                _resolve(name, module, per_kind, self.kind).compile(argtys)
                mine.append(name)
            except Exception:  # noqa: BLE001 - a stale plan costs time, never the render
                if not tolerate:
                    raise
            finally:
                (self.folder / f"{name}.done").touch()
        return mine


class Ahead:
    """A helper at work on a first run's kernels (:func:`begin`), finished by
    :meth:`finish` once the accelerator is built."""

    def __init__(self, proc, shared: _Shared, t0: float) -> None:
        self.proc = proc
        self.shared = shared
        self.t0 = t0

    def _alive(self) -> bool:
        return self.proc.poll() is None and time.perf_counter() < self.t0 + WAIT_S

    def finish(self, tile, args: tuple) -> dict:
        """Take the callees still unclaimed (from the end of the list), wait for the
        helper's, compile tile loop ``tile`` for ``args`` (those of :func:`begin`, with the
        accelerator built), wait for the helper to compile ``render_tiles``; what happened
        (module doc)."""
        import shutil
        import subprocess

        body = jit_only(tile)
        t1 = time.perf_counter()
        mine = self.shared.work(reversed(CALLEES), self._alive)
        t2 = time.perf_counter()
        while not all(self.shared.done(n) for n in CALLEES) and self._alive():
            time.sleep(POLL_S)
        t3 = time.perf_counter()
        planned = {_resolve(n, m, p, self.shared.kind)
                   for n, (m, p, _) in self.shared.calls.items()}
        again = _Compiles(planned)
        with event.install_listener("numba:compile", again):
            body.compile(body_signature(body, args))  # the tile loop and trace
        try:
            ok = self.proc.wait(max(self.t0 + WAIT_S - time.perf_counter(), 0.0)) == 0
        except subprocess.TimeoutExpired:  # left to finish on its own
            ok = False
        else:
            shutil.rmtree(self.shared.folder, ignore_errors=True)
        return {"helper": True, "helper_ok": ok, "compiled_here": mine,
                "before_seconds": round(t1 - self.t0, 3), "here_seconds": round(t2 - t1, 3),
                "waited_seconds": round(t3 - t2, 3), "compiled_again": sorted(again.names),
                "seconds": round(time.perf_counter() - self.t0, 3)}


def begin(tile, args: tuple, kind: int, parallel) -> Ahead | None:
    """A helper started on the callees of tile loop ``tile`` (accelerator ``kind``) and on
    ``parallel`` (``render_tiles``) for ``args`` (the arguments ``render_tiles`` passes the
    tile loop, before the tile index; any accelerator tuple of the same types will do), or
    None: turned off, not needed (the tile loop is cached: then it is loaded now), or not
    startable."""
    if not wanted():
        return None
    body = jit_only(tile)
    sig = body_signature(body, args)
    if _loaded(body, sig):
        return None
    import subprocess
    import tempfile

    import scanray

    t0 = time.perf_counter()
    calls = _callees(sig[0], sig[1])
    root = str(Path(scanray.__file__).resolve().parents[1])
    path = os.pathsep.join([root, *filter(None, [os.environ.get("PYTHONPATH")])])
    env = {**os.environ, "NUMBA_CACHE_DIR": str(config.CACHE_DIR), "PYTHONPATH": path,
           "SCANRAY_COMPILE_AHEAD": "0", "NUMBA_NUM_THREADS": "1"}
    par = (parallel.py_func.__module__, parallel.py_func.__name__, (nb.int64, *sig[:-1]))
    try:
        folder = tempfile.mkdtemp(prefix="scanray-compile-")
        proc = subprocess.Popen([sys.executable, "-m", "scanray._compile_ahead"],
                                stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, env=env)
        proc.stdin.write(pickle.dumps((folder, kind, calls, par)))
        proc.stdin.close()
    except OSError:
        return None
    return Ahead(proc, _Shared(folder, kind, calls), t0)


def _helper_main() -> int:
    """The helper: the shared callees from the front of the list, then the parallel
    kernel."""
    folder, kind, calls, (pmod, pname, psig) = pickle.loads(sys.stdin.buffer.read())
    shared = _Shared(folder, kind, calls)
    parent, deadline = os.getppid(), time.perf_counter() + WAIT_S

    def alive() -> bool:  # the render still waits for this helper
        return os.getppid() == parent and time.perf_counter() < deadline

    shared.work(CALLEES, alive, tolerate=True)
    if alive():  # else the render has ended, or stopped waiting
        getattr(importlib.import_module(pmod), pname).compile(psig)
    return 0


if __name__ == "__main__":
    sys.exit(_helper_main())
