"""``scanray render [SCENE] -o OUT``: the picture, a summary line, optional stats JSON."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from scanray.accel import BRUTE_FORCE_MAX
from scanray.accel import CHOICES as ACCEL_NAMES
from scanray.errors import SceneError


def add_common_scene_arguments(p: argparse.ArgumentParser) -> None:
    """SCENE and the options that override it, shared by render, compare and explain."""
    p.add_argument("scene", nargs="?", default=None,
                   help="scene file (.toml/.json/.pov) or mesh file (.obj/.ply/.stl/.gltf/"
                        ".glb); the built-in Whitted scene when left out")
    c = p.add_argument_group("camera and sampling")
    c.add_argument("--width", type=int, help="image width in pixels (overrides the scene)")
    c.add_argument("--height", type=int, help="image height in pixels")
    c.add_argument("--max-depth", dest="max_depth", type=int, help="ray-tree depth limit")
    c.add_argument("--spp", type=int, help="camera samples per pixel (stratified)")
    c.add_argument("--aa", choices=("none", "stratified", "adaptive"),
                   help="anti-aliasing: stratified supersampling or Whitted's adaptive")
    c.add_argument("--aa-threshold", dest="aa_threshold", type=float,
                   help="adaptive: corner colour difference that subdivides (default 0.1)")
    c.add_argument("--aa-levels", dest="aa_levels", type=int,
                   help="adaptive: most subdivision levels per pixel (default 2)")
    c.add_argument("--no-jitter", dest="jitter", action="store_false", default=None,
                   help="stratified samples at stratum centres (regular grid)")
    c.add_argument("--seed", type=int, help="jitter seed")
    c.add_argument("--light-samples", dest="light_samples", type=int, metavar="N",
                   help="ray tracer: shadow rays per emitter per shading point (default 16)")
    c.add_argument("--indirect", choices=("none", "radiosity"),
                   help="ray tracer: 'radiosity' takes the diffuse light from a radiosity "
                        "solution, tracing mirrors, glass and highlights on top")
    r = p.add_argument_group("pipeline and threads")
    from scanray.options import RENDERERS

    r.add_argument("--renderer", choices=RENDERERS, help="pipeline (default raytrace)")
    r.add_argument("--threads", type=int, help="worker threads (default: all cores)")
    r.add_argument("--tile-size", dest="tile_size", type=int, help="tile side in pixels")
    g = p.add_argument_group("accelerators (ray tracer)")
    g.add_argument("--accel", choices=ACCEL_NAMES,
                   help="ray-tracing accelerator (default auto: none up to "
                   f"{BRUTE_FORCE_MAX} bounded primitives, bvh above)")
    g.add_argument("--leaf-size", dest="leaf_size", type=int, help="BVH: most primitives a leaf")
    g.add_argument("--bins", type=int, help="BVH: SAH bins per axis")
    g.add_argument("--grid-lambda", dest="grid_lambda", type=float,
                   help="grid: cells per primitive (density)")
    g.add_argument("--grid-resolution", dest="grid_resolution", type=int, nargs=3,
                   metavar=("NX", "NY", "NZ"), help="grid: explicit resolution")
    g.add_argument("--max-prims", dest="max_prims", type=int, help="octree: primitives per leaf")
    g.add_argument("--octree-depth", dest="octree_depth", type=int, help="octree: depth limit")
    m = p.add_argument_group("mesh files")
    m.add_argument("--floor", action="store_true", help="add a checkered floor under a mesh")
    m.add_argument("--auto-light", dest="auto_light", action="store_true", default=None,
                   help="add a key light (default: only when the file has no lights)")
    m.add_argument("--smooth", action="store_true",
                   help="interpolate vertex normals on every mesh")
    add_pov_arguments(p)
    from scanray.raster.options import add_arguments

    add_arguments(p)
    from scanray.radiosity.options import add_arguments as add_radiosity_arguments

    add_radiosity_arguments(p)


def add_pov_arguments(p: argparse.ArgumentParser) -> None:
    """--include-path and --strict: how a POV-Ray scene (.pov) is read (docs/povray.md)."""
    g = p.add_argument_group("POV-Ray scenes (.pov)")
    g.add_argument("--include-path", dest="include_path", action="append", default=[],
                   metavar="DIR", help="folder searched for #include files, after the "
                   "scene's folder and before POV-Ray's standard includes (repeatable)")
    g.add_argument("--strict", action="store_true",
                   help="stop (exit code 2) at the first POV-Ray feature scanray does not "
                        "support, instead of warning and rendering the rest")


OPTION_NAMES = ("width", "height", "max_depth", "spp", "aa", "aa_threshold", "aa_levels",
                "jitter", "seed", "light_samples", "indirect", "accel", "renderer", "threads",
                "tile_size", "leaf_size", "bins", "grid_lambda", "grid_resolution", "max_prims",
                "octree_depth")


def options_from_args(args: argparse.Namespace) -> dict:
    """The render options the command line gave (left-out flags are not passed)."""
    from scanray.raster.options import from_namespace

    opts = {k: getattr(args, k) for k in OPTION_NAMES if getattr(args, k, None) is not None}
    if opts.get("grid_resolution") is not None:
        opts["grid_resolution"] = tuple(opts["grid_resolution"])
    opts.update(from_namespace(args))
    from scanray.radiosity.options import from_namespace as radiosity_from_namespace

    opts.update(radiosity_from_namespace(args))
    return opts


def scene_from_args(args: argparse.Namespace, compact: bool = False):
    """Load SCENE (or the default), honouring --floor / --auto-light / --smooth;
    ``compact``: for a command that only renders it (load_scene's)."""
    from scanray.scene.load import MESH_SUFFIXES, load_scene
    from scanray.scene.model import Mesh

    path = args.scene
    if path is not None and Path(path).suffix.lower() in MESH_SUFFIXES:
        from scanray.scene.meshfiles import scene_for_mesh_file

        scene = scene_for_mesh_file(Path(path), floor=args.floor, auto_light=args.auto_light)
    elif path is not None and Path(path).suffix.lower() == ".pov":
        from scanray.scene.pov import load_pov

        if args.floor:
            raise SceneError("--floor applies to mesh files only", path)
        scene = load_pov(path, include_path=getattr(args, "include_path", []),
                         strict=getattr(args, "strict", False),
                         width=getattr(args, "width", None), height=getattr(args, "height", None))
    else:
        if args.floor:
            raise SceneError("--floor applies to mesh files only", path or "<default scene>")
        scene = load_scene(path, compact=compact)
    if args.smooth:
        for o in scene.objects:
            if isinstance(o, Mesh):
                o.smooth = True
    return scene


def add_parser(sub) -> None:
    p = sub.add_parser("render", help="render a scene to an image")
    add_common_scene_arguments(p)
    o = p.add_argument_group("output")
    o.add_argument("-o", "--output", default="render.png",
                   help="output image: .png (sRGB), .pfm / .exr (linear) (default render.png)")
    o.add_argument("--bits", type=int, choices=(8, 16), default=8, help="PNG bits per channel")
    o.add_argument("--exposure", type=float, default=0.0, metavar="EV",
                   help="PNG: scale by 2^EV before the tone map (stops, default 0)")
    o.add_argument("--tonemap", choices=("clamp", "reinhard"), default="clamp",
                   help="PNG: radiances past 1 clipped, or rolled off by Reinhard's operator "
                        "on the luminance (default clamp); PFM/EXR stay linear")
    o.add_argument("--aov", default="", help="extra outputs beside the image, comma separated: "
                   "depth,normal,albedo,id,cost (layers of OUT when it is .exr, "
                   "else OUT.<name>.pfm)")
    o.add_argument("--heatmap", default="", metavar="tests,nodes,depth",
                   help="false-colour cost maps with a colour bar, written as "
                        "OUT.heatmap-<kind>.png (--aov cost writes all three)")
    o.add_argument("--stats", metavar="FILE.json", help="write the counters as JSON")
    o.add_argument("--quiet", action="store_true", help="print nothing but errors")
    from scanray.commands.render_tiled import add_arguments as add_tiled_arguments

    add_tiled_arguments(p)
    p.set_defaults(run=run, starts_later=True)  # calls cli.started itself


#: a kernel load slower than this was a compile: say so in the summary line
FIRST_RUN_NOTE_SECONDS = 2.0


def summary_line(out: str, s: dict) -> str:
    first = ""
    if s.get("kernel_seconds", 0.0) > FIRST_RUN_NOTE_SECONDS:
        two = " on two processes" if "compile_helper" in s else ""
        first = (f"; first run: compiled the kernels in {s['kernel_seconds']:.0f} s{two} (later "
                 f"runs load them from the cache)")
    if s.get("renderer") == "radiosity":
        return (f"{out}: {s['width']}x{s['height']} radiosity, {s['seconds']:.3f} s, "
                f"{s['shots']:,} shots, {s['patches']:,} patches, {s['elements']:,} elements, "
                f"unshot {s['unshot_energy']:.2e}")
    if s.get("renderer") == "raster":
        return (f"{out}: {s['width']}x{s['height']} raster, {s['seconds']:.3f} s, "
                f"{s.get('triangles_drawn', 0):,} triangles drawn{first}")
    return (f"{out}: {s['width']}x{s['height']}, {s['seconds']:.3f} s, {s['rays_total']:,} rays "
            f"(primary {s['rays_primary']:,}, shadow {s['rays_shadow']:,}, reflected "
            f"{s['rays_reflected']:,}, refracted {s['rays_refracted']:,}), "
            f"{s['intersection_tests']:,} intersection tests, {s['mrays_per_s']:.2f} Mrays/s "
            f"[{s['accel']}]{first}")


def write_aovs(out: Path, aovs: dict, image) -> list[Path]:
    """AOVs as layers of the EXR beside the beauty image when OUT is .exr, else one PFM
    each (OUT.<name>.pfm)."""
    from scanray.image.io import atomic_write_bytes, pfm_bytes

    if out.suffix.lower() == ".exr":
        from scanray.image.exr import write_exr

        write_exr(out, {"rgb": image, **aovs})
        return [out]
    written = []
    for name, a in aovs.items():
        p = out.with_name(f"{out.stem}.{name}.pfm")
        atomic_write_bytes(p, pfm_bytes(a))
        written.append(p)
    return written


def save_outputs(args: argparse.Namespace, heat, out: Path, result) -> list[Path]:
    """The image, its AOVs and heat maps; returns the extra files written."""
    from scanray.inspect.heatmap import user_aovs, write_heatmaps

    result.save(out, bits=args.bits, exposure=args.exposure, tonemap=args.tonemap)
    aovs = user_aovs(result.aovs, args.aov)
    extra = write_aovs(out, aovs, result.image) if aovs else []
    if heat and result.stats.get("renderer") != "raster":
        extra += write_heatmaps(out, result.aovs, heat)
    return extra


def run(args: argparse.Namespace) -> int:
    import math

    if not math.isfinite(args.exposure) or abs(args.exposure) > 64:
        raise SceneError(f"expected a finite number of stops in -64..64, got {args.exposure}",
                         "options", "exposure")
    # what a render runs (NumPy, Numba, the kernels' modules), imported while the collector
    # is held back (cli.entry); then the collector runs again, for the render and after
    from scanray.cli import done_with_outputs, import_numba, started, threads_start_unforked

    import_numba()
    import scanray.api  # noqa: F401
    import scanray.renderer  # noqa: F401

    started()
    if not args.scheduler:  # a cluster's local workers are processes of this one
        threads_start_unforked()
    opts = options_from_args(args)
    from scanray.commands import render_tiled as tiled
    from scanray.inspect.heatmap import requested

    heat, aov = requested(args.aov, getattr(args, "heatmap", ""))
    if aov:
        opts["aov"] = aov
    # the scene goes to the renderer only: sphere tables may stay columns (load_scene)
    scene = scene_from_args(args, compact=True)
    out = Path(args.output)
    from scanray.image.io import FORMATS

    if out.suffix.lower() not in FORMATS:
        raise SceneError(f"unknown image format {out.suffix!r} (expected one of "
                         f"{', '.join(FORMATS)})", str(out))
    try:
        if tiled.animating(args):
            name, stats, extra = tiled.render_frames(
                args, scene, opts, out, lambda p, r: save_outputs(args, heat, p, r))
        else:
            result = tiled.render_still(args, scene, opts)
            name, stats, extra = str(out), result.stats, save_outputs(args, heat, out, result)
    except tiled.Interrupted as e:
        print(f"scanray: {e.message}", file=sys.stderr)
        return 130
    if args.stats:
        from scanray.image.io import atomic_write_bytes

        atomic_write_bytes(args.stats, (json.dumps(stats, indent=2) + "\n").encode())
    if not args.quiet:
        frames = f"{stats['frames']} frames, " if "frames" in stats else ""
        print(frames + summary_line(name, stats), file=sys.stderr)
        if stats.get("tiles_resumed"):
            print(f"  resumed {stats['tiles_resumed']} tiles from {args.checkpoint}",
                  file=sys.stderr)
        for p in extra:
            print(f"  wrote {p}", file=sys.stderr)
    if not (tiled.animating(args) or args.scheduler):
        done_with_outputs()  # a still here: written, closed, fsynced (a cluster: its workers)
    return 0
