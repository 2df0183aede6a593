"""The one place Numba options live.

An on-disk cache (:class:`_LazyCache`) so a second process loads compiled kernels from
disk instead of compiling;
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
primitive test or per ray with it are inlined (measured: 13 ns a sphere test through
``intersect_prim`` instead of 77 ns): by LLVM, compiled once, where they are called from
several sites (``@jit(inline="llvm")``: ``intersect_prim``, the accelerator queries in
the specialised kernels, the surface lookups; :mod:`scanray._llvm_inline`), by Numba
itself, typed again at each site, otherwise (``@jit(inline="always")``).

The on-disk cache lives in a folder named by a hash of the kernels' source files
(``~/.cache/scanray/numba-<hash>``, or under ``$SCANRAY_CACHE_DIR``): Numba only checks
the file of the function itself, so after an edit (or an upgrade) that changes a function
a cached kernel inlines, the kernel would otherwise load stale code. Which files count is
found, not listed (:func:`kernel_sources`): every module that defines a jitted function,
and every package module those import at module level, transitively (a kernel can read
only globals its module imported). A new jitted file anywhere is therefore in the hash by
default, while editing a front end (CLI, loaders, writers) does not recompile. Counting a
file too many only costs a recompile, never a stale kernel. Folders unused for a week are
removed. ``NUMBA_CACHE_DIR``, when set, is respected as it is.

Loading a kernel from that cache does not need Numba's typing and lowering registries:
Numba's ``FunctionCache.load_overload`` nevertheless refreshes the target context first,
which imports and installs every registry (``numba.cpython.*``, ``numba.np.*``, typed
containers, ...): ~0.16 s of CPU, a quarter of a warm ``scanray render``. Our dispatchers
load without it (:class:`_LazyCache`), after telling LLVM only where the C functions of
Numba's runtime (NRT) are, which the loaded code calls (:func:`_runtime_symbols`), and
without Numba's scan for extensions. A cache miss still compiles as before: Numba's
compiler refreshes the context, runtime and extensions included, before typing anything.

Jitted code calls a project function through its twin compiled without Numba's CPython
wrapper (:func:`jit_only`): a wrapper unboxes every argument, ~40 arrays for a function
taking the scene tuple, and only a Python call runs it (half of a first render's LLVM IR
was wrappers). Python calls the function itself, wrapper and all.

Two imports a load does not need are left out: Numba modules that only the loaded code's
environments name (``numba.np.arrayobj``, ``numba.cpython.unicode``, ...;
:func:`_rebuild_env`), and NumPy's ``numpy.ma``, which Numba's typing of an array argument
imported to rule out a masked array (:func:`_typeof_ndarray`).
"""

import contextlib
import hashlib
import importlib.util
import os
import re
import shutil
import struct
import sys
import time
import types
from pathlib import Path

import numba
import numba.core.event
import numpy as np
from llvmlite import binding as ll
from numba import njit as _njit
from numba.core import entrypoints, environment, errors
from numba.core import types as nbtypes
from numba.core.caching import FunctionCache
from numba.core.codegen import JITCodeLibrary
from numba.core.registry import CPUDispatcher
from numba.core.types import unliteral
from numba.core.typing import typeof as _typeof
from numba.np import numpy_support

from scanray import _inlining, _llvm_inline

#: a decorator or call that makes a Numba kernel
_JITTED = re.compile(rb"^\s*@(?:\w+\.)?(?:jit|njit|vectorize|guvectorize|stencil)\b", re.M)
#: module-level ``from scanray.x import y`` / ``import scanray.x`` (and ``from scanray import x``)
_IMPORT = re.compile(rb"^(?:from\s+scanray((?:\.\w+)*)\s+import\s+(?:\(([^)]*)\)|([\w ,]+))"
                     rb"|import\s+scanray((?:\.\w+)+))", re.M)
#: cache folders not used for this long are removed
STALE_SECONDS = 7 * 24 * 3600


