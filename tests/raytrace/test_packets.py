"""Camera rays and their shadow rays traced as packets (raytrace/packets.py) give the same
picture as every ray traced by itself: bit for bit, with the same ray counts, over a scene
with what the packets must get right: spheres, a triangle mesh, a glass sphere (filtered
shadows), a floor plane, a point light, a spot, an area light and a shadowless light,
jittered samples and tiles that are not whole blocks."""

from pathlib import Path

import numpy as np
import pytest

import scanray

SCENE = {
    "camera": {"position": [0.0, 2.2, -5.0], "look_at": [0.0, 0.6, 0.0], "fov": 45.0,
               "width": 44, "height": 30},
    "render": {"max_depth": 3, "background": [0.4, 0.5, 0.7], "ambient": [0.2, 0.2, 0.2]},
    "lights": [
        {"kind": "point", "position": [-4.0, 6.0, -3.0], "color": [0.8, 0.8, 0.8]},
        {"kind": "spot", "position": [3.0, 5.0, -2.0], "point_at": [0.0, 0.0, 0.0],
         "color": [0.5, 0.4, 0.3]},
        {"kind": "point", "position": [0.0, 5.0, 3.0], "color": [0.3, 0.3, 0.4],
         "area_axis1": [1.0, 0.0, 0.0], "area_axis2": [0.0, 0.0, 1.0], "area_size": [2, 2]},
        {"kind": "point", "position": [2.0, 1.0, -4.0], "color": [0.2, 0.2, 0.2],
         "shadows": False},
    ],
    "materials": {
        "floor": {"pattern": "checker", "color": [0.8, 0.8, 0.8], "color2": [0.2, 0.2, 0.2]},
        "red": {"color": [0.8, 0.2, 0.2], "ks": 0.4, "shininess": 40, "kr": 0.3},
        "glass": {"color": [0.9, 0.95, 1.0], "kd": 0.05, "kt": 0.8, "ior": 1.5},
    },
    "objects": [
        {"kind": "plane", "point": [0.0, 0.0, 0.0], "normal": [0.0, 1.0, 0.0],
         "material": "floor"},
        {"kind": "sphere", "center": [-0.8, 0.6, 0.3], "radius": 0.6, "material": "red"},
        {"kind": "sphere", "center": [0.7, 0.5, -0.6], "radius": 0.5, "material": "glass"},
        {"kind": "box", "min": [0.4, 0.0, 0.6], "max": [1.4, 0.8, 1.4], "material": "red"},
    ] + [{"kind": "sphere", "center": [x, 0.12, z], "radius": 0.12, "material": "red"}
         for x in (-1.8, -1.2, 1.8) for z in (-1.5, -0.9, 1.9)],
}
COUNTS = ("rays_primary", "rays_shadow", "rays_reflected", "rays_refracted", "samples")


@pytest.mark.parametrize("opts", [{}, {"spp": 4, "seed": 3}, {"tile_size": 13}])
def test_packets_give_the_picture_of_single_rays(opts):
    packets = scanray.render(SCENE, accel="bvh", quiet=True, **opts)
    # AOVs count each pixel's own work, so that render traces every ray by itself
    single = scanray.render(SCENE, accel="bvh", aov="depth", quiet=True, **opts)
    brute = scanray.render(SCENE, accel="none", quiet=True, **opts)
    assert np.array_equal(packets.image, single.image)
    assert np.array_equal(packets.image, brute.image)
    for key in COUNTS:
        assert packets.stats[key] == single.stats[key] == brute.stats[key], key
    assert packets.stats["rays_shadow"] > packets.stats["rays_primary"]
    # the walk shared: fewer node visits than the rays' own walks
    assert packets.stats["nodes_visited"] < single.stats["nodes_visited"]


def test_packets_on_a_mesh_with_smooth_normals():
    """The bunny (69k triangles, smooth normals, a mirror sphere): the shadow rays start
    where the ray tree starts them, so the packets' answers are the ray tree's."""
    bunny = Path(__file__).parents[2] / "examples" / "bunny.toml"
    opts = {"width": 40, "height": 30, "quiet": True}
    packets = scanray.render(bunny, accel="bvh", **opts)
    single = scanray.render(bunny, accel="bvh", aov="depth", **opts)
    assert np.array_equal(packets.image, single.image)
    for key in COUNTS:
        assert packets.stats[key] == single.stats[key], key
