"""The interpreter's values besides floats, vectors (tuples) and strings: what POV-Ray's
blocks build. Geometry stays in POV-Ray's own left-handed space here; ``toscene.py`` maps
it to scanray's. Every transform is a 4x4 ``world_from_local`` matrix, composed eagerly."""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

import numpy as np

Color5 = tuple[float, float, float, float, float]  # r, g, b, filter, transmit


IDENTITY = np.eye(4)
IDENTITY.flags.writeable = False


def identity() -> np.ndarray:
    """The identity, shared: matrices are replaced by products, never written in place."""
    return IDENTITY


@dataclass
class Pigment:
    color: Color5 = (0.0, 0.0, 0.0, 0.0, 0.0)
    pattern: str = "solid"  # solid | checker | gradient
    color2: Color5 = (1.0, 1.0, 1.0, 0.0, 0.0)
    matrix: np.ndarray = field(default_factory=identity)  # world_from_pattern
    gradient: tuple = (0.0, 1.0, 0.0)  # the gradient pattern's axis, as written
    color_map: list | None = None  # [(value, Color5)]; None: the pattern's default map
    where: str = ""  # file:line of the pattern keyword
    unsupported: list = field(default_factory=list)  # (feature, where) met while parsing


@dataclass
class Finish:
    ambient: tuple = (0.1, 0.1, 0.1)
    diffuse: float = 0.6
    brilliance: float = 1.0
    phong: float = 0.0
    phong_size: float = 40.0
    specular: float = 0.0
    roughness: float = 0.05
    reflection: tuple = (0.0, 0.0, 0.0)
    metallic: float = 0.0
    conserve_energy: bool = False
    emission: tuple = (0.0, 0.0, 0.0)
    unsupported: list = field(default_factory=list)


@dataclass
class Interior:
    ior: float = 1.0
    fade_distance: float = 0.0
    fade_power: float = 0.0
    unsupported: list = field(default_factory=list)


@dataclass
class Texture:
    pigment: Pigment
    finish: Finish
    unsupported: list = field(default_factory=list)

    def transformed(self, m: np.ndarray) -> Texture:
        t = copy.copy(self)
        t.pigment = copy.copy(self.pigment)
        t.pigment.matrix = m @ self.pigment.matrix
        return t


@dataclass
class Transform:
    matrix: np.ndarray = field(default_factory=identity)


@dataclass
class PovObject:
    kind: str  # sphere, box, plane, polygon, mesh, union, cylinder, cone, disc, unsupported
    where: str  # file:line of the keyword
    params: dict = field(default_factory=dict)
    children: list = field(default_factory=list)
    matrix: np.ndarray = field(default_factory=identity)  # world_from_object
    texture: Texture | None = None
    interior: Interior | None = None
    no_shadow: bool = False
    unsupported: list = field(default_factory=list)

    def transform(self, m: np.ndarray) -> None:
        """Apply ``m`` after every transform so far, to the object and its textures."""
        self.matrix = m @ self.matrix
        if self.texture is not None:
            self.texture = self.texture.transformed(m)
        for c in self.children:
            c.transform(m)

    def copy(self) -> PovObject:
        o = object.__new__(PovObject)
        o.__dict__.update(self.__dict__)
        o.params = dict(self.params)
        o.children = [c.copy() for c in self.children]
        o.unsupported = list(self.unsupported)
        return o


@dataclass
class Camera:
    where: str = ""
    kind: str = "perspective"  # perspective | orthographic (others: read as perspective)
    location: tuple = (0.0, 0.0, 0.0)
    direction: tuple = (0.0, 0.0, 1.0)
    up: tuple = (0.0, 1.0, 0.0)
    right: tuple = (1.33, 0.0, 0.0)
    sky: tuple = (0.0, 1.0, 0.0)
    look_at: tuple | None = None
    angle: float | None = None
    given: tuple = ()  # the vectors the scene set ("up", "right"): orthographic sizing
    matrix: np.ndarray = field(default_factory=identity)
    unsupported: list = field(default_factory=list)


@dataclass
class Light:
    where: str
    location: tuple = (0.0, 0.0, 0.0)
    color: Color5 = (1.0, 1.0, 1.0, 0.0, 0.0)
    parallel: bool = False
    point_at: tuple = (0.0, 0.0, 1.0)
    shadowless: bool = False
    fade_distance: float = 0.0
    fade_power: float = 0.0
    spotlight: bool = False
    radius: float = 30.0  # spotlight half-angles, degrees (POV-Ray's defaults)
    falloff: float = 45.0
    tightness: float = 0.0
    area: tuple | None = None  # (axis1, axis2, n1, n2) of an area_light
    jitter: bool = False
    area_illumination: bool = False
    matrix: np.ndarray = field(default_factory=identity)
    unsupported: list = field(default_factory=list)


@dataclass
class Sky:
    """``sky_sphere``: its pigments, bottom first (each solid or a gradient with a colour
    map), and its own transforms, applied to the ray direction before the pigments'."""
    pigments: list = field(default_factory=list)  # [Pigment]
    matrix: np.ndarray = field(default_factory=identity)  # world_from_sky
    unsupported: list = field(default_factory=list)


@dataclass
class PovArray:
    dims: tuple
    items: list

    def flat_index(self, idx: list[int], where: str) -> int:
        from scanray.errors import SceneError

        if len(idx) != len(self.dims):
            raise SceneError(f"array has {len(self.dims)} dimensions, got {len(idx)} "
                             f"indices", where)
        k = 0
        for i, n in zip(idx, self.dims, strict=True):
            if not 0 <= i < n:
                raise SceneError(f"array index {i} out of range 0..{n - 1}", where)
            k = k * n + i
        return k


@dataclass
class Macro:
    name: str
    params: list
    tokens: list
    start: int  # index of the body's first token
    file: str
    where: str


@dataclass
class Function:
    """A user-defined float function, ``function(a, b) { expression }``: called by
    evaluating the body with the parameters bound (x, y, z when no list is given)."""
    params: list
    tokens: list
    start: int  # index of the body's first token, after '{'
    file: str
    where: str


def clone(v):
    """A copy that later modifiers may change without touching the original: fields are
    immutable (floats, tuples, matrices replaced, never written in place) but for the
    lists of notes, which are copied (a texture's pigment and finish are cloned too)."""
    c = object.__new__(type(v))
    c.__dict__.update(v.__dict__)
    if hasattr(c, "unsupported"):
        c.unsupported = list(c.unsupported)
    if isinstance(c, Sky):
        c.pigments = list(c.pigments)
    if isinstance(c, Texture):
        c.pigment = clone(c.pigment)
        c.finish = clone(c.finish)
    return c