def kernel_sources(root: Path | None = None) -> list[Path]:
    """The package's files a compiled kernel can depend on, sorted (see the module doc)."""
    root = root or Path(__file__).resolve().parent
    files = {p.relative_to(root).with_suffix("").as_posix(): p for p in root.rglob("*.py")}
    text = {k: p.read_bytes() for k, p in files.items()}

    def module(dotted: str) -> str | None:  # "scene.layout" -> its key in files
        k = dotted.strip(".").replace(".", "/")
        return k if k in files else (f"{k}/__init__" if f"{k}/__init__" in files else None)

    todo = [k for k, t in text.items() if _JITTED.search(t)]
    seen = set(todo)
    while todo:
        k = todo.pop()
        for pkg, wrapped, names, plain in _IMPORT.findall(text[k]):
            if plain:
                found = [module(plain.decode())]
            else:  # ``from scanray.pkg import name`` where a name may be a module
                pkg = pkg.decode()
                found = [module(pkg)] + [module(f"{pkg}.{n.split()[0]}")
                                         for n in (wrapped or names).decode().split(",")
                                         if n.split()]
            for dep in found:
                if dep is not None and dep not in seen:
                    seen.add(dep)
                    todo.append(dep)
    return sorted(files[k] for k in seen)


def _source_hash() -> str:
    """sha1 over the kernel sources (names and contents) and the Numba version."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha1(numba.__version__.encode())
    for p in kernel_sources(root):
        h.update(p.relative_to(root).as_posix().encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


def _remembered_source_hash(base: Path) -> str:
    """:func:`_source_hash`, remembered in ``base`` under a stamp of the package's files
    (name, size, modification time: what Numba itself checks a cached function's file by).
    Reading and scanning the ~140 files takes ~20 ms of every start-up; their stat ~2 ms."""
    root = Path(__file__).resolve().parent
    stamp = hashlib.sha1(f"{numba.__version__}\0{root}".encode())
    for p in sorted(root.rglob("*.py")):
        st = p.stat()
        stamp.update(f"\0{p.relative_to(root).as_posix()}\0{st.st_size}\0{st.st_mtime_ns}"
                     .encode())
    memo = base / f"sources-{stamp.hexdigest()[:16]}"
    try:
        known = memo.read_text()
        if re.fullmatch(r"[0-9a-f]{16}", known):
            return known
    except OSError:
        pass
    value = _source_hash()
    try:
        part = memo.with_name(f"{memo.name}.{os.getpid()}")
        part.write_text(value)
        os.replace(part, memo)
    except OSError:
        pass  # unwritable: computed again next time
    return value


def _set_cache_dir() -> None:
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    base = Path(os.environ.get("SCANRAY_CACHE_DIR") or Path.home() / ".cache" / "scanray")
    try:
        base.mkdir(parents=True, exist_ok=True)
        folder = base / f"numba-{_remembered_source_hash(base)}"
        folder.mkdir(exist_ok=True)
        os.utime(folder)  # mark as used
        now = time.time()
        for old in [*base.glob("numba-*"), *base.glob("sources-*")]:
            if old != folder and now - old.stat().st_mtime > STALE_SECONDS:
                if old.is_dir():
                    shutil.rmtree(old, ignore_errors=True)
                else:
                    old.unlink(missing_ok=True)
    except OSError:
        return  # unwritable home: Numba's default (beside the sources) still works
    numba.config.CACHE_DIR = str(folder)


_set_cache_dir()


class _OnFirstCompile(numba.core.event.Listener):
    """Installs :func:`scanray._inlining.install` when Numba first compiles something: a
    process that only loads cached kernels never imports the inliner."""

    def on_start(self, event) -> None:
        _inlining.install()  # no-ops once installed
        _llvm_inline.install()

    def on_end(self, event) -> None:
        pass


numba.core.event.register("numba:compile", _OnFirstCompile())

# no_cfunc_wrapper: nothing takes a kernel's C-callable address (Numba's cfunc wrapper,
# ~1.9 MB of the ~9 MB of LLVM IR a first default render optimised)
OPTIONS = {"error_model": "numpy", "fastmath": False, "nogil": True, "no_cfunc_wrapper": True}


class _LazyCache:
    """A dispatcher's on-disk cache (Numba's ``FunctionCache``), made on first use, that
    loads cached code the short way (see the module doc).

    Making a ``FunctionCache`` checks that its folder is writable by creating a temporary
    file in it: ~0.2 ms each for the ~130 jitted functions imported, while a warm render
    loads only the few it calls from Python (the others are inlined into those). The
    folder is named by a hash of the kernel sources read at import (:func:`_set_cache_dir`),
    so a cache made later still files code under the sources it was compiled from.

    Uses ``FunctionCache`` internals of Numba 0.59-0.68 (pyproject bounds the version)."""

    def __init__(self, py_func):
        self._py_func = py_func
        self._cache = None

    def _real(self):
        if self._cache is None:
            self._cache = FunctionCache(self._py_func)
        return self._cache

    def load_overload(self, sig, target_context):
        cache = self._real()
        if not hasattr(cache, "_load_overload"):  # not the internals this was written for
            return cache.load_overload(sig, target_context)
        _runtime_symbols()
        codegen = target_context.codegen()
        lazy = type(codegen)._library_class is JITCodeLibrary
        if lazy:  # this load only; under Numba's compiler lock (Dispatcher.compile)
            codegen.unserialize_library = lambda state: _unserialize(codegen, state)
            environment._rebuild_env = _rebuild_env
        try:
            with cache._guard_against_spurious_io_errors():
                cres = cache._load_overload(sig, target_context)
        finally:
            if lazy:
                del codegen.unserialize_library
                environment._rebuild_env = _numba_rebuild_env
        if cres is None:  # a miss: compile as Numba would, its extensions loaded first
            entrypoints.init_all()
        return cres

    def __getattr__(self, name):  # save_overload, flush, cache_path, ...
        if name in ("_py_func", "_cache"):  # not set yet (a copy made without __init__)
            raise AttributeError(name)
        return getattr(self._real(), name)


class _LazyBitcodeLibrary(JITCodeLibrary):
    """A code library loaded from the cache that parses its bitcode only if asked for it.

    A cached library is its machine code (an object file) and its LLVM bitcode; Numba
    parses the bitcode on load (``ll.parse_bitcode``, 40 ms of the render kernel's ~60 ms
    load) to list the symbols it defines, and keeps the module to link into a later
    compile that calls this library. Here the symbols come from the object file's symbol
    table (:func:`_elf_symbols`) and the bitcode is parsed when a compile links it in."""

    _bitcode = None
    _parsed = None

    @property
    def _shared_module(self):
        if self._parsed is None and self._bitcode is not None:
            self._parsed, self._bitcode = ll.parse_bitcode(self._bitcode), None
        return self._parsed

    @_shared_module.setter
    def _shared_module(self, module):
        self._parsed, self._bitcode = module, None


def _unserialize(codegen, state):
    """``codegen.unserialize_library(state)`` for a library Numba cached as object code
    (``JITCodeLibrary._unserialize``), as a :class:`_LazyBitcodeLibrary`; other kinds,
    and object files that are not 64-bit little-endian ELF, Numba's way."""
    name, kind, data = state
    symbols = _elf_symbols(data[0]) if kind == "object" else None
    if symbols is None:
        _import_the_environments_modules()
        return type(codegen).unserialize_library(codegen, state)
    symbols, wanted = symbols
    wanted -= symbols | codegen._engine._defined_symbols
    if _not_imported and any(ll.address_of_symbol(s) is None for s in wanted):
        _import_the_environments_modules()  # as Numba's load would have: their C symbols too
    lib = _LazyBitcodeLibrary(codegen, name)
    lib.enable_object_caching()
    lib._set_compiled_object(data[0])
    lib._bitcode = data[1]
    lib._finalize_final_module()  # hands the object code to the JIT, as Numba does
    codegen._engine._defined_symbols |= symbols
    return lib


