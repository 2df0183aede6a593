"""Counters: one int64 row per tile (no shared writes in parallel loops), summed at the end."""

from __future__ import annotations

import numpy as np

RAYS_PRIMARY = 0
RAYS_SHADOW = 1
RAYS_REFLECTED = 2
RAYS_REFRACTED = 3
TESTS = 4  # ray-primitive intersection tests
TEST_HITS = 5  # tests that found a hit in range
NODES = 6  # accelerator nodes / cells visited
BOUND_TESTS = 7  # bounding-volume tests (bsphere)
BOUND_HITS = 8
CULLED = 9  # primitives skipped by back-face culling
TIR = 10  # total internal reflections
SAMPLES = 11  # camera samples traced (supersampling)
N_COUNTERS = 16

NAMES = {
    RAYS_PRIMARY: "rays_primary", RAYS_SHADOW: "rays_shadow",
    RAYS_REFLECTED: "rays_reflected", RAYS_REFRACTED: "rays_refracted",
    TESTS: "intersection_tests", TEST_HITS: "intersection_hits", NODES: "nodes_visited",
    BOUND_TESTS: "bound_tests", BOUND_HITS: "bound_hits", CULLED: "backfaces_culled",
    TIR: "total_internal_reflections", SAMPLES: "samples",
}


def new(rows: int = 1) -> np.ndarray:
    """A zeroed (rows, N_COUNTERS) int64 counter block."""
    return np.zeros((rows, N_COUNTERS), dtype=np.int64)


def to_dict(counters: np.ndarray) -> dict[str, int]:
    """Sum the per-tile rows and name them; adds the derived totals."""
    tot = counters.reshape(-1, N_COUNTERS).sum(axis=0)
    d = {name: int(tot[i]) for i, name in NAMES.items()}
    d["rays_total"] = int(tot[RAYS_PRIMARY] + tot[RAYS_SHADOW] + tot[RAYS_REFLECTED]
                          + tot[RAYS_REFRACTED])
    rays = max(d["rays_total"], 1)
    d["tests_per_ray"] = d["intersection_tests"] / rays
    d["nodes_per_ray"] = d["nodes_visited"] / rays
    return d
