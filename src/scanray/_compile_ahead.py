"""A first run's compile on two cores: a second process compiles part of the ray tracer's
kernels while this one compiles the rest.

Numba compiles on one thread, and a first render spent ~18.5 s of CPU compiling the tile
loop, ``trace`` and the functions ``trace`` calls, with the machine's other core idle
(docs/startup.md). The functions ``trace`` calls are compiled, one after the other, while
``trace`` is typed; their signatures do not depend on the scene, only on the accelerator
and scene tuples' types. So, when the tile loop is not in the on-disk cache:

1. a helper process (``python -m scanray._compile_ahead``) is started with the callees of
   :data:`HELPER`, for the types of this render's tuples, and then the parallel kernel
   ``render_tiles``;
2. this process compiles those of :data:`HERE` meanwhile, then waits for the helper's
   callees;
3. it compiles the tile loop: typing ``trace`` finds every callee compiled, the helper's
   loaded from the cache the helper wrote them to;
4. it waits for the helper to finish ``render_tiles``, which the render then loads.

The two lists are split so that the two processes take about as long (their seconds are
measured in docs/startup.md) and share no expensive callee: ``closest`` and the shadow
rays' ``any_hit`` both call ``intersect_prim``, so both are here. A signature that has gone
stale (a call site changed its arguments) costs time, never correctness: this process then
compiles what it needs itself, as it would without a helper. What happened is returned
(``--stats``: ``compile_helper``), ``compiled_again`` naming the planned callees this
process compiled while typing the tile loop: tests/test_compile_ahead.py checks that it is
empty for the default scene.

``SCANRAY_COMPILE_AHEAD=0`` turns the helper off; it is not used on one core, under
NUMBA_DISABLE_JIT, or without an on-disk cache.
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
from scanray._native_call import INDEX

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
    }


#: compiled here, in this order, each once the helper has compiled the callees named with
#: it (``shadow_transmittance`` calls ``surface_color``, for filtered shadows), while the
#: helper compiles :data:`HELPER` in its order (default scene, brute force: ~4 s each)
HERE = (("closest_hit", ()), ("shadow_transmittance", ("surface_color",)), ("_record", ()),
        ("stratified_offset", ()), ("primary_ray", ()))
#: compiled by the helper
HELPER = ("surface_color", "surface_at", "radiosity_at", "sample_emitter", "finish_terms",
          "sky_color", "_record_area", "_write_aov")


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


def _wanted() -> bool:
    return (os.environ.get("SCANRAY_COMPILE_AHEAD", "1") != "0" and not config.DISABLE_JIT
            and bool(config.CACHE_DIR) and _cores() >= 2)


def compile_tile_kernels(tile, args: tuple, kind: int, parallel) -> dict:
    """Compile, or load from the cache, tile loop ``tile`` for ``args`` (what
    ``render_tiles`` passes it, before the tile index) and ``parallel`` (``render_tiles``)
    for the address and ``args``; on a miss with two cores, with the helper (module doc).
    Returns what happened: {"helper": False} when no helper was used, else its seconds."""
    if not _wanted():
        return {"helper": False}
    body = jit_only(tile)
    sig = (*(body.typeof_pyval(a) for a in args), INDEX)
    if _loaded(body, sig):
        return {"helper": False}
    t0 = time.perf_counter()
    calls = _callees(sig[0], sig[1])
    job = [(n, *calls[n], kind) for n in HELPER]
    helper = _Helper.start(job, parallel, (nb.int64, *sig[:-1]), t0 + WAIT_S)
    if helper is None:
        return {"helper": False}
    for n, deps in HERE:
        helper.wait_for(deps)
        m, per_kind, argtys = calls[n]
        _resolve(n, m, per_kind, kind).compile(argtys)
    here = time.perf_counter() - t0
    helper.wait_for(HELPER)
    waited = time.perf_counter() - t0 - here
    planned = {_resolve(n, m, per_kind, kind) for n, (m, per_kind, _) in calls.items()}
    again = _Compiles(planned)
    with event.install_listener("numba:compile", again):
        body.compile(sig)  # the tile loop and trace: the helper's callees load from the cache
    done = helper.wait_exit()
    return {"helper": True, "here_seconds": here, "waited_seconds": waited,
            "helper_ok": done, "helper_done_at": helper.done_at,
            "compiled_again": sorted(again.names),
            "seconds": time.perf_counter() - t0}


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


class _Helper:
    """The helper process and the names it has said it compiled ("done NAME" lines, read
    by a thread: portable where ``select`` does not take pipes)."""

    def __init__(self, proc, deadline: float) -> None:
        import queue
        import threading

        self.proc = proc
        self.deadline = deadline
        self.done: set[str] = set()
        self.ended = False
        self._lines: queue.Queue = queue.Queue()
        self.t0 = time.perf_counter()
        self.done_at: dict[str, float] = {}  # seconds from the start, by name
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.proc.stdout:
            if line.startswith(b"done "):
                name = line[5:].strip().decode()
                self.done_at[name] = round(time.perf_counter() - self.t0, 3)
                self._lines.put(name)
        self._lines.put(None)  # the helper has ended

    @classmethod
    def start(cls, job: list, parallel, psig: tuple, deadline: float) -> _Helper | None:
        """The helper, given ``job`` and then ``parallel``'s signature ``psig``, or None if
        it cannot be started."""
        import subprocess

        import scanray

        root = str(Path(scanray.__file__).resolve().parents[1])
        path = os.pathsep.join([root, *filter(None, [os.environ.get("PYTHONPATH")])])
        env = {**os.environ, "NUMBA_CACHE_DIR": str(config.CACHE_DIR), "PYTHONPATH": path,
               "SCANRAY_COMPILE_AHEAD": "0", "NUMBA_NUM_THREADS": "1"}
        par = (parallel.py_func.__module__, parallel.py_func.__name__, psig)
        try:
            proc = subprocess.Popen([sys.executable, "-m", "scanray._compile_ahead"],
                                    stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                    stderr=subprocess.DEVNULL, env=env)
            proc.stdin.write(pickle.dumps((job, par)))
            proc.stdin.close()
        except OSError:
            return None
        return cls(proc, deadline)

    def wait_for(self, names) -> None:
        """Wait until the helper has compiled ``names``, has ended, or runs late (then it
        is left to finish on its own)."""
        import queue

        while not self.ended and not self.done.issuperset(names):
            try:
                name = self._lines.get(timeout=max(self.deadline - time.perf_counter(), 0.0))
            except queue.Empty:
                name = None
            if name is None:
                self.ended = True
            else:
                self.done.add(name)

    def wait_exit(self) -> bool:
        """Wait for the helper to end (``render_tiles`` compiled); whether it ended well."""
        import subprocess

        try:
            return self.proc.wait(max(self.deadline - time.perf_counter(), 0.0)) == 0
        except subprocess.TimeoutExpired:
            return False


def _helper_main() -> int:
    """The helper: compile the callees it was sent, saying "done NAME" after each (also
    after one that failed to compile: the render then compiles it, and shows the error),
    then the parallel kernel."""
    job, (pmod, pname, psig) = pickle.loads(sys.stdin.buffer.read())
    for n, m, per_kind, argtys, kind in job:
        try:
            _resolve(n, m, per_kind, kind).compile(argtys)
        except Exception:  # noqa: BLE001 - a stale plan costs time, never the render
            pass
        sys.stdout.write(f"done {n}\n")
        sys.stdout.flush()
    getattr(importlib.import_module(pmod), pname).compile(psig)
    return 0


if __name__ == "__main__":
    sys.exit(_helper_main())