def _elf_symbols(obj: bytes) -> tuple[set[str], set[str]] | None:
    """Names of the functions and data an object file defines, and the names it refers to
    without defining them (its symbol table), or None if it is not a 64-bit little-endian
    ELF file. The defined ones are the names of the library's bitcode that are not
    declarations, less its private ones (never linked against)."""
    if obj[:6] != b"\x7fELF\x02\x01":
        return None
    shoff, = struct.unpack_from("<Q", obj, 0x28)
    shentsize, shnum = struct.unpack_from("<HH", obj, 0x3A)
    # section header: name, type, flags, addr, offset, size, link, info, align, entsize
    sections = [struct.unpack_from("<IIQQQQIIQQ", obj, shoff + i * shentsize)
                for i in range(shnum)]
    names, wanted = set(), set()
    for sec in sections:
        if sec[1] != 2:  # SHT_SYMTAB
            continue
        strings = sections[sec[6]][4]  # offset of its string table
        table = obj[sec[4]:sec[4] + sec[5]]
        # symbol: name, info, other, section index, value, size
        for name, info, _, section, _, _ in struct.iter_unpack("<IBBHQQ", table):
            if section != 0 and info & 0xF in (1, 2):  # defined; STT_OBJECT or STT_FUNC
                end = obj.index(b"\0", strings + name)
                names.add(obj[strings + name:end].decode())
            elif section == 0 and name:  # undefined: resolved by the JIT when linked
                end = obj.index(b"\0", strings + name)
                wanted.add(obj[strings + name:end].decode())
    return names, wanted


