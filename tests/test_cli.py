"""The command line: outputs, stats JSON, exit codes, one-line errors."""

import json
import subprocess
import sys

import pytest

from scanray.cli import main

SMALL = ["--width", "32", "--height", "24"]


def test_render_writes_png_and_stats(tmp_path, capsys):
    out = tmp_path / "w.png"
    st = tmp_path / "s.json"
    assert main(["render", "-o", str(out), "--stats", str(st), *SMALL]) == 0
    assert out.read_bytes()[:4] == b"\x89PNG"
    s = json.loads(st.read_text())
    for k in ("rays_primary", "rays_shadow", "rays_reflected", "rays_refracted",
              "intersection_tests", "mrays_per_s", "seconds"):
        assert k in s
    err = capsys.readouterr().err
    assert "32x24" in err and "rays" in err and "Mrays/s" in err


def test_quiet_prints_nothing(tmp_path, capsys):
    assert main(["render", "-o", str(tmp_path / "q.png"), "--quiet", *SMALL]) == 0
    c = capsys.readouterr()
    assert c.out == "" and c.err == ""


def test_aov_files(tmp_path):
    assert main(["render", "-o", str(tmp_path / "a.png"), "--aov", "depth,id", "--quiet",
                 *SMALL]) == 0
    assert (tmp_path / "a.depth.pfm").exists() and (tmp_path / "a.id.pfm").exists()


@pytest.mark.parametrize("args,match", [
    (["render", "--width", "-1"], "width"),
    (["render", "--spp", "0"], "spp"),
    (["render", "missing.toml"], "missing.toml: no such file"),
    (["render", "-o", "x.jpeg"], "unknown image format"),
    (["render", "--accel", "kd"], "invalid choice"),
])
def test_bad_input_exit_2_one_line(args, match, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as e:
        code = main(args)
        raise SystemExit(code)
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert match in err[-1] and "Traceback" not in "\n".join(err)
    assert not list(tmp_path.glob("*.png"))  # nothing half-written


def test_bad_scene_file_names_field(tmp_path, capsys):
    p = tmp_path / "scene.toml"
    p.write_text('[[objects]]\nkind = "sphere"\nradius = -1\n')
    assert main(["render", str(p), "-o", str(tmp_path / "x.png")]) == 2
    assert capsys.readouterr().err.strip() == \
        f"scanray: error: {p}: objects[0].radius: must be > 0, got -1"


def test_module_entry_point_and_version():
    r = subprocess.run([sys.executable, "-m", "scanray", "--version"], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.startswith("scanray ")


def test_exr_multilayer_and_16bit_png(tmp_path):
    import numpy as np
    from PIL import Image

    from scanray.image.exr import read_exr

    out = tmp_path / "a.exr"
    assert main(["render", "-o", str(out), "--aov", "depth,normal,id", "--quiet", *SMALL]) == 0
    ch = read_exr(out)
    assert ch["RGB"].shape == (24, 32, 3) and ch["depth.Z"].shape == (24, 32)
    assert np.isinf(ch["depth.Z"][0, 0]) and np.isfinite(ch["depth.Z"][-1, 0])
    assert main(["render", "-o", str(tmp_path / "b.png"), "--bits", "16", "--quiet", *SMALL]) == 0
    with Image.open(tmp_path / "b.png") as im:
        assert im.mode.startswith("I;16") or im.mode in ("RGB", "I") and im.size == (32, 24)


def test_render_of_many_sphere_tables_is_the_image_of_the_tables(tmp_path, monkeypatch):
    """`scanray render` reads a big file's sphere tables as columns (load_scene's
    compact): the same picture and object ids as the tables read one by one."""
    import numpy as np
    from PIL import Image

    from scanray.image.io import read_pfm
    from scanray.scene import toml_tables

    lines = ["[camera]\nposition = [0, 0, -6]\nlook_at = [0, 0, 0]\n",
             '[[lights]]\nkind = "point"\nposition = [0, 5, -5]\n',
             "[materials.red]\ncolor = [0.9, 0.1, 0.1]\n",
             '[[objects]]\nkind = "plane"\npoint = [0, 0, 1]\nnormal = [0, 0, -1]\n']
    for i in range(6000):  # > MIN_TOML_ARRAYS_BYTES of tables, objects 1..6000
        x, y = divmod(i, 80)
        lines.append(f'[[objects]]\nkind = "sphere"\ncenter = [{x * 0.05 - 1.8!r}, '
                     f'{y * 0.05 - 2!r}, 0]\nradius = 0.03\n'
                     + ('material = "red"\n' if i % 3 else ""))
    scene = tmp_path / "many.toml"
    scene.write_text("".join(lines))
    images = []
    for min_run in (toml_tables.MIN_RUN, 10 ** 9):  # columns, then no runs at all
        monkeypatch.setattr(toml_tables, "MIN_RUN", min_run)
        out = tmp_path / f"r{min_run}.png"
        assert main(["render", str(scene), "-o", str(out), "--aov", "id", "--quiet",
                     *SMALL]) == 0
        images.append((np.asarray(Image.open(out)), read_pfm(out.with_suffix(".id.pfm"))))
    (a, ida), (b, idb) = images
    assert np.array_equal(a, b) and np.array_equal(ida, idb)
    assert len(np.unique(ida)) > 20  # many spheres in view, each its own id
