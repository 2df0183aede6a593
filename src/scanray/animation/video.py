"""Assembling frames into a GIF or a video with imageio, in frame order, written atomically.

GIFs go through imageio's Pillow plugin (no extra dependency); MP4 and the other video
containers through imageio's FFMPEG plugin, which needs the ``imageio-ffmpeg`` package (it
ships an ffmpeg binary). Frames may arrive out of order (cluster renders): :class:`FrameSink`
holds early ones until their turn, so a local render, which is in order, keeps one frame.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from scanray.errors import SceneError

GIF_SUFFIXES = (".gif",)
VIDEO_SUFFIXES = (".mp4", ".mov", ".mkv", ".webm", ".avi")


def check_output(path: str | Path, flag: str = "--video") -> Path:
    """Fail early (before any frame is traced) on a suffix or a missing library."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in GIF_SUFFIXES + VIDEO_SUFFIXES:
        raise SceneError(f"unknown animation format {suffix!r} (expected "
                         f"{', '.join(GIF_SUFFIXES + VIDEO_SUFFIXES)})", str(path))
    if flag == "--gif" and suffix not in GIF_SUFFIXES:
        raise SceneError("--gif writes .gif files; use --video for "
                         f"{', '.join(VIDEO_SUFFIXES)}", str(path))
    try:
        import imageio  # noqa: F401
    except ImportError:
        raise SceneError("writing animations needs imageio: pip install 'scanray[animation]'",
                         str(path)) from None
    if suffix in VIDEO_SUFFIXES:
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise SceneError(f"{suffix} video needs the imageio-ffmpeg package (pip install "
                             "imageio-ffmpeg), or write a GIF with --gif OUT.gif",
                             str(path)) from None
    return path


class FrameSink:
    """Writes (H, W, 3) uint8 sRGB frames to ``path`` at ``fps`` in the order of
    ``frames`` (the frame numbers expected), whatever order :meth:`add` sees them in."""

    def __init__(self, path: str | Path, fps: float, frames: list[int]):
        self.path = check_output(path)
        self.fps = float(fps)
        self.order = list(frames)
        self.next = 0
        self.early: dict[int, np.ndarray] = {}
        from scanray.image.io import temp_beside

        fd, tmp = temp_beside(self.path, self.path.suffix)
        os.close(fd)
        self.tmp = Path(tmp)
        self.gif = self.path.suffix.lower() in GIF_SUFFIXES
        if self.gif:
            import imageio.v3 as iio

            self._w = iio.imopen(self.tmp, "w", plugin="pillow")
        else:
            import imageio.v2 as iio2

            self._w = iio2.get_writer(self.tmp, format="FFMPEG", fps=self.fps, codec="libx264",
                                      quality=8, macro_block_size=1, pixelformat="yuv420p")

    def add(self, frame: int, rgb8: np.ndarray) -> None:
        self.early[frame] = rgb8
        while self.next < len(self.order) and self.order[self.next] in self.early:
            self._write(self.early.pop(self.order[self.next]))
            self.next += 1

    def _write(self, a: np.ndarray) -> None:
        if self.gif:
            # GIF delays are in hundredths of a second; Pillow takes milliseconds
            self._w.write(a, duration=round(100.0 / self.fps) * 10, loop=0)
        else:
            # yuv420p halves the chroma resolution: H.264 needs even sides (edge-padded)
            h, w = a.shape[:2]
            self._w.append_data(np.pad(a, ((0, h % 2), (0, w % 2), (0, 0)), mode="edge"))

    def close(self) -> Path:
        """Finish the file and move it to its name; every expected frame must be in."""
        if self.next != len(self.order):
            self.abort()
            raise RuntimeError(f"{len(self.order) - self.next} frames never arrived")
        self._w.close()
        os.replace(self.tmp, self.path)
        return self.path

    def abort(self) -> None:
        try:
            self._w.close()
        except Exception:  # a half-made file is thrown away whatever state its writer is in
            pass
        self.tmp.unlink(missing_ok=True)