_numba_rebuild_env = environment._rebuild_env
#: modules the environments of loaded code name that were left unimported (_rebuild_env)
_not_imported: set[str] = set()


def _rebuild_env(modname, consts, env_name):
    """Numba's ``environment._rebuild_env`` (an environment read from the cache), without
    importing the environment's module where it is not imported yet.

    An environment keeps the globals of the module that defined a function, and its
    constants. Numba imports the module to give the environment its ``__dict__``: for the
    overloads of Numba's own that the kernels inline, ``numba.np.arrayobj``,
    ``numba.cpython.unicode`` and what they import (~25 ms of a warm render). Compiled code
    reads those globals only in object mode, which neither those overloads nor the kernels
    (``njit``) use, so such an environment gets a dict with the module's name alone (what
    caching it again reads) and the module is imported only when something else imports
    it: a compile (Numba's target refresh imports them all), or :func:`_unserialize`, for
    object code that needs a C symbol this process lacks (an import can add some:
    ``numba.cpython.hashing``)."""
    if (modname is None or modname in sys.modules
            or environment.lookup_environment(env_name) is not None
            or importlib.util.find_spec(modname) is None):  # then fails as Numba's does
        return _numba_rebuild_env(modname, consts, env_name)
    env = environment.Environment({"__name__": modname})
    env.consts[:] = consts
    env.env_name = env_name
    environment.Environment._memo[env_name] = env
    _not_imported.add(modname)
    return env


def _import_the_environments_modules() -> None:
    """Import the modules :func:`_rebuild_env` left unimported."""
    while _not_imported:
        importlib.import_module(_not_imported.pop())


def _typeof_ndarray(val, c):
    """Numba's typing of an array argument (``typeof.typeof_impl`` for ``np.ndarray``),
    which rules out a masked array before anything else: ``np.ma.MaskedArray`` imports
    ``numpy.ma`` (~10 ms of a warm render) where no masked array can exist, since making
    one imports it. Otherwise the same steps and errors as Numba's (0.59-0.68)."""
    if "numpy.ma" in sys.modules and isinstance(val, np.ma.MaskedArray):
        raise errors.NumbaTypeError("Unsupported array type: numpy.ma.MaskedArray.")
    try:
        dtype = numpy_support.from_dtype(val.dtype)
    except errors.NumbaNotImplementedError:
        raise errors.NumbaValueError(f"Unsupported array dtype: {val.dtype}")  # noqa: B904
    layout = numpy_support.map_layout(val)
    readonly = not val.flags.writeable
    return numba.types.Array(dtype, val.ndim, layout, readonly=readonly)


