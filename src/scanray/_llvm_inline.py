"""``@jit(inline="llvm")``: compiled once, inlined by LLVM at every call.

Numba's own inlining (``inline="always"``) works on its IR, before typing: the callee's
IR is copied into the caller and typed, lowered to LLVM and optimised again at every call
site. For the few large functions the integrator calls at several sites (the accelerator
queries in ``trace`` and ``shadow_transmittance``, the primitive dispatch in each query's
leaf loop and plane loop, the surface lookups) that repeated front-end work was the
largest part of a first render's compile.

A function marked ``inline="llvm"`` is compiled as an ordinary Numba function instead
(typed, lowered and optimised once, in a library of its own) and its callers call it;
before a caller's library runs LLVM's module optimisation, :func:`install` gives every
linked-in definition of such a function LLVM's ``alwaysinline`` attribute, so the
optimiser inlines it at each call, where its arguments (the scene tuple's ~20 array
structs, the ray) become plain values again. The machine code is that of an inlined
function, as before: no call, and no copy of the scene tuple (_jit.py says why that
matters). Results are the same bit for bit: LLVM inlines without reassociating any float
arithmetic (no fastmath).

Every jitted function of the project is typed for its arguments' plain types when
jitted code calls it (``_jit._typed_plainly``: a literal ``False`` as ``bool``), so one
compile serves every call site.

Functions are told apart by the start of their mangled LLVM name (Numba mangles
``module.qualname`` the Itanium way, then its ABI tags and argument types), so a copy that
must not be inlined needs a name of its own (``scanray._jit.renamed``).

Uses ``numba.core.codegen.CPUCodeLibrary._optimize_final_module`` of Numba 0.59-0.68
(pyproject bounds the version); where it is missing nothing is marked and the functions
are ordinary calls.
"""

from __future__ import annotations

_names: list[tuple[str, str]] = []  # (module, qualname) of the marked functions
_prefixes: tuple[str, ...] = ()  # their mangled-name prefixes, made on first use
_installed = False


def mark(py_func) -> None:
    """Inline ``py_func``'s compiled code at every call (once :func:`install` ran)."""
    global _prefixes
    _names.append((py_func.__module__, py_func.__qualname__))
    _prefixes = ()


def is_marked(py_func) -> bool:
    return (py_func.__module__, py_func.__qualname__) in _names


def _prefix_table() -> tuple[str, ...]:
    global _prefixes
    if len(_prefixes) != len(_names):
        from numba.core.funcdesc import qualifying_prefix
        from numba.core.itanium_mangler import PREFIX, mangle_identifier

        # "_ZN7scanray5accel5prims14intersect_prim", then "B" (ABI tags) or "E"
        _prefixes = tuple(PREFIX + mangle_identifier(qualifying_prefix(m, q))[:-1]
                          for m, q in _names)
    return _prefixes


def mark_module(module) -> int:
    """Give the marked functions defined in the LLVM ``module`` ``alwaysinline``; returns
    how many."""
    prefixes = _prefix_table()
    n = 0
    for fn in module.functions:
        name = fn.name
        if not name.startswith("_ZN") or fn.is_declaration:
            continue
        for p in prefixes:
            if name.startswith(p) and name[len(p):len(p) + 1] in ("B", "E"):
                fn.add_function_attribute("alwaysinline")
                n += 1
                break
    return n


def install() -> None:
    """Mark each library's module before LLVM optimises it (a no-op once installed)."""
    global _installed
    if _installed:
        return
    _installed = True
    from numba.core.codegen import CPUCodeLibrary

    original = getattr(CPUCodeLibrary, "_optimize_final_module", None)
    if original is None:  # not the internals this was written for
        return

    def _optimize_final_module(self):
        if _names:
            mark_module(self._final_module)
        return original(self)

    CPUCodeLibrary._optimize_final_module = _optimize_final_module
