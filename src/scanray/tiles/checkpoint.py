"""Resumable renders: finished tiles kept on disk under a fingerprint of the render.

A checkpoint folder holds ``manifest.json`` (what render it belongs to) and one ``.npz`` file
per saved batch of tiles (tile indices, their rectangles, their pixels and counters), each
written atomically (temp file + rename, :func:`scanray.image.io.atomic_write_bytes`), so a
crash, a Ctrl-C or a ``kill -9`` leaves only whole files. Tiles are deterministic (the jitter
is a hash of the pixel coordinates), so pasting saved tiles beside newly traced ones gives the
image an uninterrupted render gives, bit for bit.

The fingerprint is a hash of everything that decides the pixels: the packed scene arrays,
camera, kernel settings, tile grid, the render options (accelerator and its build options
among them) and the scanray version. A changed scene or option makes :class:`Checkpoint`
refuse the folder with a message naming what changed.
"""

from __future__ import annotations

import hashlib
import io
import json
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from scanray import stats
from scanray.errors import SceneError
from scanray.tiles.blocks import put_blocks, take_blocks

FORMAT = 1
MANIFEST = "manifest.json"
#: options that change how fast a render runs or what it prints, never its pixels
NEUTRAL_OPTIONS = frozenset({"quiet", "progress", "threads", "_cull_given"})


def _hash_arrays(h, arrays) -> None:
    for a in arrays:
        if isinstance(a, np.ndarray):
            a = np.ascontiguousarray(a)
            h.update(f"{a.dtype.str}{a.shape}".encode())
            h.update(a.data)
        elif isinstance(a, (tuple, list)):
            _hash_arrays(h, a)
        else:
            h.update(repr(a).encode())


def _jsonable(v: Any) -> Any:
    if isinstance(v, (tuple, list)):
        return [_jsonable(x) for x in v]
    if isinstance(v, np.generic):
        return v.item()
    return v


def job_fingerprint(job) -> dict[str, Any]:
    """What decides a :class:`~scanray.job.Job`'s pixels, as a JSON-able dict: a hash of the
    scene content (packed scene, camera, settings, tiles) and the options."""
    from scanray import __version__
    from scanray._jit import _source_hash

    h = hashlib.blake2b(digest_size=16)
    # not the accelerator's arrays: they carry their build time; the accelerator is a pure
    # function of the packed scene and the accel options, both hashed
    _hash_arrays(h, (job.packed.arrays, job.cam, job.settings, job.tiles))
    opts = {k: _jsonable(v) for k, v in sorted(job.options.items()) if k not in NEUTRAL_OPTIONS}
    # the kernels' source hash too: tiles traced by other renderer code do not mix
    return {"format": FORMAT, "version": f"{__version__}+{_source_hash()}", "scene": h.hexdigest(),
            "width": job.width, "height": job.height, "tiles": len(job.tiles), "options": opts}


def fingerprint_key(fp: dict[str, Any]) -> str:
    """A short stable hex key for a fingerprint (cache keys, file names)."""
    blob = json.dumps(fp, sort_keys=True, separators=(",", ":")).encode()
    return hashlib.blake2b(blob, digest_size=10).hexdigest()


def describe_change(old: dict[str, Any], new: dict[str, Any]) -> str:
    """One phrase naming what differs between two fingerprints (for the refusal message)."""
    if old.get("format") != new.get("format") or old.get("version") != new.get("version"):
        return f"made by scanray {old.get('version')} (format {old.get('format')})"
    changes = []
    oo, no = old.get("options", {}), new.get("options", {})
    for k in sorted(set(oo) | set(no)):
        if oo.get(k) != no.get(k):
            changes.append(f"{k} {oo.get(k)!r} -> {no.get(k)!r}")
    for k in sorted(set(old) | set(new)):
        if k in ("format", "version", "options", "scene", "tiles") or old.get(k) == new.get(k):
            continue
        a, b = old.get(k), new.get(k)
        short = not isinstance(a, (list, dict)) and not isinstance(b, (list, dict))
        changes.append(f"{k} {a!r} -> {b!r}" if short else f"{k} changed")
    if old.get("scene") != new.get("scene") and not changes:
        changes.append("the scene changed")
    return ", ".join(changes) or "the render changed"


