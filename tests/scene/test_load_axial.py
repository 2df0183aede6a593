"""Cylinders, cones and discs in scene files: the documented forms load and pack to the
rows the kernels read; degenerate sizes and transforms that would make them elliptic are
one clear error naming the field; transforms that keep them circular move their
parameters."""

import math

import numpy as np
import pytest

from scanray import SceneError
from scanray.scene import layout as L
from scanray.scene import model as m
from scanray.scene.load import scene_from_dict
from scanray.scene.pack import pack

CYL = {"kind": "cylinder", "base": [0, 0, 0], "cap": [0, 2, 0], "radius": 0.5, "open": False}
CONE = {"kind": "cone", "base": [0, 0, 0], "base_radius": 1.0, "cap": [0, 2, 0],
        "cap_radius": 0.0, "open": False}
DISC = {"kind": "disc", "center": [0, 1, 0], "normal": [0, 0, 1], "radius": 1.0,
        "hole_radius": 0.0}


def one(d):
    return scene_from_dict({"objects": [d]}, source="s.toml")


def test_documented_forms_load():
    sc = scene_from_dict({"objects": [CYL, CONE, DISC]})
    c, k, d = sc.objects
    assert isinstance(c, m.Cylinder) and c.radius == 0.5 and c.open is False
    assert isinstance(k, m.Cone) and (k.base_radius, k.cap_radius) == (1.0, 0.0)
    assert isinstance(d, m.Disc) and d.hole_radius == 0.0
    S = pack(sc).arrays
    assert list(S[L.S_PRIM_KIND]) == [L.CYLINDER, L.CONE, L.DISC]
    # capped shapes are closed solids, the disc is two-sided
    assert list(S[L.S_PRIM_FLAGS] & L.FLAG_CLOSED) == [L.FLAG_CLOSED, L.FLAG_CLOSED, 0]
    assert list(S[L.S_BOUNDED]) == [0, 1, 2]


@pytest.mark.parametrize(("d", "match"), [
    ({**CYL, "radius": 0}, r"s\.toml: objects\[0\]\.radius: must be > 0"),
    ({**CYL, "cap": [0, 0, 0]}, r"objects\[0\]\.cap: must differ from base"),
    ({**CONE, "cap": [0, 0, 0]}, r"objects\[0\]\.cap: must differ from base"),
    ({**CONE, "base_radius": 0.0}, r"objects\[0\]\.cap_radius: base_radius and cap_radius"),
    ({**CONE, "cap_radius": -1.0}, r"objects\[0\]\.cap_radius: must be >= 0"),
    ({**DISC, "radius": 0.0}, r"objects\[0\]\.radius: must be > 0"),
    ({**DISC, "hole_radius": 1.0}, r"objects\[0\]\.hole_radius: must be < radius"),
    ({**DISC, "normal": [0, 0, 0]}, r"objects\[0\]\.normal: must not be the zero"),
    ({**CYL, "open": 1}, r"objects\[0\]\.open: expected true or false"),
    ({**CYL, "height": 1}, r"objects\[0\]\.height: unknown key"),
    ({**CYL, "transform": {"scale": [2, 1, 1]}}, r"transform\.scale: a cylinder takes a unif"),
    ({**CONE, "transform": {"scale": [1, 1, 3]}}, r"transform\.scale: a cone takes"),
    ({**DISC, "transform": {"scale": [1, 2, 1]}}, r"transform\.scale: a disc takes"),
])
def test_bad_input(d, match):
    with pytest.raises(SceneError, match=match):
        one(d)


def test_bad_input_is_one_line():
    with pytest.raises(SceneError) as e:
        one({**CYL, "radius": -1})
    assert "\n" not in str(e.value)


def test_uniform_scale_and_rotation_move_the_parameters():
    sc = one({**CYL, "transform": {"scale": 2.0, "rotate": [0, 0, 90],
                                   "translate": [1, 0, 0]}})
    row = pack(sc).arrays[L.S_CYL][0]
    # the axis (0, 1, 0) turns to (-1, 0, 0); height and radius double
    np.testing.assert_allclose(row[L.CYL_BASE:L.CYL_BASE + 3], [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(row[L.CYL_AXIS:L.CYL_AXIS + 3], [-1, 0, 0], atol=1e-12)
    assert row[L.CYL_HEIGHT] == pytest.approx(4.0)
    assert row[L.CYL_RADIUS] == pytest.approx(1.0)
    ref = row[L.CYL_REF:L.CYL_REF + 3]
    assert abs(ref @ row[L.CYL_AXIS:L.CYL_AXIS + 3]) < 1e-12
    assert np.linalg.norm(ref) == pytest.approx(1.0)


def test_a_stretch_along_the_axis_keeps_it_a_cylinder():
    sc = one({**CONE, "transform": {"scale": [3, 0.5, 3], "rotate": [90, 0, 0]}})
    row = pack(sc).arrays[L.S_CONE][0]
    assert row[L.CONE_HEIGHT] == pytest.approx(1.0)
    assert row[L.CONE_R0] == pytest.approx(3.0)
    np.testing.assert_allclose(row[L.CONE_AXIS:L.CONE_AXIS + 3], [0, 0, 1], atol=1e-12)


def test_disc_transform_scales_both_radii_and_turns_the_normal():
    sc = one({**DISC, "hole_radius": 0.25, "transform": {"scale": [2, 2, 5],
                                                          "rotate": [0, 90, 0]}})
    row = pack(sc).arrays[L.S_DISC][0]
    assert (row[L.DISC_RADIUS], row[L.DISC_HOLE]) == (pytest.approx(2.0), pytest.approx(0.5))
    np.testing.assert_allclose(row[L.DISC_NORMAL:L.DISC_NORMAL + 3], [1, 0, 0], atol=1e-12)


def test_pack_refuses_what_load_would():
    """Scenes built from the dataclasses (as the POV-Ray reader may) get the same checks."""
    for o in (m.Cylinder("cylinder", radius=0.0),
              m.Cone("cone", base_radius=0.0, cap_radius=0.0),
              m.Disc("disc", hole_radius=2.0),
              m.Cylinder("cylinder", transform=m.Transform(scale=(1.0, 1.0, 2.0)))):
        with pytest.raises(SceneError, match=r"objects\[0\]"):
            pack(m.Scene(materials={"default": m.Material()}, objects=[o]))


def test_reflections_keep_the_shape():
    """A negative scale (a mirror image) is still circular."""
    sc = one({**CYL, "transform": {"scale": [-1, 1, 1]}})
    assert pack(sc).arrays[L.S_CYL][0, L.CYL_RADIUS] == pytest.approx(0.5)
    assert math.isfinite(pack(sc).bounds.sum())
