"""Regenerate the Mitsuba 3 reference of the radiosity tests -- deliberately only:

    PYTHONPATH=src python tests/radiosity/make_references.py

examples/cornell_radiosity.toml at 48 x 48, 4096 samples a pixel of Mitsuba's path tracer
(scalar_rgb; about a minute on two cores), as linear float32 .npy. Needs ``mitsuba``
(the ``benchmarks`` extra); the tests only read the file.
"""

from pathlib import Path

import numpy as np

from scanray.radiosity.mitsuba import render_mitsuba
from scanray.scene.load import load_scene

ROOT = Path(__file__).resolve().parents[2]
OUT = Path(__file__).resolve().parent / "references" / "cornell_48.npy"
SIZE, SPP = 48, 4096

if __name__ == "__main__":
    img = render_mitsuba(load_scene(ROOT / "examples" / "cornell_radiosity.toml"), SPP, SIZE,
                         SIZE)
    np.save(OUT, img.astype(np.float32))
    print(f"wrote {OUT} ({img.shape}, mean {img.mean():.4f})")
