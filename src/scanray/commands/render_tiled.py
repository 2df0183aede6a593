"""``scanray render``'s options beyond one machine: resumable checkpoints, a Dask cluster,
animations (frames, GIF, video). The logic lives in scanray.tiles.tiled, scanray.tiles.distributed,
scanray.animation.frames and scanray.animation.video; this module only reads the flags."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

from scanray.errors import SceneError
from scanray.tiles.tiled import Interrupted

__all__ = ["Interrupted", "add_arguments", "animating", "render_still", "render_frames"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("cluster and checkpoints")
    g.add_argument("--checkpoint", metavar="DIR",
                   help="keep finished tiles in DIR; rerunning the same command after a crash "
                        "or Ctrl-C traces only the missing ones")
    g.add_argument("--scheduler", metavar="ADDR",
                   help="trace tiles (or frames) as tasks on a Dask cluster: tcp://HOST:PORT of "
                        "a running scheduler, or local:N for N worker processes here")
    g.add_argument("--tiles-per-task", dest="tiles_per_task", type=int, metavar="N",
                   help="tiles in one cluster task (default: about 16 tasks a worker thread)")
    g = p.add_argument_group("animation")
    g.add_argument("--frames", metavar="A-B",
                   help="render frames A..B of the scene's [animation] (also A, A-B:STEP, "
                        "comma lists); OUT names them with a run of #, e.g. out/f_####.png")
    g.add_argument("--video", metavar="OUT.mp4",
                   help="assemble the frames into a video (needs imageio-ffmpeg)")
    g.add_argument("--gif", metavar="OUT.gif", help="assemble the frames into a GIF")


def animating(args: argparse.Namespace) -> bool:
    return bool(args.frames or args.video or args.gif)


def render_still(args: argparse.Namespace, scene, opts: dict):
    """One image: through the tiled path when a checkpoint or a cluster is asked for."""
    if args.tiles_per_task is not None and args.tiles_per_task < 1:
        raise SceneError("must be >= 1", "--tiles-per-task")
    if not (args.checkpoint or args.scheduler):
        import scanray

        return scanray.render(scene, quiet=args.quiet, **opts)
    from scanray.tiles.tiled import render_tiled

    return render_tiled(scene, {**opts, "quiet": args.quiet}, checkpoint=args.checkpoint,
                        scheduler=args.scheduler, tiles_per_task=args.tiles_per_task)


def render_frames(args: argparse.Namespace, scene, opts: dict, out: Path,
                  save: Callable[[Path, object], list]) -> tuple[str, dict, list[Path]]:
    """The frames of ``--frames`` (all when only --video/--gif is given), each saved with
    ``save(path, result)``; then the GIF / video. Returns (pattern, stats, extra files)."""
    from scanray.animation.frames import check_frames_output, render_animation
    from scanray.animation.spec import frame_pattern, parse, parse_frames
    from scanray.animation.video import FrameSink, check_output

    anim = parse(scene)
    frames = parse_frames(args.frames, anim.frames)
    pattern = frame_pattern(out)
    check_frames_output(pattern)
    targets = [(check_output(p, flag), flag) for p, flag in ((args.video, "--video"),
                                                             (args.gif, "--gif")) if p]
    sinks = [FrameSink(p, anim.fps, frames) for p, _ in targets]
    extra: list[Path] = []

    def save_frame(path: Path, result) -> None:
        extra.extend(save(path, result))

    s = render_animation(scene, {**opts, "quiet": args.quiet}, anim, frames, pattern,
                         save_frame, checkpoint=args.checkpoint, scheduler=args.scheduler,
                         sinks=sinks)
    extra.extend(sink.close() for sink in sinks)
    return pattern, s, extra
