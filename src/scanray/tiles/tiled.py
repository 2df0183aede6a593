"""A render over tiles from anywhere: local batches or a Dask cluster, optionally resumable.

:func:`render_job` is :func:`scanray.render`'s ray-tracing path with two additions: a
checkpoint folder (:mod:`scanray.tiles.checkpoint`) that keeps every finished batch of tiles and
supplies them again on a rerun, and a cluster (:mod:`scanray.tiles.distributed`) that traces the
missing tiles as tasks. Either way each tile goes through :meth:`Job.run_tiles`, so the
image equals an uninterrupted local render bit for bit.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from scanray import stats
from scanray.errors import SceneError


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during a checkpointed render: the finished tiles are safe on disk."""

    def __init__(self, folder: str | Path, done: int, total: int, what: str = "tiles"):
        super().__init__()
        self.folder, self.done, self.total, self.what = Path(folder), done, total, what

    @property
    def message(self) -> str:
        return (f"interrupted: {self.done} of {self.total} {self.what} are saved in "
                f"{self.folder}; run the same command again to resume")


def check_tiled(job, *, checkpoint: Any = None, scheduler: Any = None) -> None:
    """Checkpoints and clusters work on the ray tracer's tiles; the rasteriser has none."""
    if job.options["renderer"] != "raytrace" and (checkpoint or scheduler):
        flag = "--checkpoint" if checkpoint else "--scheduler"
        raise SceneError("works with the ray tracer only (--renderer raytrace)", flag)


def render_job(job, *, checkpoint: str | Path | None = None, cluster=None,
               fingerprint: dict | None = None, tiles_per_task: int | None = None,
               timeout: float | None = None):
    """Trace every tile of ``job`` not already in ``checkpoint``, locally or on ``cluster``
    (a :class:`scanray.distributed.Cluster`), saving each finished batch. Returns a
    :class:`scanray.api.RenderResult`; its stats add ``tiles_resumed``. Ctrl-C raises
    :class:`Interrupted` when there is a checkpoint to resume from."""
    from scanray.api import RenderResult, aovs_from_buffer, run_with_progress, summarize
    from scanray.tiles.checkpoint import Checkpoint, fingerprint_key, job_fingerprint

    check_tiled(job, checkpoint=checkpoint, scheduler=cluster)
    img, aov = job.new_buffers()
    counters = stats.new(len(job.tiles))
    fp = fingerprint or job_fingerprint(job)
    ck = Checkpoint.for_job(checkpoint, job, fp) if checkpoint is not None else None
    resumed = ck.load_into(img, aov, counters) if ck is not None else 0
    todo = ck.missing() if ck is not None else np.arange(len(job.tiles), dtype=np.int64)
    if cluster is None:
        job.load_kernel()
    t0 = time.perf_counter()
    try:
        if cluster is not None:
            from scanray.tiles.distributed import distribute_tiles

            def on_done(idx: np.ndarray, c: np.ndarray) -> None:
                if ck is not None:
                    ck.save(idx, img, aov, c)

            show = job.options["progress"]
            counters[todo] = distribute_tiles(
                cluster, job, todo, img, aov, key=fingerprint_key(fp), on_done=on_done,
                progress=(not job.options["quiet"]) if show is None else show,
                tiles_per_task=tiles_per_task, timeout=timeout)
        else:
            # run_with_progress may visit the tiles in any order: a batch's rows are mapped
            # back to tile indices by their corners (tiles of one image never share one)
            index_of = {(int(x0), int(y0)): i for i, (x0, y0, _, _) in enumerate(job.tiles)}

            def on_batch(rows: np.ndarray, c: np.ndarray) -> None:
                idx = np.array([index_of[(int(r[0]), int(r[1]))] for r in rows], np.int64)
                counters[idx] = c
                if ck is not None:
                    ck.save(idx, img, aov, c)

            run_with_progress(job, img, aov, tiles=job.tiles[todo], on_batch=on_batch)
    except KeyboardInterrupt:
        if ck is not None:
            raise Interrupted(ck.folder, int(ck.done.sum()), len(job.tiles)) from None
        raise
    secs = time.perf_counter() - t0
    s = summarize(counters, secs, job)
    s["tiles_resumed"] = resumed
    if resumed:  # the rate of this run's own tiles, not of those read back
        rays = stats.to_dict(counters[todo])["rays_total"]
        s["mrays_per_s"] = rays / secs / 1e6 if secs > 0 else 0.0
    if cluster is not None:
        s["scheduler"] = cluster.spec
    aovs = aovs_from_buffer(aov, job.options["aov"]) if job.want_aov else {}
    return RenderResult(image=img, stats=s, aovs=aovs, job=job)


def render_tiled(scene, options: dict, *, checkpoint: str | Path | None = None,
                 scheduler: str | None = None, tiles_per_task: int | None = None):
    """Prepare ``scene`` with ``options`` and :func:`render_job` it, on the cluster
    ``scheduler`` (``tcp://HOST:PORT`` or ``local:N``) when given."""
    from scanray.job import prepare

    job = prepare(scene, **options)
    check_tiled(job, checkpoint=checkpoint, scheduler=scheduler)
    if scheduler is None:
        return render_job(job, checkpoint=checkpoint)
    from scanray.tiles.distributed import connect

    with connect(scheduler, threads=job.options["threads"]) as cluster:
        return render_job(job, checkpoint=checkpoint, cluster=cluster,
                          tiles_per_task=tiles_per_task)
