"""A warm start-up loads what a render needs and no more (docs/startup.md): guarded here by
what a ``scanray render`` process imports and initialises, not by timing it."""

import gc
import json
import subprocess
import sys

from scanray.cli import main

SMALL = ["--width", "32", "--height", "24"]

#: imported only by the features that use them: never by a render of the default scene
NOT_FOR_A_RENDER = ("dask", "distributed", "trimesh", "scipy", "imageio", "OpenEXR", "PIL",
                    "tqdm", "lark", "rtoml", "aiohttp", "watchfiles", "matplotlib",
                    # Numba's lowering registries: a refresh of its target context, which a
                    # load from the cache does not need (_jit.py)
                    "numba.np.linalg", "numba.typed.typeddict", "numba.np.random",
                    "numba.cpython.cmathimpl", "numba.misc.cffiimpl",
                    # the modules only the loaded code's environments name, NumPy's masked
                    # arrays (_jit._rebuild_env, _typeof_ndarray), what Numba imports for rare
                    # cases (cli.import_numba), the threads' fork lock
                    # (cli.threads_start_unforked), the parsers of the other commands
                    "numba.np.arrayobj", "numba.cpython.unicode", "numpy.ma", "yaml",
                    "importlib.metadata", "multiprocessing", "scanray.commands.info",
                    "scanray.commands.convert")

#: run as the ``scanray`` command runs, then report the process's state as JSON
PROBE = """
import gc, json, sys
from scanray import cli
code = cli.entry()
from numba.core.dispatcher import Dispatcher
from numba.core.runtime import rtsys
from scanray.accel import traverse
jitted = [v for m in list(sys.modules.values()) if m and m.__name__.startswith("scanray")
          for v in vars(m).values() if isinstance(v, Dispatcher)]
jitted += list(traverse._copies.values())  # the tile loop's copy for the accelerator
jitted += [d.__dict__["_jit_twin"] for d in jitted if "_jit_twin" in d.__dict__]
print(json.dumps({
    "code": code, "modules": sorted(sys.modules), "gc_enabled": gc.isenabled(),
    "frozen": gc.get_freeze_count(), "nrt_module_compiled": rtsys._init,
    "libraries": sorted({type(c.library).__name__ for d in jitted
                         for c in d.overloads.values()}),
}))
"""


def _probe(*args: str) -> dict:
    r = subprocess.run([sys.executable, "-c", PROBE, *args], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.splitlines()[-1])


def test_warm_render_imports_and_initialises_only_what_it_needs(tmp_path):
    # in this process first: compiles what the render needs, if the cache lacks it
    assert main(["render", "-o", str(tmp_path / "warm.png"), "--quiet", *SMALL]) == 0
    st = _probe("render", "-o", str(tmp_path / "w.png"), "--quiet", *SMALL)
    assert st["code"] == 0 and (tmp_path / "w.png").stat().st_size > 0
    loaded = [m for m in st["modules"] if m.split(".")[0] in NOT_FOR_A_RENDER
              or any(m == n or m.startswith(n + ".") for n in NOT_FOR_A_RENDER)]
    assert not loaded, f"a warm default render imported {loaded}"
    # the collector is back on, with the start-up's objects frozen out of it (cli.entry)
    assert st["gc_enabled"] and st["frozen"] > 10_000
    # loads registered the runtime's C functions only, and kept the bitcode unparsed
    assert st["nrt_module_compiled"] is False
    assert st["libraries"] == ["_LazyBitcodeLibrary"]


AFTER_A_LOAD = """
import sys
import numba
import numpy as np
from scanray.cli import main
main(["render", "-o", sys.argv[1], "--quiet", "--width", "8", "--height", "8"])
unimported = "numba.np.arrayobj" not in sys.modules

@numba.njit
def f(n):  # arrays and strings: what the modules the load left unimported implement
    a = np.empty(n)
    a[:] = 1.5
    return a.sum(), len("ab" + str(n)), hash("ab") == hash("a" + "b")

print(unimported, f(3))
"""


