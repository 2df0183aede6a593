"""Animations: a scene's ``[animation]`` table, validated, and the scene at any frame.

Frames are numbered 1..frames. Two ways to move the camera, and keys for objects::

    [animation]
    frames = 120                    # frames in the animation (default: the last key's frame)
    fps = 24                        # playback rate of --video / --gif
    orbit = { center = [0, 1, 0], radius = 6, height = 1.5 }   # a turntable, or:

    [[animation.camera]]            # camera keys, linear in between, held outside
    frame = 1
    position = [0, 1.2, -6]         # any of position, look_at, up, fov
    [[animation.camera]]
    frame = 120
    position = [4, 2, -4]

    [[animation.objects]]           # object keys: the transform of every object so named
    name = "ball"
    frame = 60
    translate = [0, 2, 0]           # any of translate, rotate (degrees), scale (> 0)

The orbit puts the camera at ``center + (radius sin a, height, -radius cos a)`` looking at
``center``, with ``a = start + degrees * (frame - 1) / frames`` so that a full turn loops
without repeating its first frame. Left out, ``center`` is the camera's ``look_at`` and
``radius``, ``height`` and ``start`` are those of the scene's camera, so frame 1 is the
scene's own view. Keys interpolate each property separately (piecewise linear in the frame
number, Euler angles component-wise), between the keys that give it; a property no key gives
keeps the scene's value.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from scanray.errors import SceneError
from scanray.scene import model as m
from scanray.scene.load import _Ctx, _num, _table, _vec

MAX_FRAMES = 1_000_000
ANIMATION_KEYS = {"frames", "fps", "orbit", "camera", "objects"}
ORBIT_KEYS = {"center", "radius", "height", "start", "degrees"}
CAMERA_KEY_KEYS = {"frame", "position", "look_at", "up", "fov"}
OBJECT_KEY_KEYS = {"name", "frame", "translate", "rotate", "scale"}


@dataclass(frozen=True)
class Track:
    """A keyed property: ``frames`` (k,) int64 ascending, ``values`` (k, d) float64."""

    frames: np.ndarray
    values: np.ndarray

    def at(self, frame: float) -> tuple[float, ...]:
        """Linear interpolation at ``frame``, held constant before the first key and after
        the last."""
        return tuple(float(np.interp(frame, self.frames, self.values[:, i]))
                     for i in range(self.values.shape[1]))


@dataclass(frozen=True)
class Orbit:
    center: tuple[float, float, float]
    radius: float
    height: float
    start: float  # degrees at frame 1
    degrees: float  # sweep over `frames` frames


@dataclass(frozen=True)
class Animation:
    """A validated ``[animation]`` table."""

    frames: int
    fps: float
    orbit: Orbit | None = None
    camera: dict[str, Track] = field(default_factory=dict)  # position, look_at, up, fov
    objects: dict[str, dict[str, Track]] = field(default_factory=dict)  # name -> property
    source: str = "<scene>"

    @property
    def moves_objects(self) -> bool:
        """True when objects move: each frame is packed (and its accelerator built) anew;
        otherwise frames share the packed scene and only the camera changes."""
        return bool(self.objects)


# -- validation ----------------------------------------------------------------------------
def _frame_no(ctx, where, v, frames):
    hi = frames if frames is not None else MAX_FRAMES
    return _num(ctx, where, v, 1, hi, integer=True)


def _keys(ctx, where, v):
    if isinstance(v, dict):
        v = [v]
    if not isinstance(v, list) or not all(isinstance(x, dict) for x in v):
        raise ctx.fail(where, "expected a list of key tables ([[...]] in TOML)")
    return v


def _track(ctx, where_of, keys: list[tuple[int, int, tuple]]) -> Track:
    """keys: (frame, list position, value); one key per frame."""
    keys = sorted(keys)
    for (f0, _, _), (f1, i1, _) in zip(keys, keys[1:], strict=False):
        if f0 == f1:
            raise ctx.fail(f"{where_of(i1)}.frame", f"frame {f1} is keyed twice")
    return Track(np.array([k[0] for k in keys], np.int64),
                 np.array([k[2] for k in keys], np.float64).reshape(len(keys), -1))


def parse(scene: m.Scene) -> Animation:
    """Validate ``scene.animation`` (the raw table) into an :class:`Animation`; every problem
    is a ``SceneError`` naming the field, e.g. ``scene.toml: animation.orbit.radius: must be
    > 0, got -1``."""
    ctx = _Ctx(scene.source, None)
    d = scene.animation
    if d is None:
        raise ctx.fail("animation", "the scene has no [animation] table (frames need one)")
    _table(ctx, "animation", d, ANIMATION_KEYS)
    frames = _num(ctx, "animation.frames", d["frames"], 1, MAX_FRAMES, integer=True) \
        if "frames" in d else None
    fps = _num(ctx, "animation.fps", d.get("fps", 24.0), 0.0, 1000.0, lo_open=True)

    cam_keys = _keys(ctx, "animation.camera", d.get("camera", []))
    camera: dict[str, list] = {}
    last = 0
    for i, k in enumerate(cam_keys):
        w = f"animation.camera[{i}]"
        _table(ctx, w, k, CAMERA_KEY_KEYS)
        if "frame" not in k:
            raise ctx.fail(f"{w}.frame", "missing (the frame number of this key)")
        f = _frame_no(ctx, f"{w}.frame", k["frame"], frames)
        last = max(last, f)
        props = [p for p in ("position", "look_at", "up", "fov") if p in k]
        if not props:
            raise ctx.fail(w, "a camera key needs position, look_at, up or fov")
        for p in props:
            v = (_num(ctx, f"{w}.fov", k["fov"], 0.0, 179.0, lo_open=True),) if p == "fov" \
                else _vec(ctx, f"{w}.{p}", k[p], nonzero=(p == "up"))
            camera.setdefault(p, []).append((f, i, v))

    obj_keys = _keys(ctx, "animation.objects", d.get("objects", []))
    names = sorted({o.name for o in scene.objects if o.name})
    objects: dict[str, dict[str, list]] = {}
    for i, k in enumerate(obj_keys):
        w = f"animation.objects[{i}]"
        _table(ctx, w, k, OBJECT_KEY_KEYS)
        for need in ("name", "frame"):
            if need not in k:
                raise ctx.fail(f"{w}.{need}", "missing")
        name = k["name"]
        targets = _named(scene, name) if isinstance(name, str) else []
        if not targets:
            raise ctx.fail(f"{w}.name", f"no object named {name!r} (named objects: "
                           f"{', '.join(names) or 'none'})")
        f = _frame_no(ctx, f"{w}.frame", k["frame"], frames)
        last = max(last, f)
        props = [p for p in ("translate", "rotate", "scale") if p in k]
        if not props:
            raise ctx.fail(w, "an object key needs translate, rotate or scale")
        for p in props:
            v = k[p]
            if p == "scale" and isinstance(v, (int, float)) and not isinstance(v, bool):
                v = [v, v, v]
            v = _vec(ctx, f"{w}.{p}", v)
            if p == "scale":
                if min(v) <= 0:
                    raise ctx.fail(f"{w}.scale", f"must be > 0, got {list(v)}")
                if any(isinstance(o, m.Sphere) for o in targets) and len(set(v)) != 1:
                    raise ctx.fail(f"{w}.scale", "a sphere takes a uniform scale only")
            objects.setdefault(name, {}).setdefault(p, []).append((f, i, v))

    orbit = None
    if "orbit" in d:
        orbit = _orbit(ctx, d["orbit"], scene.camera)
        if frames is None:
            raise ctx.fail("animation.frames", "missing (an orbit spreads its sweep over the "
                           "frames)")
        for p in ("position", "look_at"):
            if p in camera:
                raise ctx.fail(f"animation.camera[{camera[p][0][1]}].{p}",
                               "the orbit sets the camera's position and look_at; give an "
                               "orbit or such camera keys, not both")
    if orbit is None and not camera and not objects:
        raise ctx.fail("animation", "nothing moves: give an orbit, camera keys or object keys")
    if frames is None:
        frames = last

    return Animation(
        frames=frames, fps=fps, orbit=orbit,
        camera={p: _track(ctx, lambda i: f"animation.camera[{i}]", ks)
                for p, ks in camera.items()},
        objects={n: {p: _track(ctx, lambda i: f"animation.objects[{i}]", ks)
                     for p, ks in props.items()} for n, props in objects.items()},
        source=scene.source)


def _orbit(ctx, d, cam: m.Camera) -> Orbit:
    _table(ctx, "animation.orbit", d, ORBIT_KEYS)
    center = _vec(ctx, "animation.orbit.center", d["center"]) if "center" in d \
        else tuple(cam.look_at)
    off = np.subtract(cam.position, center)
    if "radius" in d:
        radius = _num(ctx, "animation.orbit.radius", d["radius"], 0.0, lo_open=True)
    else:
        radius = float(math.hypot(off[0], off[2]))
        if radius <= 0:
            raise ctx.fail("animation.orbit.radius", "missing, and the camera is straight "
                           "above or below the centre: give a radius > 0")
    height = _num(ctx, "animation.orbit.height", d["height"]) if "height" in d \
        else float(off[1])
    default_start = math.degrees(math.atan2(off[0], -off[2])) if math.hypot(off[0], off[2]) \
        else 0.0
    start = _num(ctx, "animation.orbit.start", d["start"]) if "start" in d else default_start
    degrees = _num(ctx, "animation.orbit.degrees", d.get("degrees", 360.0))
    return Orbit(center=tuple(float(x) for x in center), radius=float(radius),
                 height=float(height), start=float(start), degrees=float(degrees))


def _named(scene: m.Scene, name: str) -> list[m.Object]:
    """Objects called ``name``, and the parts ``name[k]`` of a multi-part mesh file."""
    return [o for o in scene.objects if o.name is not None and
            (o.name == name or o.name.startswith(name + "["))]


# -- the scene at a frame ------------------------------------------------------------------
def camera_at(anim: Animation, cam: m.Camera, frame: int) -> m.Camera:
    """The camera of ``frame``: the orbit's or the keys' values over the scene's ``cam``."""
    c = replace(cam)
    if anim.orbit is not None:
        o = anim.orbit
        a = math.radians(o.start + o.degrees * (frame - 1) / anim.frames)
        c.position = (o.center[0] + o.radius * math.sin(a), o.center[1] + o.height,
                      o.center[2] - o.radius * math.cos(a))
        c.look_at = o.center
    for p, tr in anim.camera.items():
        v = tr.at(frame)
        setattr(c, p, v[0] if p == "fov" else v)
    return c