if _typeof.typeof_impl.dispatch(np.ndarray) is getattr(_typeof, "_typeof_ndarray", None):
    _typeof.typeof_impl.register(np.ndarray, _typeof_ndarray)


_runtime_ready = False


def _runtime_symbols() -> None:
    """Tell LLVM where the C functions of Numba's runtime are (``NRT_Allocate``,
    ``NRT_MemInfo_alloc_aligned``, ...), which loaded object code may call: the part of
    ``rtsys.initialize`` a load needs. The rest of it compiles the runtime's own LLVM module
    (``NRT_incref``, ``NRT_decref``, ...; ~20 ms): compiled code carries its own copies of
    those (Numba links that module into every library it compiles), and the compiler still
    initialises the runtime in full before it compiles anything."""
    global _runtime_ready
    if _runtime_ready:
        return
    from numba.core.runtime import _nrt_python as nrt

    if numba.config.NRT_STATS:
        nrt.memsys_enable_stats()
    for name, address in nrt.c_helpers.items():
        ll.add_symbol(name if name.startswith("_") else "NRT_" + name, address)
    _runtime_ready = True


def _no_entry_points() -> None:
    """Numba loads its extensions (``entrypoints.init_all``, a scan of every installed
    package's entry points) before each first call; a load from the cache needs none:
    :class:`_LazyCache` loads them before a miss compiles."""


def _cached(dispatcher):
    """``dispatcher`` with a :class:`_LazyCache` (it was made without ``cache=True``); a
    plain function (``NUMBA_DISABLE_JIT=1``) as it is."""
    if not hasattr(dispatcher, "py_func"):
        return dispatcher
    dispatcher._cache = _LazyCache(dispatcher.py_func)
    dispatcher._compilation_chain_init_hook = _no_entry_points
    return dispatcher


def renamed(py_func, suffix: str, globals_: dict | None = None):
    """A copy of the Python function ``py_func`` named ``<name>__<suffix>``, reading
    ``globals_`` (default: its own module's)."""
    new = types.FunctionType(py_func.__code__,
                             py_func.__globals__ if globals_ is None else globals_,
                             f"{py_func.__name__}__{suffix}", py_func.__defaults__,
                             py_func.__closure__)
    new.__qualname__ = f"{py_func.__qualname__}__{suffix}"
    new.__module__, new.__doc__ = py_func.__module__, py_func.__doc__
    return new


def with_globals(fn, replace: dict, suffix: str):
    """A new cached dispatcher compiling ``fn``'s Python function with some of the globals
    it reads replaced (the same source against other callees), with ``fn``'s options.

    The copy is named ``<name>__<suffix>`` (:func:`renamed`): Numba names a function's
    cache files by its qualified name, so the copy keeps entries of its own (same file,
    bytecode and argument types as ``fn``, other code) and shows under its own name in
    profiles.
    """
    py = fn.py_func
    g = dict(py.__globals__)
    g.update(replace)
    new = renamed(py, suffix, g)
    return _dispatcher(new, _options_of(fn), llvm=_llvm_inline.is_marked(py))


def _options_of(fn) -> dict:
    """The options ``fn`` (a dispatcher) was made with, to make another of its function:
    its Numba target options and its compiler pipeline."""
    opts = {k: v for k, v in fn.targetoptions.items() if k != "nopython"}
    opts["pipeline_class"] = fn._compiler.pipeline_class
    return opts