def test_a_compile_after_a_load_finds_what_the_load_left_unimported(tmp_path):
    r = subprocess.run([sys.executable, "-c", AFTER_A_LOAD, str(tmp_path / "a.png")],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split("\n")[-2] == "True (4.5, 3, True)"


def test_the_program_exits_with_the_commands_code_and_output(tmp_path):
    run = [sys.executable, "-m", "scanray", "render", *SMALL]
    ok = subprocess.run([*run, "-o", str(tmp_path / "a.png"), "--stats",
                         str(tmp_path / "a.json")], capture_output=True, text=True,
                        timeout=600)
    assert ok.returncode == 0, ok.stderr
    assert ok.stderr.startswith(f"{tmp_path / 'a.png'}: 32x24, ")
    assert json.loads((tmp_path / "a.json").read_text())["width"] == 32
    assert (tmp_path / "a.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "a.png"]  # no temp files
    bad = subprocess.run([*run, "-o", str(tmp_path / "a.xyz")], capture_output=True,
                         text=True, timeout=600)
    assert bad.returncode == 2 and bad.stderr.startswith("scanray: error: ")
    # atexit handlers still run, after the command, and the exit code is the command's
    code = ("import atexit, sys; from scanray import cli; "
            "atexit.register(lambda: print('atexit ran', flush=True)); "
            "sys.argv = ['scanray', 'render', '-o', sys.argv[1], '--quiet', '--width', '8', "
            "'--height', '8']; sys.exit(cli.console())")
    r = subprocess.run([sys.executable, "-c", code, str(tmp_path / "b.png")],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0 and r.stdout == "atexit ran\n", r.stderr


def test_a_profiled_program_ends_the_usual_way(tmp_path):
    """Under cProfile the program returns to the profiler, which writes its statistics."""
    prof = tmp_path / "render.prof"
    r = subprocess.run([sys.executable, "-m", "cProfile", "-o", str(prof), "-m", "scanray",
                        "render", *SMALL, "-o", str(tmp_path / "a.png"), "--quiet"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert prof.stat().st_size > 0 and (tmp_path / "a.png").exists()


def test_one_command_parser_is_the_same_command():
    from scanray.cli import build_parser

    def render_help(p):
        sub = next(a for a in p._actions if a.__class__.__name__ == "_SubParsersAction")
        return sub.choices["render"].format_help()

    one, every = build_parser("render"), build_parser()
    assert render_help(one) == render_help(every)
    assert build_parser("no-such-command").format_help() == every.format_help()


def test_import_and_help_do_not_load_numba():
    code = ("import sys, scanray; scanray.__version__; from scanray.cli import build_parser; "
            "build_parser(); print('numba' in sys.modules, len(dir(scanray)) > 20)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["False", "True"]


def test_api_names_resolve_on_first_use():
    import scanray

    assert scanray.render.__module__ == "scanray.api"
    assert scanray.Scene.__module__ == "scanray.scene.model"
    assert {name: getattr(scanray, name) for name in scanray.__all__}
    assert scanray.RayCaster.__name__ == "RayCaster"


def test_main_from_python_leaves_the_collector_alone(tmp_path):
    frozen = gc.get_freeze_count()
    assert main(["render", "-o", str(tmp_path / "a.png"), "--quiet", *SMALL]) == 0
    assert gc.isenabled() and gc.get_freeze_count() == frozen


LINK = """
import numba
from scanray.geometry.vec import cross, dot
a, b = (1.0, 2.0, 3.0), (4.0, 5.0, 6.0)
dot(a, b), cross(a, b)

@numba.njit
def caller(a, b):  # a new compile that links against dot's and cross's libraries
    return dot(a, b) * 2.0 + cross(a, b)[0]

print(caller(a, b), sorted({type(c.library).__name__ for c in dot.overloads.values()}))
"""


def test_a_compile_links_against_kernels_loaded_from_the_cache():
    runs = [subprocess.run([sys.executable, "-c", LINK], capture_output=True, text=True,
                           timeout=600) for _ in range(2)]  # the first may fill the cache
    for r in runs:
        assert r.returncode == 0, r.stderr
    value, kind = runs[1].stdout.split(maxsplit=1)
    assert float(value) == 61.0 and "_LazyBitcodeLibrary" in kind
