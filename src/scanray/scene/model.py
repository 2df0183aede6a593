"""The scene as plain dataclasses: what a scene file says, after validation.

Conventions (docs/scene-format.md): right-handed world, y up; the camera's right vector is
forward x up; lengths in scene units; colours linear RGB; angles in degrees.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

Vec3 = tuple[float, float, float]


@dataclass
class Camera:
    position: Vec3 = (0.0, 1.2, -6.0)
    look_at: Vec3 = (0.0, 1.0, 0.0)
    up: Vec3 = (0.0, 1.0, 0.0)
    fov: float = 45.0  # vertical field of view, degrees
    width: int = 640
    height: int = 480
    projection: str = "perspective"  # perspective | orthographic
    view_height: float = 2.0  # orthographic: height of the view in scene units


@dataclass
class SkyLayer:
    """One layer of a direction-dependent sky (docs/scene-format.md, "render.sky"): at the
    unit direction d the value v = gradient . d + offset, wrapped to [0, 1) as POV-Ray's
    gradient pattern does, picks a colour from ``colors``."""

    gradient: Vec3 = (0.0, 0.0, 0.0)  # world space; its length is the frequency
    offset: float = 0.0
    #: (value, r, g, b, filter, transmit) rows, values ascending: linear between entries,
    #: the end colours beyond them
    colors: tuple = ((0.0, 0.0, 0.0, 0.0, 0.0, 0.0),)


@dataclass
class RenderSettings:
    max_depth: int = 5
    background: Vec3 = (0.35, 0.6, 1.0)
    #: layers over the background, bottom first; empty: the background everywhere
    sky: list[SkyLayer] = field(default_factory=list)
    ambient: Vec3 = (1.0, 1.0, 1.0)  # Ia
    spp: int = 1
    aa: str = "none"  # none | stratified | adaptive
    aa_threshold: float = 0.1  # adaptive: corner difference that subdivides a pixel
    weight_cutoff: float | None = None  # None: tolerances.WEIGHT_CUTOFF
    cull: bool = False  # back-face culling of primary rays on closed objects
    light_samples: int = 16  # shadow rays per emitter per shading point (area lights)
    indirect: str = "none"  # none | radiosity: the two-pass hybrid (radiosity/hybrid.py)


@dataclass
class Light:
    kind: str = "point"  # point | directional | spot (a point light aimed at point_at)
    position: Vec3 = (0.0, 10.0, 0.0)
    direction: Vec3 = (0.0, -1.0, 0.0)  # the way a directional light's light travels
    color: Vec3 = (1.0, 1.0, 1.0)  # Il
    falloff: str = "none"  # none | inverse_square
    shadows: bool = True  # False: no shadow rays (POV-Ray's shadowless)
    highlights: bool = True  # False: diffuse light only (POV-Ray's shadowless, too)
    fade_distance: float = 0.0  # > 0: POV-Ray's fade, 2 / (1 + (d / fade_distance)^power)
    fade_power: float = 0.0
    # spot: full light within spot_radius degrees of the axis toward point_at, none past
    # spot_falloff, a smooth step between, times cos^spot_tightness (POV-Ray's spotlight)
    point_at: Vec3 = (0.0, 0.0, 0.0)
    spot_radius: float = 30.0
    spot_falloff: float = 45.0
    spot_tightness: float = 0.0
    # an area light (point and spot): area_size[0] x area_size[1] lights on the
    # parallelogram of area_axis1, area_axis2 centred on the position, sharing the colour
    area_axis1: Vec3 = (0.0, 0.0, 0.0)
    area_axis2: Vec3 = (0.0, 0.0, 0.0)
    area_size: tuple[int, int] = (1, 1)
    area_jitter: bool = False  # each light moved at random within its cell
    area_illumination: bool = True  # False: shaded from the centre, only shadows soften


@dataclass
class Material:
    color: Vec3 = (1.0, 1.0, 1.0)
    color2: Vec3 = (0.0, 0.0, 0.0)
    pattern: str = "solid"  # solid | checker | texture
    scale: float = 1.0
    ka: float = 0.1
    kd: float = 0.9
    ks: float = 0.0
    shininess: float = 32.0
    kr: float = 0.0
    kt: float = 0.0
    ior: float = 1.0
    texture: str | None = None  # image file for pattern = "texture"
    wrap: str = "repeat"  # texture coordinates outside [0, 1]: repeat | clamp
    two_sided: bool = True
    # POV-Ray's finish and pigment (docs/scene-format.md); the defaults change nothing
    filter: float = 0.0  # light let through, tinted by the colour
    transmit: float = 0.0  # light let through untinted
    specular: float = 0.0  # Blinn highlight specular * (N.H)^(1/roughness)
    roughness: float = 0.05
    brilliance: float = 1.0  # diffuse (N.L)^brilliance
    metallic: float = 0.0  # highlights tinted by the colour
    fade_distance: float = 0.0  # interior attenuation of light travelling inside
    fade_power: float = 0.0
    casts_shadow: bool = True
    pattern_matrix: tuple | None = None  # 12 numbers: 3x4 pattern space from world
    emission: Vec3 = (0.0, 0.0, 0.0)  # emitted radiance, linear RGB: a light source of area


@dataclass
class RadiositySettings:
    """The ``[radiosity]`` table (docs/radiosity.md); None: chosen from the scene's size."""

    patch_size: float | None = None  # largest element edge, scene units
    hemicube: int = 128  # pixels on a side of the hemicube's top face
    threshold: float = 0.001  # stop when unshot / emitted energy falls below it
    max_shots: int = 100000
    elements_per_patch: int = 2  # a patch is split k x k into elements (Cohen et al. 1986)
    ambient: bool = True  # show the unshot energy as the ambient term (Cohen et al. 1988)


