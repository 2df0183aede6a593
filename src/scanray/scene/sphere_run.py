"""A run of plain sphere tables of a TOML file, read as columns (scene/toml_tables.py) and
made into spheres by the loader (scene/load.py): its own small module, so that the loader
knows the type without importing the reader's kernels."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class SphereRun:
    """Consecutive plain sphere tables of a file as columns: each stands for one
    ``objects`` entry, in order. Where a table leaves a key out, its row is unset and the
    ``has_`` flag False (the loader fills in the default)."""

    centers: np.ndarray  # (k, 3) float64; rows with has_center False: unset
    radii: np.ndarray  # (k,) float64; has_radius False: unset
    palette: list[str]  # the material names index picks
    index: np.ndarray  # (k,) int64 into palette, -1 where the table names none
    has_center: np.ndarray  # (k,) bool
    has_radius: np.ndarray  # (k,) bool

    def __len__(self) -> int:
        return len(self.radii)
