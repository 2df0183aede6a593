"""Accelerators: one interface, chosen by an integer tag inside the kernels.

Every accelerator is a module exposing ``build(packed, **options) -> Accel`` and two jitted
queries, ``closest(A, S, o, d, tmin, tmax, cull, cnt)`` and
``any_hit(A, S, o, d, tmin, tmax, opaque_only, cnt)``; ``cnt`` is the caller's counter
row. Queries run without Numba's reference-counting runtime (see _jit.py) and so cannot
allocate: traversal stacks live on the machine stack (_stack.py). The BVH also walks packets
of up to 64 rays at once (``bvh_packet``), through ``traverse.closest_packet`` /
``any_packet``, which the other kinds answer with "not done". :mod:`scanray.accel.traverse`
dispatches on ``A[0]`` (pbrt's TaggedPointer idea) so the integrator is written once and
Numba's on-disk cache keeps working (no jitted functions passed as arguments).

The accelerator tuple ``A`` has one type for every kind:
``(kind int64, fa (n, k) float64, ia (m, j) int64, prims (p,) int64, fp (q,) float64,
ip (r,) int64)``; each kind documents what it keeps in those arrays.

Tie rule, shared by all: the closest hit is the smallest t; at equal t the smallest pid
wins. Because every accelerator computes t with the same primitive routine, the same
(t, pid) comes back whatever the traversal order.
"""


import importlib
from types import ModuleType

NONE = 0
BSPHERE = 1
BVH = 2
GRID = 3
OCTREE = 4
#: The one list of accelerators: name (CLI, scene, API) -> (tag A[0], module under
#: scanray.accel). accel/traverse.py dispatches on the tags; the option choices, ``scanray
#: info`` and RayCaster are derived from this table.
REGISTRY: dict[str, tuple[int, str]] = {
    "none": (NONE, "brute"), "bsphere": (BSPHERE, "bsphere"), "bvh": (BVH, "bvh"),
    "grid": (GRID, "grid"), "octree": (OCTREE, "octree"),
}
#: name -> tag
KINDS = {name: tag for name, (tag, _) in REGISTRY.items()}
#: the accelerator names, in the registry's order
NAMES = tuple(REGISTRY)

#: The default choice: brute force for a scene of at most BRUTE_FORCE_MAX bounded primitives,
#: the BVH above (POV-Ray's Bounding_Threshold does the same: no hierarchy below a count).
AUTO = "auto"
#: Measured (benchmarks/accel.py --auto, docs/accel.md): with 2-4 spheres over a plane,
#: brute force traces within 10 % of the BVH (faster on the default scene, slower on
#: random spheres); at 8 the BVH is 1.2x faster, at 32 2.4x. Brute force also compiles
#: ~14 s less on a first run: no BVH build kernels, no BVH walk.
BRUTE_FORCE_MAX = 4
#: what the ``accel`` option accepts (API, CLI, viewer): auto and every accelerator
CHOICES = (AUTO, *NAMES)


def resolve(name: str, n_bounded: int) -> str:
    """The accelerator ``name`` stands for in a scene of ``n_bounded`` bounded primitives
    (planes are outside every hierarchy and do not count): itself, or for ``auto`` brute
    force (``none``) up to BRUTE_FORCE_MAX and the BVH above. Every accelerator returns the
    same closest hit, so the choice changes the speed, never the image."""
    if name != AUTO:
        return name
    return "none" if n_bounded <= BRUTE_FORCE_MAX else "bvh"


def module(name: str) -> ModuleType:
    """The module implementing accelerator ``name`` (build, closest, any_hit, describe)."""
    return importlib.import_module(f"scanray.accel.{REGISTRY[name][1]}")
