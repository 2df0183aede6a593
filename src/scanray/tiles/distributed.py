"""Tiles and frames as tasks on a dask.distributed cluster.

The client prepares the render once (:func:`scanray.job.prepare`), scatters the prepared job
(packed scene, accelerator, camera, settings) to every worker once with ``broadcast=True``,
and submits tasks that carry only tile rectangles (or a frame number) and the scattered
job's future. A worker keeps the job it got in a small per-process cache keyed by the
render's fingerprint, with a full-size scratch image per thread, so each task traces its
tiles with :meth:`Job.run_tiles` (the very method a local render uses) and sends back only
their pixels. Tiles are deterministic, so the assembled image equals a local render bit for
bit wherever each tile ran.

A worker that dies mid-task takes its task with it; the scheduler reruns the task on another
worker (Dask's own rescheduling, plus ``retries`` for tasks that raised), and the broadcast
copies of the job on the other workers keep the render going. Kernels load from Numba's
on-disk cache when the workers see the same installed package as the machine that compiled
it; a worker with a cold cache compiles on its first task (docs/distributed.md).

Workers should run one Dask thread each (``dask worker --nthreads 1``): a task's Numba kernel
is already parallel over its tiles with ``threads`` threads (default: all the worker's cores).
"""

from __future__ import annotations

import logging
import math
import os
import signal
import threading
from collections import OrderedDict
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from scanray import stats
from scanray.errors import SceneError
from scanray.tiles.blocks import put_blocks, take_blocks

#: reruns of a task that raised (a killed worker's tasks are rescheduled by the scheduler
#: itself, up to distributed.scheduler.allowed-failures times)
RETRIES = 3
#: seconds to wait for a scheduler to answer
CONNECT_TIMEOUT_S = 30.0
#: tasks per worker thread a render is cut into by default: enough for load balance and a
#: live progress bar, few enough that the per-task overhead (benchmarks/distributed.py) stays
#: far below the work
TASKS_PER_THREAD = 16
#: prepared jobs a worker keeps (renders in flight on one long-lived cluster)
WORKER_CACHE = 4


@dataclass
class Cluster:
    """A connected client and how tasks should use the workers' cores.

    client  : distributed.Client
    spec    : what the user gave (``tcp://HOST:PORT`` or ``local:N``)
    threads : Numba threads a task uses on its worker (None: the worker's default, its cores)
    """

    client: Any
    spec: str
    threads: int | None = None
    local: Any = None  # the LocalCluster we started, closed with us

    @property
    def n_workers(self) -> int:
        return len(self.client.scheduler_info(n_workers=-1)["workers"])

    def worker_threads(self) -> list[int]:
        """Numba threads each worker's tasks run with."""
        if self.threads is not None:
            return [self.threads] * max(self.n_workers, 1)
        got = self.client.run(_numba_threads)
        return list(got.values()) or [1]


def parse_scheduler(spec: str) -> tuple[str, Any]:
    """``local:N`` -> ("local", N); ``tcp://HOST:PORT`` (or tls://, ucx://, inproc://) ->
    ("address", spec). Anything else is a ``SceneError``."""
    s = spec.strip()
    if s.startswith("local:"):
        n = s[len("local:"):]
        if not n.isdigit() or not 1 <= int(n) <= 1024:
            raise SceneError(f"local:N needs a worker count 1..1024, got {spec!r}", "--scheduler")
        return "local", int(n)
    if "://" in s:
        _, rest = s.split("://", 1)
        if rest and not rest.startswith(":"):
            return "address", s
    raise SceneError(f"expected tcp://HOST:PORT of a Dask scheduler or local:N, got {spec!r}",
                     "--scheduler")


