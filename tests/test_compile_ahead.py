"""A first run compiles on two processes (scanray._compile_ahead): the helper's kernels load
in the render, none is compiled twice, and the pixels are those of kernels compiled alone."""

import json
import os
import pickle
import subprocess
import sys
from pathlib import Path

import pytest
from numba import config
from numba.core import types as nb

import scanray
from scanray import _compile_ahead as ca
from scanray.cli import main

pytestmark = pytest.mark.skipif(config.DISABLE_JIT, reason="compiled code only")

SRC = str(Path(scanray.__file__).resolve().parents[1])
SMALL = ["--width", "16", "--height", "12", "--quiet"]


def _env(**extra: str) -> dict:
    return {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", ""),
            **extra}


@pytest.mark.skipif(ca._cores() < 2, reason="the helper runs on a second core")
def test_a_first_render_compiles_on_two_processes_and_renders_the_same(tmp_path):
    # an empty kernel cache: the default scene's tile loop is compiled, with the helper
    out, stats = tmp_path / "first.png", tmp_path / "first.json"
    r = subprocess.run([sys.executable, "-m", "scanray", "render", *SMALL, "-o", str(out),
                        "--stats", str(stats)], env=_env(SCANRAY_CACHE_DIR=str(tmp_path / "c")),
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    helper = json.loads(stats.read_text())["compile_helper"]
    assert helper["helper"] and helper["helper_ok"]
    # every planned callee was compiled once, by one of the two processes: the plan's
    # signatures are those the tile loop asks for
    assert helper["compiled_again"] == []
    # the same pixels as this process's kernels (compiled here or loaded from its cache)
    assert main(["render", *SMALL, "-o", str(tmp_path / "here.png")]) == 0
    assert out.read_bytes() == (tmp_path / "here.png").read_bytes()


def test_the_helper_compiles_what_it_claims_and_survives_a_stale_signature(tmp_path):
    v3 = nb.UniTuple(nb.float64, 3)
    it = "scanray.raytrace.integrator"
    calls = {"sky_color": (it, False, (nb.Array(nb.float64, 2, "C"), v3, v3)),
             "surface_color": (it, False, (nb.int64,))}  # no such call: fails to compile
    claims = tmp_path / "claims"
    claims.mkdir()
    (claims / "sky_color.claim").touch()  # taken by the render: the helper leaves it
    par = ("scanray.geometry.vec", "madd", (v3, v3, nb.float64))
    r = subprocess.run([sys.executable, "-m", "scanray._compile_ahead"],
                       input=pickle.dumps((str(claims), 0, calls, par)), capture_output=True,
                       timeout=300, env=_env(NUMBA_CACHE_DIR=str(tmp_path / "cache")))
    assert r.returncode == 0, r.stderr
    assert (claims / "surface_color.claim").exists() and (claims / "surface_color.done").exists()
    assert not (claims / "sky_color.done").exists()  # the render's to mark


def test_no_helper_when_turned_off(monkeypatch):
    monkeypatch.setenv("SCANRAY_COMPILE_AHEAD", "0")
    assert ca.begin(None, (), 0, None) is None
