"""Helpers for the POV-Ray tests: scenes written to a temporary folder and read back."""

from __future__ import annotations

from pathlib import Path

import pytest

from scanray.scene.pov import load_pov
from scanray.scene.pov.objects import SceneParser

HERE = Path(__file__).parent
SCENES = HERE / "scenes"


@pytest.fixture
def run_pov(tmp_path):
    """``run_pov(text, **files)`` -> the interpreter after reading ``text`` as scene.pov
    (other files, e.g. ``inc="..."``, are written beside it as NAME.inc); its ``log`` holds
    the warning and #debug lines."""

    def run(text: str, files: dict | None = None, strict: bool = False, **kw):
        for name, body in (files or {}).items():
            (tmp_path / name).write_text(body)
        p = tmp_path / "scene.pov"
        p.write_text(text)
        log: list[str] = []
        sp = SceneParser(warn=log.append, strict=strict, **kw)
        sp.log = log
        sp.run(str(p))
        return sp

    return run


@pytest.fixture
def value(run_pov):
    """``value(expr_text, prelude="")`` -> the value #declared from the expression."""

    def ev(expr: str, prelude: str = ""):
        sp = run_pov(f"{prelude}\n#declare R = {expr};\n")
        return sp.lookup("R")

    return ev


@pytest.fixture
def load_scene_text(tmp_path):
    """``load_scene_text(text, **kw)`` -> the Scene of ``text`` written as s.pov and read by
    load_pov(**kw); its ``log`` holds the warnings."""

    def load(text: str, **kw):
        p = tmp_path / "s.pov"
        p.write_text(text)
        log: list[str] = []
        sc = load_pov(p, warn=log.append, **kw)
        sc.log = log
        return sc

    return load
