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


def png_bytes(img: np.ndarray, bits: int = 8) -> bytes:
    """Linear float (H, W, 3) to sRGB PNG bytes, 8 or 16 bits a channel."""
    from PIL import Image

    buf = io.BytesIO()
    if bits == 16:
        return _png16(to_16bit(img))
    Image.fromarray(to_8bit(img), "RGB").save(buf, format="PNG")
    return buf.getvalue()


def _png16(a: np.ndarray) -> bytes:
    """16-bit RGB PNG by hand (zlib + the PNG chunk layout, RFC 2083): Pillow cannot write
    48-bit RGB."""
    import struct
    import zlib

    h, w, _ = a.shape
    raw = np.empty((h, 1 + w * 6), dtype=np.uint8)
    raw[:, 0] = 0  # filter type None
    raw[:, 1:] = a.astype(">u2").view(np.uint8).reshape(h, w * 6)

    def chunk(tag: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + tag + data + struct.pack(
            ">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    ihdr = struct.pack(">IIBBBBB", w, h, 16, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr)
            + chunk(b"IDAT", zlib.compress(raw.tobytes(), 6)) + chunk(b"IEND", b""))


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


def write_image(path: str | Path, img: np.ndarray, bits: int = 8) -> None:
    """Write linear float RGB by the file's suffix: .png (sRGB, 8/16 bit), .pfm, .exr, .npy."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".png":
        data = png_bytes(img, bits)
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
