"""The benchmarks run from a clone: no path outside the repository, the shipped bunny found
without any set-up, larger models from the folder SCANRAY_MODELS names, and a missing one
reported by name. Nothing is timed here."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BENCH = ROOT / "benchmarks"


@pytest.fixture
def bench_modules(monkeypatch):
    """benchmarks/ importable for one test (it would shadow dask's `distributed` after)."""
    monkeypatch.syspath_prepend(str(BENCH))
    import models
    from scenes import make

    yield models, make
    for name in ("models", "scenes.make", "scenes"):
        sys.modules.pop(name, None)


def test_no_benchmark_reads_outside_the_repository():
    pattern = re.compile(r"/work/|shared/models|\.\./\.\./\.\.|parents\[2\]\s*/\s*\"shared")
    for p in sorted(BENCH.rglob("*")):
        if p.suffix in (".py", ".toml", ".json", ".pov", ".inc") and p.is_file():
            for k, line in enumerate(p.read_text(errors="replace").splitlines(), 1):
                assert not pattern.search(line), f"{p.relative_to(ROOT)}:{k}: {line.strip()}"


def test_shipped_models_need_no_setup(bench_modules, monkeypatch):
    models, make = bench_modules
    monkeypatch.delenv(models.ENV, raising=False)
    assert models.find("stanford-bunny.obj") == models.SHIPPED / "stanford-bunny.obj"
    assert make.catalog(Path("/nonexistent"))["bunny"].available


def test_a_named_folder_supplies_larger_models(bench_modules, monkeypatch, tmp_path):
    models, make = bench_modules
    monkeypatch.setenv(models.ENV, str(tmp_path))
    cat = make.catalog(tmp_path / "work")
    assert models.find("dragon.obj") is None and not cat["dragon"].available
    line = models.missing("dragon.obj")
    assert "dragon.obj" in line and str(tmp_path) in line and models.ENV in line
    assert "\n" not in line
    (tmp_path / "dragon.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    assert models.find("dragon.obj") == tmp_path / "dragon.obj" and cat["dragon"].available
    make.write_scene_file(cat["dragon"])  # the scene file names the model where it was found
    text = cat["dragon"].scene_file.read_text()
    assert f'file = "{(tmp_path / "dragon.obj").as_posix()}"' in text


def test_models_option_reaches_the_scripts(tmp_path):
    """`make.py --models DIR` lists the dragon as available once DIR has it."""
    (tmp_path / "dragon.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    code = (f"import sys; sys.path.insert(0, {str(BENCH)!r}); import models, argparse;"
            "ap = argparse.ArgumentParser(); models.add_argument(ap);"
            f"models.use(ap.parse_args(['--models', {str(tmp_path)!r}]));"
            "print(models.find('dragon.obj'))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == str((tmp_path / "dragon.obj").resolve())
