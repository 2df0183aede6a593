"""Regenerate the POV-Ray reference of examples/primitives.toml, deliberately (never to make
a failing test pass); it needs POV-Ray 3.7 (apt-get install povray):

    python tests/geometry/make_povray_reference.py

Writes references/primitives.pov, the scene's POV-Ray twin (benchmarks/scenes/povwriter.py:
POV-Ray's own cylinder, cone and disc), and references/primitives_povray_96x72.png, POV-Ray's
render of it at 16 samples a pixel (+A0.0 +AM1 +R4 -J). Look at the image after regenerating.
"""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))

import povray  # noqa: E402
from scenes.povwriter import write_twin  # noqa: E402

import scanray  # noqa: E402
from scanray.scene.pack import pack  # noqa: E402

HERE = Path(__file__).parent / "references"
SIZE = (96, 72)

if __name__ == "__main__":
    exe = povray.find()
    if exe is None:
        sys.exit(f"POV-Ray not found ({povray.INSTALL_HINT})")
    HERE.mkdir(exist_ok=True)
    sc = scanray.load_scene(ROOT / "examples" / "primitives.toml")
    pov = HERE / "primitives.pov"
    write_twin(sc, pack(sc), pov)
    out = HERE / f"primitives_povray_{SIZE[0]}x{SIZE[1]}.png"
    povray.render(exe, pov, out, *SIZE, threads=1, aa16=True)
    print("wrote", pov, "and", out, f"({povray.version(exe)})")
