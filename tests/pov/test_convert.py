"""``scanray convert``: the interpreted scene as TOML reads back to the same packed scene."""

from pathlib import Path

import numpy as np
import pytest

import scanray
from scanray.cli import main
from scanray.scene.pack import pack
from scanray.scene.pov import load_pov

SCENES = Path(__file__).parent / "scenes"


@pytest.mark.parametrize("name", ["polygon", "fillite", "atten1", "chesmsh", "skygrad",
                                  "elliptic"])
def test_convert_round_trip(tmp_path, name):
    out = tmp_path / f"{name}.toml"
    assert main(["convert", str(SCENES / f"{name}.pov"), "-o", str(out)]) == 0
    a = pack(load_pov(SCENES / f"{name}.pov", warn=None))
    b = pack(scanray.load_scene(out))
    assert all(np.array_equal(x, y) for x, y in zip(a.arrays, b.arrays, strict=True))


def test_convert_refuses_other_inputs(tmp_path, capsys):
    (tmp_path / "a.toml").write_text("")
    assert main(["convert", str(tmp_path / "a.toml")]) == 2
    assert "convert reads POV-Ray scenes" in capsys.readouterr().err