@dataclass
class Transform:
    scale: Vec3 = (1.0, 1.0, 1.0)
    rotate: Vec3 = (0.0, 0.0, 0.0)  # degrees about x, then y, then z
    translate: Vec3 = (0.0, 0.0, 0.0)

    def matrix(self) -> np.ndarray:
        """4x4 world_from_object: translate @ rz @ ry @ rx @ scale."""
        ax, ay, az = np.radians(self.rotate)
        cx, sx = np.cos(ax), np.sin(ax)
        cy, sy = np.cos(ay), np.sin(ay)
        cz, sz = np.cos(az), np.sin(az)
        rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
        ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
        rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
        m = np.eye(4)
        m[:3, :3] = rz @ ry @ rx @ np.diag(self.scale)
        m[:3, 3] = self.translate
        return m

    @property
    def is_identity(self) -> bool:
        return self.scale == (1.0, 1.0, 1.0) and self.rotate == (0.0, 0.0, 0.0) and \
            self.translate == (0.0, 0.0, 0.0)


@dataclass
class Object:
    kind: str
    material: str = "default"
    name: str | None = None
    transform: Transform | None = None


@dataclass
class Sphere(Object):
    center: Vec3 = (0.0, 0.0, 0.0)
    radius: float = 1.0


@dataclass
class Spheres(Object):
    """Many spheres as arrays (``kind = "spheres"``): one object, one primitive a sphere,
    packed without a Python step per sphere."""

    centers: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    radii: np.ndarray = field(default_factory=lambda: np.zeros(0))
    palette: list[str] = field(default_factory=list)  # material names material_index picks
    material_index: np.ndarray | None = None  # (n,) int64 into palette; None: all `material`
    #: each sphere an object of its own, as the sphere tables it was read from (a run of
    #: them, load_scene(..., compact=True)): in the packed scene each has its own object
    #: index and name (``sphere[i]``), so the picture, its ids and `explain` are those of
    #: the tables. Counts as len(radii) objects.
    separate: bool = False


@dataclass
class Plane(Object):
    point: Vec3 = (0.0, 0.0, 0.0)
    normal: Vec3 = (0.0, 1.0, 0.0)


@dataclass
class Polygon(Object):
    vertices: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))


@dataclass
class Box(Object):
    min: Vec3 = (-0.5, -0.5, -0.5)
    max: Vec3 = (0.5, 0.5, 0.5)


@dataclass
class Cylinder(Object):
    """A circular cylinder from ``base`` to ``cap``; closed by two discs unless ``open``."""

    base: Vec3 = (0.0, 0.0, 0.0)
    cap: Vec3 = (0.0, 1.0, 0.0)
    radius: float = 1.0
    open: bool = False


@dataclass
class Cone(Object):
    """A truncated cone, ``base_radius`` at ``base`` to ``cap_radius`` at ``cap`` (either may
    be 0, an apex); closed by its end discs unless ``open``."""

    base: Vec3 = (0.0, 0.0, 0.0)
    base_radius: float = 1.0
    cap: Vec3 = (0.0, 1.0, 0.0)
    cap_radius: float = 0.0
    open: bool = False


@dataclass
class Disc(Object):
    """A flat disc (an annulus when ``hole_radius`` > 0), two-sided like a polygon."""

    center: Vec3 = (0.0, 0.0, 0.0)
    normal: Vec3 = (0.0, 1.0, 0.0)
    radius: float = 1.0
    hole_radius: float = 0.0


@dataclass
class Mesh(Object):
    vertices: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    faces: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), dtype=np.int64))
    normals: np.ndarray | None = None  # (nv, 3) per-vertex shading normals
    uvs: np.ndarray | None = None  # (nv, 2) texture coordinates
    file: str | None = None
    smooth: bool = False
    closed: bool = False  # watertight: back-face culling is allowed


@dataclass
class Scene:
    camera: Camera = field(default_factory=Camera)
    render: RenderSettings = field(default_factory=RenderSettings)
    lights: list[Light] = field(default_factory=list)
    materials: dict[str, Material] = field(default_factory=dict)
    objects: list[Object] = field(default_factory=list)
    source: str = "<scene>"  # file name for messages
    animation: dict | None = None  # raw [animation] table, read by the animation module
    radiosity: RadiositySettings = field(default_factory=RadiositySettings)
