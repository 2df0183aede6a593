"""What every fuzzed input must end as: a rendered image or one SceneError line.

``FUZZ_SCALE`` (environment variable ``SCANRAY_FUZZ_SCALE``, default 1) multiplies every
fuzz test's example count: CI runs a few hundred inputs in all; a long local run finds more.
"""

from __future__ import annotations

import os
import warnings

import numpy as np
from hypothesis import HealthCheck, settings

import scanray
from scanray.errors import SceneError

FUZZ_SCALE = max(1, int(os.environ.get("SCANRAY_FUZZ_SCALE", "1")))
#: a tiny render: every input that loads is drawn, fast
TINY = {"width": 8, "height": 6, "spp": 1, "max_depth": 3, "aa": "none", "quiet": True}


def fuzz_settings(examples: int):
    """Hypothesis settings for a fuzz test: ``examples`` x FUZZ_SCALE inputs, a deadline
    (a slow input is a finding) loose enough for a loaded 2-core CI machine."""
    return settings(max_examples=examples * FUZZ_SCALE, deadline=10_000,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                           HealthCheck.filter_too_much])


def warm_up() -> None:
    """Load (or compile) the render kernels before the first timed example: a compile is
    not the input's fault, and the deadline would count it."""
    from scanray.accel import BRUTE_FORCE_MAX
    from scanray.scene.load import scene_from_dict

    # brute force (accel "auto" for a few objects) and the BVH (for more: an input mesh
    # of more triangles than BRUTE_FORCE_MAX)
    many = [{"kind": "sphere", "center": [i, 0, 0], "radius": 0.4}
            for i in range(BRUTE_FORCE_MAX + 1)]
    for objects in ([], [{"kind": "sphere"}], [{"kind": "mesh", "vertices": [[0, 0, 0], [1, 0, 0],
                                                                              [0, 1, 0]],
                                               "faces": [[0, 1, 2]]}], many):
        renders_or_refuses(lambda o=objects: scene_from_dict({"objects": o}))


def one_line(e: SceneError) -> str:
    msg = str(e)
    assert msg and "\n" not in msg and "Traceback" not in msg, msg
    return msg


def renders_or_refuses(load) -> str:
    """Call ``load()`` (a Scene) and render it tiny; "image" or "error" (one line)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # SceneWarning, MeshWarning: warnings, not errors
        try:
            scene = load()
            img = scanray.render(scene, **TINY).image
        except SceneError as e:
            one_line(e)
            return "error"
    assert img.shape == (6, 8, 3) and np.isfinite(img).all()
    return "image"