def transform_at(anim: Animation, name: str, base: m.Transform | None,
                 frame: int) -> m.Transform:
    """The transform of the objects ``name`` at ``frame``: keyed properties over ``base``."""
    t = replace(base) if base is not None else m.Transform()
    for p, tr in anim.objects[name].items():
        setattr(t, p, tr.at(frame))
    return t


def scene_at(scene: m.Scene, anim: Animation, frame: int) -> m.Scene:
    """A shallow copy of ``scene`` as it stands at ``frame`` (1-based)."""
    if not 1 <= frame <= anim.frames:
        raise SceneError(f"frame {frame} is outside 1..{anim.frames}", anim.source, "animation")
    from scanray.scene.load import check_camera

    cam = camera_at(anim, scene.camera, frame)
    try:
        check_camera(cam)
    except SceneError as e:
        raise SceneError(f"frame {frame}: the camera is degenerate: {e.detail}", anim.source,
                         "animation") from None
    objects = scene.objects
    if anim.objects:
        objects = []
        for o in scene.objects:
            for name in anim.objects:
                if o.name is not None and (o.name == name or o.name.startswith(name + "[")):
                    o = replace(o, transform=transform_at(anim, name, o.transform, frame))
                    break
            objects.append(o)
    return replace(scene, camera=cam, objects=objects)


