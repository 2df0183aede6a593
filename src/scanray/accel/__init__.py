"""Accelerators: one interface, chosen by an integer tag inside the kernels.

Every accelerator is a module exposing ``build(packed, **options) -> Accel`` and two jitted
queries, ``closest(A, S, o, d, tmin, tmax, cull, cnt)`` and
``any_hit(A, S, o, d, tmin, tmax, opaque_only, cnt)``; ``cnt`` is the caller's counter
row. Queries run without Numba's reference-counting runtime (see _jit.py) and so cannot
allocate: traversal stacks live on the machine stack (_stack.py). :mod:`scanray.accel.traverse`
dispatches on ``A[0]`` (pbrt's TaggedPointer idea) so the integrator is written once and
Numba's on-disk cache keeps working (no jitted functions passed as arguments).

The accelerator tuple ``A`` has one type for every kind:
``(kind int64, fa (n, k) float64, ia (m, j) int64, prims (p,) int64, fp (q,) float64,
ip (r,) int64)``; each kind documents what it keeps in those arrays.

Tie rule, shared by all: the closest hit is the smallest t; at equal t the smallest pid
wins. Because every accelerator computes t with the same primitive routine, the same
(t, pid) comes back whatever the traversal order.
"""

NONE = 0
BSPHERE = 1
BVH = 2
GRID = 3
OCTREE = 4
KINDS = {"none": NONE, "bsphere": BSPHERE, "bvh": BVH, "grid": GRID, "octree": OCTREE}
