"""Rendering an animation's frames, locally or one frame a task on a Dask cluster, with
per-frame checkpoints and an optional GIF / video assembled as the frames come in.

With ``checkpoint=DIR`` each frame keeps its tiles in ``DIR/frame_NNNN`` (a
:class:`scanray.checkpoint.Checkpoint` under the frame's own fingerprint: the base render's
plus the frame's camera and object transforms), so a rerun traces only what is missing. An
edit to the animation leaves the frames it does not change valid; a frame it changes is
refused like a changed still, naming the frame's folder.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from scanray import stats
from scanray.animation.spec import Animation, camera_at, frame_job, frame_path, transform_at
from scanray.errors import SceneError
from scanray.tiles.tiled import Interrupted, check_tiled, render_job


def frame_fingerprint(base_fp: dict, anim: Animation, scene, frame: int) -> dict:
    """What decides frame ``frame``'s pixels: the base render, the frame's camera and its
    objects' transforms."""
    from scanray.camera import pack_camera

    cam = camera_at(anim, scene.camera, frame)
    objs = {}
    for name in sorted(anim.objects):
        base = next((o.transform for o in scene.objects if o.name == name or
                     (o.name or "").startswith(name + "[")), None)
        t = transform_at(anim, name, base, frame)
        objs[name] = [list(t.scale), list(t.rotate), list(t.translate)]
    return {**base_fp, "frame": frame, "camera": pack_camera(cam).tolist(), "objects": objs}


def render_animation(scene, options: dict, anim: Animation, frames: list[int], pattern: str,
                     save: Callable[[Path, Any], None], *, checkpoint: str | Path | None = None,
                     scheduler: str | None = None, sinks: list | None = None,
                     timeout: float | None = None) -> dict[str, Any]:
    """Render ``frames`` of ``anim`` and hand each to ``save(path, result)`` (``path`` from
    ``pattern``, ``result`` a :class:`scanray.api.RenderResult`) and to every sink
    (:class:`scanray.video.FrameSink`) as 8-bit sRGB. Returns summed stats."""
    from scanray.api import summarize
    from scanray.image.tonemap import to_8bit
    from scanray.job import prepare
    from scanray.tiles.checkpoint import Checkpoint, job_fingerprint

    sinks = sinks or []
    quiet = bool(options.get("quiet", True))
    base = prepare(scene, **{**options, "progress": False})
    check_tiled(base, checkpoint=checkpoint, scheduler=scheduler)
    raster = base.options["renderer"] == "raster"
    base_fp = None if raster else job_fingerprint(base)
    root = Path(checkpoint) if checkpoint is not None else None
    if root is not None:
        root.mkdir(parents=True, exist_ok=True)
    digits = max(4, len(str(anim.frames)))
    counters: list[np.ndarray] = []
    done: set[int] = set()

    def frame_ckpt(f: int) -> Checkpoint | None:
        """Frame ``f``'s checkpoint (every frame has the base's tiles and AOV channels)."""
        if root is None:
            return None
        return Checkpoint.for_job(root / f"frame_{f:0{digits}d}", base,
                                  frame_fingerprint(base_fp, anim, base.scene, f))

    def finish(f: int, result) -> None:
        save(frame_path(pattern, f), result)
        rgb8 = to_8bit(result.image)
        for s in sinks:
            s.add(f, rgb8)
        if "rays_total" in result.stats:
            counters.append(stats_row(result.stats))
        done.add(f)

    t0 = time.perf_counter()
    bar = None
    try:
        if scheduler is None:
            if not quiet:
                from tqdm import tqdm

                bar = tqdm(total=len(frames), unit="frame", delay=0.5, leave=False,
                           dynamic_ncols=True)
            kept = None  # one Renderer for the frames when only the camera moves
            if raster and not anim.moves_objects:
                from scanray.renderer import Renderer

                kept = Renderer(base.scene, **options)
            for f in frames:
                if raster:
                    import scanray
                    from scanray.animation.spec import scene_at

                    sc = scene_at(base.scene, anim, f)
                    finish(f, kept.render(camera=sc.camera) if kept is not None
                           else scanray.render(sc, **options))
                else:
                    job = frame_job(base, anim, f, {**options, "progress": False})
                    ck = frame_ckpt(f)
                    fp = ck.fingerprint if ck is not None else None
                    finish(f, render_job(job, checkpoint=ck.folder if ck else None,
                                         fingerprint=fp))
                if bar is not None:
                    bar.update(1)
        else:
            from scanray.tiles.distributed import connect, render_frames

            todo = []
            for f in frames:  # frames finished earlier come from their checkpoints
                if root is not None:
                    ck = frame_ckpt(f)
                    img, aov = base.new_buffers()
                    cnt = stats.new(len(base.tiles))
                    ck.load_into(img, aov, cnt)
                    if ck.complete:
                        finish(f, _result(img, aov, cnt, base))
                        continue
                todo.append(f)

            def on_frame(f: int, img: np.ndarray, aov: np.ndarray | None, cnt: np.ndarray):
                aov_buf = aov if aov is not None else base.new_buffers()[1]
                if root is not None:
                    ck = frame_ckpt(f)
                    ck.save(np.arange(len(base.tiles)), img, aov_buf, cnt)
                finish(f, _result(img, aov_buf, cnt, base))

            if todo:
                with connect(scheduler, threads=base.options["threads"]) as cluster:
                    render_frames(cluster, base, anim, options, todo, on_frame=on_frame,
                                  progress=not quiet, timeout=timeout)
    except KeyboardInterrupt:
        for s in sinks:
            s.abort()
        if root is not None:
            raise Interrupted(root, len(done), len(frames), "frames") from None
        raise
    except BaseException:
        for s in sinks:
            s.abort()
        raise
    finally:
        if bar is not None:
            bar.close()
    secs = time.perf_counter() - t0
    if raster:
        s = {"renderer": "raster", "width": base.width, "height": base.height, "seconds": secs}
    else:
        s = summarize(np.array(counters).reshape(-1, stats.N_COUNTERS), secs, base)
    s["frames"] = len(frames)
    return s


def stats_row(s: dict) -> np.ndarray:
    """A frame's summed counters back as one (N_COUNTERS,) row (by the names in stats)."""
    row = np.zeros(stats.N_COUNTERS, np.int64)
    for i, name in stats.NAMES.items():
        row[i] = s.get(name, 0)
    return row


def _result(img, aov, cnt, job):
    from scanray.api import RenderResult, aovs_from_buffer, summarize

    aovs = aovs_from_buffer(aov, job.options["aov"]) if job.want_aov else {}
    return RenderResult(image=img, stats=summarize(cnt, 0.0, job), aovs=aovs, job=job)


def check_frames_output(pattern: str) -> None:
    from scanray.image.io import FORMATS

    suffix = Path(pattern).suffix.lower()
    if suffix not in FORMATS:
        raise SceneError(f"unknown image format {suffix!r} (expected one of "
                         f"{', '.join(FORMATS)})", pattern)
