"""Frames per second of the rasteriser against Mesa's llvmpipe OpenGL, same scene, same run.

Scene: the Stanford bunny (examples/models/stanford-bunny.obj, 69,451 triangles) on a
floor square, one directional light, 1920x1080, Phong shading, one 2048^2 shadow map with
3x3 PCF (and the same without shadows). A frame is everything after the scene is loaded:
shadow pass, view pass, shading, and (for OpenGL) reading the image back, as our pipeline
produces it in memory. Tessellation (our once-per-scene work) and OpenGL's vertex-buffer
upload are outside the frame. Our frame is the colour image alone, as OpenGL's is
(``draw_frame(aovs=False)``); the row "+AOVs" also writes depth, normal, id and visibility
images (what ``scanray render`` returns).

Besides wall-clock frames per second, each row gives the CPU time (``time.process_time``,
all threads) of the frame and of its stages: on a shared, loaded machine that is the
figure that does not swing with the other jobs. ``--threads 1`` gives one-core stage costs.

    python benchmarks/raster.py [--frames 10] [--width 1920 --height 1080] [--map 2048]
                                [--threads N]

OpenGL runs through moderngl over EGL (EGL_PLATFORM=surfaceless, standalone context); it is
skipped with a message when moderngl or an EGL driver is missing (Debian: libegl1 libgl1
libegl-mesa0 libgl1-mesa-dri; PyPI: moderngl).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import models  # noqa: E402

#: shipped with the project (examples/models)
BUNNY = models.SHIPPED / "stanford-bunny.obj"


def bunny_scene(width: int, height: int):
    from scanray.scene import model as m
    from scanray.scene.meshfiles import load_mesh, scene_for_mesh_file

    sc = scene_for_mesh_file(BUNNY, auto_light=False)
    mesh = next(o for o in sc.objects if isinstance(o, m.Mesh)) if sc.objects else \
        load_mesh(BUNNY)
    lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    c, r = (lo + hi) / 2, float(np.linalg.norm(hi - lo))
    y = float(lo[1])
    floor = np.array([[c[0] - r, y, c[2] - r], [c[0] - r, y, c[2] + r],
                      [c[0] + r, y, c[2] + r], [c[0] + r, y, c[2] - r]])
    sc.materials["floor"] = m.Material(color=(0.7, 0.7, 0.7), kd=0.8)
    sc.objects = [mesh, m.Polygon("polygon", material="floor", vertices=floor, name="floor")]
    mesh.smooth = True  # interpolated vertex normals (Phong shading has something to do)
    # key light from above, over the camera's left shoulder
    f = np.subtract(sc.camera.look_at, sc.camera.position)
    f /= np.linalg.norm(f)
    side = np.cross(f, (0.0, 1.0, 0.0))
    d = f + 0.6 * side + np.array([0.0, -1.3, 0.0])
    sc.lights = [m.Light(kind="directional", direction=tuple(map(float, d / np.linalg.norm(d))))]
    sc.camera.width, sc.camera.height = width, height
    return sc


def time_ours(scene, frames: int, opts: dict, aovs: bool = False):
    """(wall seconds per frame, CPU seconds per frame, stats of the median-CPU frame, image)."""
    from scanray.raster.pipeline import draw_frame, prepare
    from scanray.scene.pack import pack

    prep = prepare(scene, pack(scene), opts)
    # one frame buffer for every frame, as a viewer (or GL's framebuffer) keeps one: a fresh
    # 24 MB image a frame spends ~15 ms faulting in new pages
    out = np.empty((scene.camera.height, scene.camera.width, 3), np.float32)
    img, _, st = draw_frame(prep, scene.camera, aovs, out)  # compile / load kernels
    times, cpu, sts = [], [], []
    for _ in range(frames):
        t0 = time.perf_counter()
        c0 = time.process_time()
        img, _, st = draw_frame(prep, scene.camera, aovs, out)
        cpu.append(time.process_time() - c0)
        times.append(time.perf_counter() - t0)
        sts.append(st)
    mid = sorted(range(frames), key=cpu.__getitem__)[frames // 2]
    return times, cpu, sts[mid], img


VS_DEPTH = """#version 330
uniform mat4 mvp; in vec3 pos; void main() { gl_Position = mvp * vec4(pos, 1.0); }"""
FS_DEPTH = """#version 330
void main() {}"""
VS = """#version 330
uniform mat4 mvp; uniform mat4 light_mvp; in vec3 pos; in vec3 nrm;
out vec3 wpos; out vec3 wn; out vec4 lpos;
void main() { wpos = pos; wn = nrm; lpos = light_mvp * vec4(pos, 1.0);
              gl_Position = mvp * vec4(pos, 1.0); }"""
FS = """#version 330
uniform vec3 eye; uniform vec3 ldir; uniform vec3 color; uniform float ka, kd, ks, shin;
uniform sampler2DShadow smap; uniform int shadows; uniform float texel;
in vec3 wpos; in vec3 wn; in vec4 lpos; out vec4 frag;
void main() {
  vec3 n = normalize(wn); vec3 v = normalize(eye - wpos);
  if (dot(n, v) < 0.0) n = -n;
  vec3 l = -ldir; float ndl = dot(n, l);
  float vis = 1.0;
  if (shadows == 1) {
    vec3 p = lpos.xyz / lpos.w * 0.5 + 0.5; float s = 0.0;
    for (int y = -1; y <= 1; y++) for (int x = -1; x <= 1; x++)
      s += texture(smap, vec3(p.xy + vec2(x, y) * texel, p.z - 0.002));
    vis = s / 9.0;
  }
  vec3 c = ka * color;
  if (ndl > 0.0) {
    vec3 r = 2.0 * ndl * n - l;
    c += vis * (kd * color * ndl + ks * pow(max(dot(r, v), 0.0), shin));
  }
  frag = vec4(c, 1.0);
}"""


def time_gl(scene, frames: int, map_size: int, shadows: bool):
    """Seconds per frame of the same scene in OpenGL, or a string saying why not."""
    os.environ.setdefault("EGL_PLATFORM", "surfaceless")
    try:
        import moderngl
    except ImportError:
        return "moderngl is not installed (pip install moderngl)"
    try:
        ctx = moderngl.create_standalone_context(backend="egl")
    except Exception as e:  # no EGL driver, no device
        return f"no EGL context: {type(e).__name__}: {e}"
    from scanray import camera as cm
    from scanray.raster.pipeline import prepare
    from scanray.raster.shadowmap import _directional_matrix, scene_extent
    from scanray.raster.transform import clip_from_world
    from scanray.scene.pack import pack

    packed = pack(scene)
    prep = prepare(scene, packed, {"shadows": shadows})
    soup = prep.soup
    cam = scene.camera
    W, H = cam.width, cam.height
    verts = np.concatenate([soup.P.reshape(-1, 3), soup.N.reshape(-1, 3)], 1).astype("f4")
    mvp = clip_from_world(cm.camera_from_world(cam), cm.clip_from_camera(cam, prep.near,
                                                                          prep.far))
    d = np.asarray(scene.lights[0].direction, dtype=float)
    centre, radius = scene_extent(packed.bounds, np.asarray(cam.position))
    lm = _directional_matrix(d, centre, radius)[0]
    prog = ctx.program(vertex_shader=VS, fragment_shader=FS)
    dprog = ctx.program(vertex_shader=VS_DEPTH, fragment_shader=FS_DEPTH)
    vbo = ctx.buffer(verts.tobytes())
    vao = ctx.vertex_array(prog, [(vbo, "3f 3f", "pos", "nrm")])
    dvao = ctx.vertex_array(dprog, [(vbo, "3f 12x", "pos")])
    depth_tex = ctx.depth_texture((map_size, map_size))
    depth_tex.compare_func = "<="
    depth_tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
    sfbo = ctx.framebuffer(depth_attachment=depth_tex)
    fbo = ctx.framebuffer(color_attachments=[ctx.renderbuffer((W, H), 4)],
                          depth_attachment=ctx.depth_renderbuffer((W, H)))
    prog["mvp"].write(mvp.T.astype("f4").tobytes())
    prog["light_mvp"].write(lm.T.astype("f4").tobytes())
    dprog["mvp"].write(lm.T.astype("f4").tobytes())
    prog["eye"].value = tuple(map(float, cam.position))
    prog["ldir"].value = tuple(map(float, d))
    mat = scene.materials["default"]
    prog["color"].value = tuple(map(float, mat.color))
    prog["ka"].value, prog["kd"].value = mat.ka, mat.kd
    prog["ks"].value, prog["shin"].value = mat.ks, mat.shininess
    prog["shadows"].value = 1 if shadows else 0
    prog["texel"].value = 1.0 / map_size
    prog["smap"].value = 0
    ctx.enable(moderngl.DEPTH_TEST)

    def frame():
        if shadows:
            sfbo.use()
            sfbo.clear(depth=1.0)
            dvao.render()
        fbo.use()
        fbo.clear(0.35, 0.6, 1.0, 1.0)
        depth_tex.use(0)
        vao.render()
        return np.frombuffer(fbo.read(components=3, dtype="f4"), "f4")

    frame()
    times = []
    for _ in range(frames):
        t0 = time.perf_counter()
        frame()
        times.append(time.perf_counter() - t0)
    renderer = ctx.info.get("GL_RENDERER", "?")
    ctx.release()
    return times, renderer


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--width", type=int, default=1920)
    ap.add_argument("--height", type=int, default=1080)
    ap.add_argument("--map", type=int, default=2048)
    ap.add_argument("--threads", type=int, default=None, help="Numba threads (default all)")
    ap.add_argument("--png", default=None, help="write our shadowed frame here")
    a = ap.parse_args(argv)
    if not BUNNY.exists():
        print(f"skipped: {BUNNY} not found")
        return 0
    import numba

    if a.threads:
        numba.set_num_threads(a.threads)
    sc = bunny_scene(a.width, a.height)
    print(f"bunny {a.width}x{a.height}, {numba.get_num_threads()} threads, "
          f"shadow map {a.map}^2, {a.frames} frames (median), load average "
          f"{os.getloadavg()[0]:.1f}")
    print(f"{'renderer':<28}{'shadows':>8}{'ms/frame':>10}{'fps':>8}{'best ms':>9}"
          f"{'cpu ms':>8}")
    rows, best = {}, {}
    for shadows in (False, True):
        opts = {"shadows": shadows, "shadow_map_size": a.map}
        for aovs in (False, True):
            times, cpu, st, img = time_ours(sc, a.frames, opts, aovs)
            ms = statistics.median(times) * 1e3
            name = "scanray raster" + (" +AOVs" if aovs else "")
            if not aovs:
                rows[("ours", shadows)] = ms
                best[("ours", shadows)] = min(times) * 1e3
            print(f"{name:<28}{str(shadows):>8}{ms:>10.1f}{1e3 / ms:>8.1f}"
                  f"{min(times) * 1e3:>9.1f}{statistics.median(cpu) * 1e3:>8.1f}")
            if aovs:
                continue
            cpu_st = {k[4:]: round(v * 1e3, 1) for k, v in st.items() if k.startswith("cpu_")}
            stages = {k[2:]: round(v * 1e3, 1) for k, v in st.items() if k.startswith("t_")}
            print(f"    cpu ms: {cpu_st}")
            print(f"    wall ms: {stages}")
            print(f"    triangles drawn {st['triangles_drawn']}, culled "
                  f"{st['triangles_culled']}, fragments {st['fragments']}, shadow map bytes "
                  f"{st['shadow_map_bytes']}")
        if shadows and a.png:
            from PIL import Image

            from scanray.image.tonemap import to_8bit

            Image.fromarray(to_8bit(img)).save(a.png)
        r = time_gl(sc, a.frames, a.map, shadows)
        if isinstance(r, str):
            print(f"    OpenGL skipped: {r}")
            continue
        gt, renderer = r
        ms = statistics.median(gt) * 1e3
        rows[("gl", shadows)] = ms
        best[("gl", shadows)] = min(gt) * 1e3
        print(f"{'OpenGL ' + renderer[:20]:<28}{str(shadows):>8}{ms:>10.1f}{1e3 / ms:>8.1f}"
              f"{min(gt) * 1e3:>9.1f}")
    for shadows in (False, True):
        if ("gl", shadows) in rows:
            print(f"speed vs OpenGL (shadows={shadows}): "
                  f"{rows[('gl', shadows)] / rows[('ours', shadows)]:.2f}x median, "
                  f"{best[('gl', shadows)] / best[('ours', shadows)]:.2f}x best frame")
    return 0


if __name__ == "__main__":
    sys.exit(main())