@contextmanager
def connect(spec: str, *, threads: int | None = None,
            timeout: float = CONNECT_TIMEOUT_S) -> Iterator[Cluster]:
    """Connect to the scheduler ``spec``, or start ``local:N`` (a LocalCluster of N worker
    processes with one thread each on 127.0.0.1, dashboard off); close what we started on
    exit. ``threads`` is the Numba thread count per task (default for local:N: the cores
    shared out between the N workers)."""
    kind, arg = parse_scheduler(spec)
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise SceneError("needs dask.distributed: pip install 'scanray[distributed]'",
                         "--scheduler") from None
    local = None
    try:
        if kind == "local":
            with _sigint_ignored():  # inherited by the spawned workers
                # no dashboard; the scheduler's own HTTP endpoint on a free loopback port
                local = LocalCluster(n_workers=arg, threads_per_worker=1, processes=True,
                                     host="127.0.0.1", dashboard_address=None,
                                     scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                                     silence_logs=logging.ERROR)
            client = Client(local, timeout=timeout)
            from scanray.tiles._worker_signals import IgnoreSigint

            client.register_plugin(IgnoreSigint())
            if threads is None:
                threads = max(1, (os.cpu_count() or 1) // arg)
        else:
            client = Client(arg, timeout=timeout)
    except OSError as e:
        if local is not None:
            local.close()
        raise SceneError(f"cannot reach the Dask scheduler: {e}", spec) from None
    cl = Cluster(client=client, spec=spec, threads=threads, local=local)
    try:
        yield cl
    finally:
        client.close()
        if local is not None:
            local.close()


@contextmanager
def _sigint_ignored() -> Iterator[None]:
    """SIGINT ignored while LocalCluster spawns its workers: an ignored signal survives exec,
    so the workers (in our process group) do not die of a terminal's Ctrl-C with tracebacks;
    the client alone handles it and closes the cluster."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def slim_job(job, keep_objects: bool = False):
    """The job to scatter: without the scene's objects (the packed arrays hold them) unless
    ``keep_objects`` (frames whose objects move are packed again on the worker)."""
    if keep_objects:
        return job
    sc = replace(job.scene, objects=[], lights=[], materials={})
    return replace(job, scene=sc)


def tasks_for(n_tiles: int, worker_threads: list[int], tiles_per_task: int | None) -> int:
    """Tiles a task traces: ``tiles_per_task`` if given, else enough tasks for
    TASKS_PER_THREAD per worker thread, never fewer tiles than a worker has threads."""
    if tiles_per_task is not None:
        return max(1, int(tiles_per_task))
    total = max(sum(worker_threads), 1)
    return max(max(worker_threads), math.ceil(n_tiles / (TASKS_PER_THREAD * total)), 1)


def distribute_tiles(cluster: Cluster, job, index: np.ndarray, image: np.ndarray, aov: np.ndarray,
                 *, key: str, on_done: Callable[[np.ndarray, np.ndarray], None] | None = None,
                 progress: bool = False, tiles_per_task: int | None = None,
                 timeout: float | None = None) -> np.ndarray:
    """Trace the tiles ``job.tiles[index]`` on the cluster into ``image`` / ``aov``.

    index   : (m,) int64 tile indices to trace
    key     : the render's fingerprint key (names the job in the workers' caches)
    on_done : called as ``on_done(indices, counters)`` after each task's pixels are pasted
              (checkpoints), in the order tasks finish
    timeout : seconds to wait for the next task before giving up (TimeoutError)
    Returns (m, N_COUNTERS) int64 counters, rows in the order of ``index``.
    """
    from distributed import as_completed

    index = np.asarray(index, dtype=np.int64)
    counters = stats.new(len(index))
    if len(index) == 0:
        return counters
    client = cluster.client
    per = tasks_for(len(index), cluster.worker_threads(), tiles_per_task)
    payload = client.scatter(slim_job(job), broadcast=True, hash=False)
    futs = {}
    for at in range(0, len(index), per):
        rows = job.tiles[index[at:at + per]]
        fut = client.submit(tile_task, payload, key, rows, cluster.threads, retries=RETRIES,
                            pure=False)
        futs[fut.key] = (at, fut)
    bar = _bar(len(index), "tile") if progress else None
    try:
        for fut, (rgb, extra, cnt) in as_completed([f for _, f in futs.values()],
                                                   with_results=True, timeout=timeout):
            at, _ = futs.pop(fut.key)  # drop our reference: the worker may free the result
            idx = index[at:at + len(cnt)]
            rects = job.tiles[idx]
            put_blocks(image, rects, rgb)
            if extra is not None:
                put_blocks(aov, rects, extra)
            counters[at:at + len(cnt)] = cnt
            if on_done is not None:
                on_done(idx, cnt)
            if bar is not None:
                bar.update(len(idx))
    finally:
        if bar is not None:
            bar.close()
        if futs:
            client.cancel([f for _, f in futs.values()])
        client.cancel([payload])
    return counters


def render_frames(cluster: Cluster, base_job, anim, options: dict, frames: list[int], *,
                  on_frame: Callable[[int, np.ndarray, np.ndarray, np.ndarray], None],
                  progress: bool = False, timeout: float | None = None) -> None:
    """Render whole ``frames`` of ``anim`` as tasks, one frame a task, calling
    ``on_frame(frame, image, aov, counters)`` as each one comes back. The base job is
    scattered once; a frame task derives its frame's job on the worker
    (:func:`scanray.animation.frame_job`)."""
    from distributed import as_completed

    from scanray.tiles.checkpoint import fingerprint_key, job_fingerprint

    if not frames:
        return
    client = cluster.client
    key = fingerprint_key(job_fingerprint(base_job))
    payload = client.scatter(slim_job(base_job, keep_objects=anim.moves_objects),
                             broadcast=True, hash=False)
    futs = {}
    for f in frames:
        fut = client.submit(frame_task, payload, key, anim, options, f, cluster.threads,
                            retries=RETRIES, pure=False)
        futs[fut.key] = (f, fut)
    bar = _bar(len(frames), "frame") if progress else None
    try:
        for fut, (img, aov, cnt) in as_completed([f for _, f in futs.values()],
                                                 with_results=True, timeout=timeout):
            frame, _ = futs.pop(fut.key)
            on_frame(frame, img, aov, cnt)
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
        if futs:
            client.cancel([f for _, f in futs.values()])
        client.cancel([payload])


def _bar(total: int, unit: str):
    from tqdm import tqdm

    return tqdm(total=total, unit=unit, delay=0.5, leave=False, dynamic_ncols=True)


# -- worker side ---------------------------------------------------------------------------
_JOBS: OrderedDict[str, Any] = OrderedDict()
_JOBS_LOCK = threading.Lock()
_LOCAL = threading.local()


def _numba_threads() -> int:
    import numba

    return int(numba.config.NUMBA_NUM_THREADS)


def _writable(a):
    """Arrays as Numba's cached kernels were compiled for them: writeable and C-contiguous
    (a read-only buffer from the wire would be a new type and a fresh compile)."""
    if isinstance(a, np.ndarray):
        return a if a.flags.writeable and a.flags.c_contiguous else np.array(a, order="C")
    if isinstance(a, tuple):
        return tuple(_writable(x) for x in a)
    return a


def worker_job(key: str, payload):
    """The worker's own copy of the scattered job ``payload``, made once per worker process
    and key (arrays normalised for the kernels) and reused by every later task."""
    with _JOBS_LOCK:
        job = _JOBS.get(key)
        if job is None:
            packed = replace(payload.packed, arrays=_writable(payload.packed.arrays))
            job = replace(payload, packed=packed, accel=_writable(payload.accel),
                          cam=_writable(payload.cam), settings=_writable(payload.settings))
            _JOBS[key] = job
            while len(_JOBS) > WORKER_CACHE:
                _JOBS.popitem(last=False)
        else:
            _JOBS.move_to_end(key)
        return job


def _set_threads(threads: int | None) -> None:
    import numba

    n = numba.config.NUMBA_NUM_THREADS if threads is None else threads
    numba.set_num_threads(max(1, min(int(n), numba.config.NUMBA_NUM_THREADS)))


def _scratch_image(key: str, job) -> tuple[np.ndarray, np.ndarray]:
    """This thread's full-size buffers for ``key``: tiles are traced in place (the kernel
    takes image coordinates) and only their blocks are sent back. A pixel in them is only
    ever written with its own value, so reuse across tasks is safe."""
    bufs = getattr(_LOCAL, "bufs", None)
    if bufs is None:
        bufs = _LOCAL.bufs = OrderedDict()
    if key not in bufs:
        bufs[key] = job.new_buffers()
        while len(bufs) > WORKER_CACHE:
            bufs.popitem(last=False)
    return bufs[key]


def tile_task(payload, key: str, rows: np.ndarray, threads: int | None):
    """Trace ``rows`` ((k, 4) int64 tiles) of the scattered job; returns (rgb blocks,
    aov blocks or None, (k, N_COUNTERS) counters)."""
    job = worker_job(key, payload)
    _set_threads(threads)
    img, aov = _scratch_image(key, job)
    cnt = job.run_tiles(rows, img, aov)
    return take_blocks(img, rows), take_blocks(aov, rows) if job.want_aov else None, cnt


def frame_task(payload, key: str, anim, options: dict, frame: int, threads: int | None):
    """Render frame ``frame`` of ``anim`` from the scattered base job; returns (image,
    aov buffer or None, counters)."""
    from scanray.animation.spec import frame_job

    base = worker_job(key, payload)
    job = frame_job(base, anim, frame, options)
    _set_threads(threads)
    img, aov = job.new_buffers()
    cnt = job.run_tiles(job.tiles, img, aov)
    return img, aov if job.want_aov else None, cnt