def _dispatcher(py_func, opts: dict, llvm: bool, twinned: bool = True):
    """The project's dispatcher of ``py_func`` (Numba options ``opts``): cached
    (:class:`_LazyCache`), typed plainly (:func:`_typed_plainly`), with ``llvm``
    inlined by LLVM at every call (:mod:`scanray._llvm_inline`), and, if ``twinned``,
    called from jitted code through its :func:`jit_only` twin."""
    if llvm:
        _llvm_inline.mark(py_func)
    d = _typed_plainly(_cached(_njit(**opts)(py_func)))
    if twinned and type(d) is CPUDispatcher:
        d.__class__ = _Twinned
    return d


class _Twinned(CPUDispatcher):
    """A dispatcher that jitted code sees as its :func:`jit_only` twin (Numba types a
    global by its ``_numba_type_``); Python calls it as it is."""

    @property
    def _numba_type_(self):
        return nbtypes.Dispatcher(jit_only(self))


def jit_only(dispatcher):
    """The dispatcher that jitted code calls in place of ``dispatcher`` (made on first use):
    the same function and options, compiled without Numba's CPython wrapper, the code that
    unboxes each argument from Python objects. A function taking the scene tuple got a
    wrapper of ~40 arrays' unboxing, as much LLVM IR as the function itself for the
    smaller ones (half of the ~9 MB of IR a first default render optimised, cfunc
    wrappers included; ``OPTIONS`` leaves those out everywhere), which only a Python call
    runs. Its name has a ``__jit`` suffix (:func:`renamed`): its own cache entries and
    machine-code symbols, beside those of the dispatcher that Python calls (tests call
    many functions both ways). ``dispatcher`` itself if it is not a :class:`_Twinned`."""
    if not isinstance(dispatcher, _Twinned):
        return dispatcher
    twin = dispatcher.__dict__.get("_jit_twin")
    if twin is None:
        py = dispatcher.py_func
        opts = dict(_options_of(dispatcher), no_cpython_wrapper=True)
        twin = _dispatcher(renamed(py, "jit"), opts, llvm=_llvm_inline.is_marked(py),
                           twinned=False)
        dispatcher._jit_twin = twin
    return twin


def _typed_plainly(dispatcher):
    """``dispatcher``, typed for the plain types of its arguments when jitted code calls
    it: Numba would compile a function called with a literal argument (``f(x, False)``,
    ``g(a, 0, n)``) once more for that literal, and the first render compiled ~10 functions
    twice or three times that way (the BVH's ``closest``, at 3 s a compile, among them).
    Python calls are typed plainly by Numba already. Returns it (a plain function, under
    NUMBA_DISABLE_JIT, as it is)."""
    if not hasattr(dispatcher, "get_call_template"):
        return dispatcher
    template = dispatcher.get_call_template

    def get_call_template(args, kws):
        return template(tuple(unliteral(a) for a in args),
                        {k: unliteral(v) for k, v in kws.items()})

    dispatcher.get_call_template = get_call_template
    return dispatcher


@contextlib.contextmanager
def one_at_a_time():
    """Parallel loops run in this block hand out one iteration at a time to whichever
    thread is free (``numba.set_parallel_chunksize(1)``, restored after), for iterations
    that differ in cost: the render's tiles, the BVH build's subtrees."""
    previous = numba.set_parallel_chunksize(1)
    try:
        yield
    finally:
        numba.set_parallel_chunksize(previous)


def jit(fn=None, *, nrt: bool = False, **extra):
    """``@jit`` / ``@jit(parallel=True)`` / ``@jit(nrt=True)``: numba.njit with the
    project's options; ``nrt=True`` for kernels that allocate arrays.

    ``inline="llvm"``: compiled once and inlined by LLVM into every caller
    (:mod:`scanray._llvm_inline`); ``inline="always"``: inlined by Numba, typed again at
    every call site (for the small helpers, and those called from one site only)."""
    llvm = extra.get("inline") == "llvm"
    if llvm:
        extra["inline"] = "never"
    opts = dict(OPTIONS, _nrt=nrt, **extra)

    def make(f):
        return _dispatcher(f, opts, llvm)

    return make if fn is None else make(fn)
