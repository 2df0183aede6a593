"""Linear OpenEXR output through the OpenEXR library (the format's reference
implementation): the beauty image and any AOVs as layers of one multi-layer file."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from scanray.errors import SceneError

#: channel suffixes of a layer by its number of components
_SUFFIXES = {1: ("",), 2: (".U", ".V"), 3: (".R", ".G", ".B")}
_VECTOR_SUFFIXES = (".X", ".Y", ".Z")


def _channels(layers: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    out = {}
    for name, a in layers.items():
        a = np.asarray(a, dtype=np.float32)
        if name == "rgb":
            out["RGB"] = np.ascontiguousarray(a[:, :, :3])
            continue
        if a.ndim == 2:
            out[f"{name}.Z" if name == "depth" else f"{name}.V"] = np.ascontiguousarray(a)
            continue
        suffixes = _VECTOR_SUFFIXES if name == "normal" else _SUFFIXES[a.shape[2]]
        for k, s in enumerate(suffixes):
            out[f"{name}{s}"] = np.ascontiguousarray(a[:, :, k])
    return out


def write_exr(path: str | Path, layers: dict[str, np.ndarray]) -> None:
    """Write ``layers`` (``'rgb'`` the beauty image, others by name) as one ZIP-compressed
    float32 EXR, atomically (temp file in the same folder, then rename)."""
    try:
        import OpenEXR
    except ImportError:
        raise SceneError("EXR output needs the OpenEXR package: pip install openexr",
                         str(path)) from None
    from scanray.image.io import temp_beside

    path = Path(path)
    fd, tmp = temp_beside(path, ".exr")
    os.close(fd)
    try:
        header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
        with OpenEXR.File(header, _channels(layers)) as f:
            f.write(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def read_exr(path: str | Path) -> dict[str, np.ndarray]:
    """Channels of an EXR file by name (for tests and tools)."""
    import OpenEXR

    with OpenEXR.File(str(path)) as f:
        return {k: np.array(v.pixels) for k, v in f.channels().items()}
