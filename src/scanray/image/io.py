"""Writing images atomically: a temporary file in the target folder, then a rename, so a
crash or Ctrl-C never leaves a half-written file under the real name."""

from __future__ import annotations

import io
import os
import tempfile
from pathlib import Path

import numpy as np

from scanray.errors import SceneError
from scanray.image.tonemap import to_8bit, to_16bit

FORMATS = (".png", ".pfm", ".exr", ".npy")


def file_mode() -> int:
    """The mode any other tool gives a new file: 0666 masked by the process's umask.

    ``mkstemp`` creates its file 0600 and a rename keeps that mode, so every atomic write
    sets this one itself. Linux reports the umask in /proc without changing it; elsewhere
    it is read by setting and restoring it."""
    try:
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("Umask:"):
                    return 0o666 & ~int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


def temp_beside(path: str | Path, suffix: str = ".tmp") -> tuple[int, str]:
    """A new temporary file in ``path``'s folder (created if need be) with the normal file
    mode, for a writer that renames it onto ``path`` when done: ``(fd, temp path)``."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=folder)
    except OSError as e:
        raise SceneError(f"cannot write: {e.strerror or e}", str(path)) from None
    try:
        os.fchmod(fd, file_mode())
    except BaseException:
        os.close(fd)
        os.unlink(tmp)
        raise
    return fd, tmp


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` via a temp file + os.replace (atomic on POSIX), with the
    mode a plain ``open(path, "wb")`` would give it."""
    fd, tmp = temp_beside(path)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


#: zlib level of written PNGs. Level 1 with the Up filter encodes the 1920x1080 Whitted
#: render in 18.5 ms of CPU against Pillow's 87 ms (level 6, adaptive filters), for a file
#: of 247 KB instead of 141 KB (benchmarks/startup.py measures both; level 4 would give
#: ~1.3x Pillow's size at ~1.6x level 1's time). The pixels are the same.
PNG_LEVEL = 1


def png_bytes(img: np.ndarray, bits: int = 8, level: int = PNG_LEVEL, exposure: float = 0.0,
              tonemap: str = "clamp") -> bytes:
    """Linear float (H, W, 3) to sRGB PNG bytes, 8 or 16 bits a channel, after the exposure
    and tone map of image/tonemap.py."""
    from scanray.image.tonemap import tonemap as tone

    img = tone(img, exposure, tonemap)
    return encode_png(to_16bit(img) if bits == 16 else to_8bit(img), level)


def encode_png(a: np.ndarray, level: int = PNG_LEVEL) -> bytes:
    """An RGB PNG of ``a`` ((H, W, 3) uint8 or uint16), by hand: zlib and the PNG chunk
    layout (RFC 2083), every row with filter 2 (Up: each byte minus the byte above, mod
    256), which suits renders' smooth columns and costs one NumPy subtraction. Written
    here rather than by Pillow, which cannot write 48-bit RGB and whose import and
    adaptive filtering cost more than the encoding itself."""
    import struct
    import zlib

    h, w, _ = a.shape
    depth = 16 if a.dtype == np.uint16 else 8
    rows = np.ascontiguousarray(a, dtype=">u2" if depth == 16 else np.uint8)
    rows = rows.view(np.uint8).reshape(h, -1)
    raw = np.empty((h, 1 + rows.shape[1]), dtype=np.uint8)
    raw[:, 0] = 2  # filter type Up
    raw[0, 1:] = rows[0]  # the row above the first is zeros
    np.subtract(rows[1:], rows[:-1], out=raw[1:, 1:])  # uint8 arithmetic wraps mod 256

    def chunk(tag: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + tag + data + struct.pack(
            ">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    ihdr = struct.pack(">IIBBBBB", w, h, depth, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr)
            + chunk(b"IDAT", zlib.compress(raw.tobytes(), level)) + chunk(b"IEND", b""))


def pfm_bytes(img: np.ndarray) -> bytes:
    """Linear float RGB as PFM (little-endian, rows bottom to top as the format says)."""
    h, w = img.shape[:2]
    if img.ndim == 2:
        header = f"Pf\n{w} {h}\n-1.0\n".encode()
        data = np.ascontiguousarray(img[::-1], dtype="<f4")
    else:
        header = f"PF\n{w} {h}\n-1.0\n".encode()
        data = np.ascontiguousarray(img[::-1, :, :3], dtype="<f4")
    return header + data.tobytes()


def read_pfm(path: str | Path) -> np.ndarray:
    """Read a PFM written by :func:`pfm_bytes` (for tests and tools)."""
    with open(path, "rb") as f:
        kind = f.readline().strip()
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        dt = "<f4" if scale < 0 else ">f4"
        c = 3 if kind == b"PF" else 1
        a = np.frombuffer(f.read(), dtype=dt).reshape(h, w, c) if c == 3 else \
            np.frombuffer(f.read(), dtype=dt).reshape(h, w)
    return a[::-1].copy()


def write_image(path: str | Path, img: np.ndarray, bits: int = 8, exposure: float = 0.0,
                tonemap: str = "clamp") -> None:
    """Write linear float RGB by the file's suffix: .png (sRGB, 8/16 bit, after ``exposure``
    stops and ``tonemap``), .pfm, .exr, .npy (linear, untouched)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".png":
        data = png_bytes(img, bits, exposure=exposure, tonemap=tonemap)
    elif suffix == ".pfm":
        data = pfm_bytes(img)
    elif suffix == ".exr":
        from scanray.image.exr import write_exr

        write_exr(path, {"rgb": img})
        return
    elif suffix == ".npy":
        buf = io.BytesIO()
        np.save(buf, np.asarray(img, dtype=np.float32))
        data = buf.getvalue()
    else:
        raise SceneError(f"unknown image format {suffix!r} (expected one of "
                         f"{', '.join(FORMATS)})", str(path))
    atomic_write_bytes(path, data)