def frame_job(base, anim: Animation, frame: int, options: dict):
    """The prepared job of ``frame`` from ``base`` (the prepared still of the same scene and
    ``options``, as given to :func:`scanray.job.prepare`). Camera-only animations share
    ``base``'s packed scene and accelerator; moving objects pack the frame's scene anew."""
    from scanray.camera import pack_camera
    from scanray.job import prepare

    sc = scene_at(base.scene, anim, frame)
    if anim.moves_objects:
        return prepare(sc, **options)
    return replace(base, scene=sc, cam=pack_camera(sc.camera))


# -- frame numbers and file names ----------------------------------------------------------
_RANGE = re.compile(r"^\s*(\d+)\s*(?:-\s*(\d+)\s*)?(?::\s*(\d+)\s*)?$")


def parse_frames(spec: str | None, n: int) -> list[int]:
    """``"1-120"``, ``"5"``, ``"1-120:2"`` (every 2nd) or a comma list of those, within
    1..n; None means every frame."""
    if spec is None:
        return list(range(1, n + 1))
    out: list[int] = []
    for part in str(spec).split(","):
        mt = _RANGE.match(part)
        if not mt:
            raise SceneError(f"expected A-B, A or A-B:STEP (comma separated), got {spec!r}",
                             "--frames")
        a = int(mt.group(1))
        b = int(mt.group(2)) if mt.group(2) else a
        step = int(mt.group(3)) if mt.group(3) else 1
        if not 1 <= a <= b <= n or step < 1:
            raise SceneError(f"{part.strip()!r} is not within the animation's frames 1..{n}",
                             "--frames")
        out.extend(range(a, b + 1, step))
    return sorted(set(out))


def frame_pattern(output: str | Path) -> str:
    """The output name with its run of ``#`` as a frame-number slot; a name without one gets
    ``_####`` before its suffix (``render.png`` -> ``render_####.png``)."""
    p = str(output)
    if "#" not in Path(p).name:
        path = Path(p)
        p = str(path.with_name(f"{path.stem}_####{path.suffix}"))
    if len(re.findall(r"#+", Path(p).name)) != 1:
        raise SceneError("use one run of # for the frame number, e.g. out/frame_####.png", p)
    return p


def frame_path(pattern: str, frame: int) -> Path:
    """``pattern``'s run of ``#`` replaced by ``frame``, zero-padded to the run's length."""
    name = Path(pattern).name
    mt = re.search(r"#+", name)
    name = name[:mt.start()] + f"{frame:0{mt.end() - mt.start()}d}" + name[mt.end():]
    return Path(pattern).with_name(name)
