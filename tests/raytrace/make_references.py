"""Regenerate the reference images, deliberately (never to make a failing test pass):

    python tests/raytrace/make_references.py

Each reference was looked at by eye when it was made; look again after regenerating.
"""

from pathlib import Path

import scanray

HERE = Path(__file__).parent / "references"

#: name -> (scene, options): small renders, compared with a tolerance in test_render.py
REFERENCES = {
    "whitted_96x72": (None, {"width": 96, "height": 72}),
    "whitted_96x72_spp4": (None, {"width": 96, "height": 72, "spp": 4}),
}

if __name__ == "__main__":
    HERE.mkdir(exist_ok=True)
    for name, (scene, opts) in REFERENCES.items():
        scanray.render(scene, **opts).save(HERE / f"{name}.png")
        print("wrote", HERE / f"{name}.png")
