"""The new primitives against POV-Ray's own: examples/primitives.toml rendered by scanray
and its POV-Ray twin rendered by POV-Ray 3.7 (references/, made by
make_povray_reference.py) agree to the issue's PSNR target. An independent check of the
intersections, normals, caps, holes and transforms, by a renderer nobody here wrote."""

from pathlib import Path

import numpy as np
from PIL import Image

import scanray
from scanray.image.tonemap import to_8bit

HERE = Path(__file__).parent
SCENE = HERE.parents[1] / "examples" / "primitives.toml"
#: the target benchmarks/ holds the POV-Ray twins to; 48.6 dB measured at 96x72 (51.1 dB at 320x240)
PSNR_TARGET_DB = 30.0


def test_primitives_agree_with_povray(tmp_path):
    ref = np.asarray(Image.open(HERE / "references" / "primitives_povray_96x72.png")
                     .convert("RGB"), dtype=np.float64)
    # POV-Ray's +A0.0 +AM1 +R4 -J: a regular 4x4 grid in every pixel
    img = scanray.render(SCENE, width=96, height=72, spp=16, aa="stratified", jitter=False,
                         quiet=True).image
    ours = to_8bit(img).astype(np.float64)
    mse = float(np.mean((ours - ref) ** 2))
    psnr = 10 * np.log10(255.0 ** 2 / mse) if mse > 0 else np.inf
    if psnr < PSNR_TARGET_DB:
        Image.fromarray(np.concatenate([ours, ref, np.abs(ours - ref) * 4], axis=1)
                        .clip(0, 255).astype(np.uint8)).save(tmp_path / "scanray_povray_diff.png")
    assert psnr >= PSNR_TARGET_DB, f"{psnr:.1f} dB; images in {tmp_path}"