class Checkpoint:
    """A checkpoint folder for one render of ``tiles`` ((n, 4) int64) with ``fingerprint``.

    Opening creates the folder and its manifest, or checks an existing manifest against the
    fingerprint (``SceneError`` naming the change when it differs) and drops half-written
    temporary files left by a killed process. ``done`` ((n,) bool) marks the tiles on disk.
    """

    def __init__(self, folder: str | Path, tiles: np.ndarray, fingerprint: dict[str, Any],
                 aov_channels: int = 0):
        self.folder = Path(folder)
        self.tiles = np.asarray(tiles, dtype=np.int64).reshape(-1, 4)
        self.fingerprint = fingerprint
        self.aov_channels = aov_channels
        self.done = np.zeros(len(self.tiles), bool)
        self._open()

    @classmethod
    def for_job(cls, folder: str | Path, job, fingerprint: dict[str, Any] | None = None
                ) -> Checkpoint:
        """The checkpoint of ``job`` (its own fingerprint unless one is given)."""
        _, aov = job.new_buffers()
        return cls(folder, job.tiles, fingerprint or job_fingerprint(job),
                   aov_channels=aov.shape[2] if job.want_aov else 0)

    # -- opening -----------------------------------------------------------------------
    def _open(self) -> None:
        src = str(self.folder)
        if self.folder.exists() and not self.folder.is_dir():
            raise SceneError("checkpoint path exists and is not a folder", src)
        man = self.folder / MANIFEST
        if man.exists():
            try:
                old = json.loads(man.read_text(encoding="utf-8"))
                old_fp = old["fingerprint"]
            except (OSError, ValueError, KeyError, TypeError):
                raise SceneError(f"unreadable checkpoint manifest {MANIFEST}; remove the "
                                 "folder to start afresh", src) from None
            if old_fp != json.loads(json.dumps(self.fingerprint)):
                what = describe_change(old_fp, self.fingerprint)
                raise SceneError(f"checkpoint belongs to another render ({what}); remove the "
                                 "folder or choose another --checkpoint", src)
        else:
            if self.folder.is_dir() and any(not p.name.startswith(".") for p in
                                            self.folder.iterdir()):
                raise SceneError("folder exists, is not empty and is not a scanray checkpoint "
                                 f"(no {MANIFEST}); choose an empty or new folder", src)
            from scanray.image.io import atomic_write_bytes

            doc = {"scanray_checkpoint": FORMAT, "fingerprint": self.fingerprint}
            atomic_write_bytes(man, (json.dumps(doc, indent=1, sort_keys=True) + "\n").encode())
        for p in self.folder.glob(".*.tmp"):  # left by a process killed mid-write
            p.unlink(missing_ok=True)

    # -- reading -----------------------------------------------------------------------
    def batch_files(self) -> list[Path]:
        return sorted(self.folder.glob("tiles-*.npz"))

    def load_into(self, image: np.ndarray, aov: np.ndarray, counters: np.ndarray) -> int:
        """Paste every saved tile into ``image`` ((H, W, 3) float32), ``aov`` and ``counters``
        ((n, N_COUNTERS) int64 rows by tile index); mark them done; return how many. A file
        that cannot be read (a disk fault: writes are atomic) is removed and its tiles are
        traced again."""
        for p in self.batch_files():
            try:
                with np.load(p) as z:
                    index, rects, rgb, cnt = z["index"], z["rects"], z["rgb"], z["counters"]
                    extra = z["aov"]
                if len(index) and (index.min() < 0 or index.max() >= len(self.tiles)):
                    raise ValueError("tile index out of range")
                if not np.array_equal(rects, self.tiles[index]):
                    raise ValueError("tile rectangles differ")
                put_blocks(image, rects, rgb)
                if self.aov_channels:
                    put_blocks(aov, rects, extra)
            except (OSError, ValueError, KeyError, zipfile.BadZipFile):
                p.unlink(missing_ok=True)
                continue
            counters[index] = cnt
            self.done[index] = True
        return int(self.done.sum())

    def missing(self) -> np.ndarray:
        """(m,) int64 indices of the tiles still to trace, in tile order."""
        return np.flatnonzero(~self.done).astype(np.int64)

    @property
    def complete(self) -> bool:
        return bool(self.done.all())

    # -- writing -----------------------------------------------------------------------
    def save(self, index: np.ndarray, image: np.ndarray, aov: np.ndarray,
             counters: np.ndarray) -> None:
        """Store the finished tiles ``index`` ((k,) int64) from ``image`` / ``aov`` with their
        ``counters`` ((k, N_COUNTERS)) as one atomically written file."""
        from scanray.image.io import atomic_write_bytes

        index = np.asarray(index, dtype=np.int64)
        if len(index) == 0:
            return
        rects = self.tiles[index]
        buf = io.BytesIO()
        np.savez(buf, index=index, rects=rects, rgb=take_blocks(image, rects),
                 aov=take_blocks(aov, rects) if self.aov_channels else np.zeros(0, np.float32),
                 counters=np.asarray(counters, dtype=np.int64).reshape(-1, stats.N_COUNTERS))
        tag = hashlib.blake2b(index.tobytes(), digest_size=4).hexdigest()
        atomic_write_bytes(self.folder / f"tiles-{index[0]:06d}-{tag}.npz", buf.getvalue())
        self.done[index] = True
