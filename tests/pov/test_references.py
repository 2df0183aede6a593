"""POV-Ray's own sample scenes and scanray's test scenes (skygrad: sky_sphere gradients;
elliptic: cylinders, cones and discs made elliptic), rendered by POV-Ray 3.7
(tests/pov/make_references.py) and by scanray at 16 samples a pixel on the same regular
grid (POV-Ray's ``-J``: no jitter): PSNR >= 30 dB each (the benchmarks' measure for twin
scenes). A failing comparison writes scanray's image and the difference beside the test's
tmp folder."""

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import scanray
from scanray.scene.pov import load_pov

HERE = Path(__file__).parent
PSNR_MIN_DB = 30.0


def psnr(a: np.ndarray, b: np.ndarray) -> float:
    mse = float(np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2))
    return 10 * np.log10(255.0 ** 2 / mse) if mse > 0 else float("inf")


@pytest.mark.parametrize("name", ["polygon", "fillite", "chesmsh", "atten1", "skygrad",
                                  "elliptic", "lights"])
def test_matches_povray(name, tmp_path):
    ref = np.asarray(Image.open(HERE / "references" / f"{name}.png").convert("RGB"))
    h, w = ref.shape[:2]
    scene = load_pov(HERE / "scenes" / f"{name}.pov", warn=None, width=w, height=h)
    res = scanray.render(scene, width=w, height=h, spp=16, jitter=False)
    out = tmp_path / f"{name}.png"
    res.save(out)
    ours = np.asarray(Image.open(out).convert("RGB"))
    db = psnr(ours, ref)
    if db < PSNR_MIN_DB:
        diff = np.abs(ours.astype(int) - ref.astype(int)).max(axis=2).clip(0, 63) * 4
        Image.fromarray(diff.astype(np.uint8)).save(tmp_path / f"{name}.diff.png")
    assert db >= PSNR_MIN_DB, f"{name}: {db:.1f} dB (images in {tmp_path})"
