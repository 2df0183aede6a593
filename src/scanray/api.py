"""The Python API: ``render(scene, **options)`` returning a :class:`RenderResult`."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from scanray.raytrace import kernel as K
from scanray.stats import new as new_counters
from scanray.stats import to_dict as counters_dict


@dataclass
class RenderResult:
    """A finished frame.

    image : (H, W, 3) float32 linear RGB, row 0 at the top
    stats : counters and timings (dict of numbers)
    aovs  : extra images by name ('depth', 'normal', 'albedo', 'id', 'tests', ...)
    """

    image: np.ndarray
    stats: dict[str, Any]
    aovs: dict[str, np.ndarray] = field(default_factory=dict)
    job: Any = None  # the prepared render (scene, packed arrays, accelerator)

    def save(self, path: str | Path, bits: int = 8, exposure: float = 0.0,
             tonemap: str = "clamp") -> None:
        """Write the image (PNG sRGB 8/16 bit, PFM, EXR by suffix), atomically; a PNG after
        ``exposure`` stops and the tone map ``tonemap`` (clamp | reinhard,
        image/tonemap.py), the linear formats untouched."""
        from scanray.image.io import write_image

        write_image(path, self.image, bits=bits, exposure=exposure, tonemap=tonemap)

    def explain(self, x: int, y: int, sample: int = 0):
        """The ray tree of pixel (x, y) (column from the left, row from the top), traced
        again through the render's kernel: a :class:`scanray.raytrace.explain.RayTree`; of
        a radiosity render, the element it shows and its light
        (:class:`scanray.radiosity.explain.RadiosityPixel`)."""
        if self.stats.get("renderer") == "radiosity":
            from scanray.radiosity.explain import explain_result

            return explain_result(self, x, y)
        from scanray.raytrace.explain import explain

        return explain(self.job, x, y, sample, image=self.image)

    def _repr_png_(self) -> bytes:
        from scanray.image.io import png_bytes

        return png_bytes(self.image)

    def __repr__(self) -> str:
        h, w = self.image.shape[:2]
        return (f"<RenderResult {w}x{h} {self.stats.get('renderer', '')} "
                f"{self.stats.get('seconds', 0):.3f}s>")


def aovs_from_buffer(buf: np.ndarray, names: tuple[str, ...]) -> dict[str, np.ndarray]:
    """Named AOV images from the kernel's (H, W, AOV_N) buffer."""
    out = {}
    for n in names:
        if n == "depth":
            out[n] = buf[:, :, K.AOV_DEPTH].copy()
        elif n == "normal":
            out[n] = buf[:, :, K.AOV_NORMAL:K.AOV_NORMAL + 3].copy()
        elif n == "albedo":
            out[n] = buf[:, :, K.AOV_ALBEDO:K.AOV_ALBEDO + 3].copy()
        elif n == "id":
            out[n] = buf[:, :, K.AOV_ID].copy()
        elif n in ("tests", "cost"):
            out["tests"] = buf[:, :, K.AOV_TESTS].copy()
        elif n == "nodes":
            out[n] = buf[:, :, K.AOV_NODES].copy()
        elif n == "tree_depth":
            out[n] = buf[:, :, K.AOV_TREE_DEPTH].copy()
    if "cost" in names:
        out["nodes"] = buf[:, :, K.AOV_NODES].copy()
        out["tree_depth"] = buf[:, :, K.AOV_TREE_DEPTH].copy()
    return out


def summarize(counters: np.ndarray, seconds: float, job) -> dict[str, Any]:
    d = counters_dict(counters)
    d.update(width=job.width, height=job.height, seconds=seconds,
             build_seconds=job.build_seconds,
             kernel_seconds=job.info.get("kernel_seconds", 0.0), accel=job.options["accel"],
             renderer=job.options["renderer"], primitives=job.packed.n_prims)
    d["mrays_per_s"] = d["rays_total"] / seconds / 1e6 if seconds > 0 else 0.0
    if job.info.get("compile_helper", {}).get("helper"):  # a first run on two processes
        d["compile_helper"] = job.info["compile_helper"]
    return d


def render(scene=None, **options) -> RenderResult:
    """Render ``scene`` (a path, dict, Scene, or None for the built-in default scene).

    Options (the CLI's names): width, height, max_depth, spp, aa, accel, renderer, aov,
    tile_size, threads, cull, jitter, seed, quiet, progress, accelerator and raster options.
    Options override the scene file.
    """
    from scanray.renderer import Renderer

    t_start = time.perf_counter()
    r = Renderer(scene, **options)  # used once: its pixels are a kept Renderer's
    result = r.render()
    if "total_seconds" in result.stats:
        result.stats["total_seconds"] = time.perf_counter() - t_start
    return result


#: kernel launches a render is split into (progress bar and checkpoint granularity)
BATCHES = 32
#: the progress bar appears once a render has run this long (seconds)
BAR_DELAY_S = 0.5


def run_with_progress(job, img: np.ndarray, aov: np.ndarray, tiles: np.ndarray | None = None,
                      on_batch=None) -> np.ndarray:
    """Trace ``tiles`` (all by default) in batches, with a progress bar on stderr unless
    quiet; ``on_batch(rows, counters)`` is called after each batch (checkpoints)."""
    import numba

    # in the order given (scanline): a batch is a band of neighbouring tiles, handed to
    # the threads one at a time (Job.run_tiles), so no thread's share needs balancing;
    # the golden-ratio stride of schedule.py put each tile far from the one before, and
    # 1920x1080 traces faster without it (docs/accel.md, "Tiles in scanline order")
    tiles = job.tiles if tiles is None else tiles
    # few, large batches: each kernel launch waits for its slowest thread
    batch = max(8 * numba.get_num_threads(), -(-len(tiles) // BATCHES), 1)
    show = job.options["progress"]
    if show is None:
        show = not job.options["quiet"]
    counters = []
    bar = None
    t_start = time.perf_counter()
    try:
        for i in range(0, len(tiles), batch):
            rows = tiles[i:i + batch]
            c = job.run_tiles(rows, img, aov)
            counters.append(c)
            if on_batch is not None:
                on_batch(rows, c)
            if bar is not None:
                bar.update(len(rows))
            elif show and time.perf_counter() - t_start > BAR_DELAY_S and i + batch < len(tiles):
                # tqdm is imported only by a render long enough to show its bar (~20 ms)
                from tqdm import tqdm

                bar = tqdm(total=len(tiles), initial=i + len(rows), unit="tile", leave=False,
                           dynamic_ncols=True)
    finally:
        if bar is not None:
            bar.close()
    return np.concatenate(counters) if counters else new_counters(0)
