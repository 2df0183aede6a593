"""One primitive, by global id: the intersection routine its kind needs, counted."""

import math

from scanray._jit import jit
from scanray.geometry.aabb import intersect_box
from scanray.geometry.cone import intersect_cone
from scanray.geometry.cylinder import intersect_cylinder
from scanray.geometry.disc import intersect_disc
from scanray.geometry.plane import intersect_plane
from scanray.geometry.polygon import intersect_polygon
from scanray.geometry.sphere import intersect_sphere
from scanray.geometry.triangle import edges_and_normal, intersect_triangle_rows
from scanray.scene import layout as L
from scanray.stats import CULLED, TEST_HITS, TESTS


@jit(inline="llvm")
def intersect_prim(S, pid, o, d, tmin, tmax, cull, cnt):
    """``(t, u, v)`` of ray (o, d) with primitive ``pid``; t = inf where missed.

    ``cull``: skip back faces (d.n >= 0) of triangles and polygons that belong to closed
    surfaces (FLAG_CLOSED); used for primary rays only, counted in CULLED. For cylinders
    and cones u is the part hit (layout.PART_*), v is 0.
    """
    kind = S[L.S_PRIM_KIND][pid]
    ref = S[L.S_PRIM_REF][pid]
    if kind == L.TRIANGLE:
        tri = S[L.S_TRI]
        return intersect_triangle_prim(S, pid, tri[ref, 0], tri[ref, 1], tri[ref, 2], o, d,
                                       tmin, tmax, cull, cnt)
    if kind == L.SPHERE:
        return intersect_sphere_prim(S[L.S_SPH], ref, o, d, tmin, tmax, cnt)
    cnt[TESTS] += 1
    u = 0.0
    v = 0.0
    if kind == L.PLANE:
        p = S[L.S_PLN]
        t = intersect_plane(p[ref, 0], p[ref, 1], p[ref, 2], p[ref, 3], p[ref, 4], p[ref, 5],
                            o, d, tmin, tmax)
    elif kind == L.POLYGON:
        t = intersect_polygon(S[L.S_POLY_VERTS], S[L.S_POLY_INFO], S[L.S_POLY_PLANE], ref,
                              o, d, tmin, tmax)
    elif kind == L.CYLINDER:
        # u carries the part hit (side or a cap) to surface_at; capped ones are convex,
        # so their nearest hit from outside is a front face and culling has nothing to skip
        t, u = intersect_cylinder(S[L.S_CYL], ref, o, d, tmin, tmax)
    elif kind == L.CONE:
        t, u = intersect_cone(S[L.S_CONE], ref, o, d, tmin, tmax)
    elif kind == L.DISC:
        t = intersect_disc(S[L.S_DISC], ref, o, d, tmin, tmax)
    else:
        t = intersect_box(S[L.S_BOX], ref, o, d, tmin, tmax)
    if t < math.inf:
        cnt[TEST_HITS] += 1
    return t, u, v


@jit(inline="always")
def intersect_triangle_prim(S, pid, a, b, c, o, d, tmin, tmax, cull, cnt):
    """:func:`intersect_prim` for triangle ``pid`` whose vertices are rows a, b, c of the
    scene's vertices (read from its S_TRI row, or kept by the caller: the BVH's leaves)."""
    cnt[TESTS] += 1
    vt = S[L.S_VERTS]
    if cull and (S[L.S_PRIM_FLAGS][pid] & L.FLAG_CLOSED) != 0:
        _, _, n = edges_and_normal(vt, a, b, c)
        if d[0] * n[0] + d[1] * n[1] + d[2] * n[2] >= 0.0:
            cnt[CULLED] += 1
            return math.inf, 0.0, 0.0
    t, u, v = intersect_triangle_rows(vt, a, b, c, o, d, tmin, tmax)
    if t < math.inf:
        cnt[TEST_HITS] += 1
    return t, u, v


@jit(inline="always")
def intersect_sphere_prim(sph, row, o, d, tmin, tmax, cnt):
    """:func:`intersect_prim` for the sphere of row ``row`` of ``sph`` ((k, 4) centre and
    radius: the scene's spheres, or the BVH's copy of them in leaf order), counted."""
    cnt[TESTS] += 1
    t = intersect_sphere(sph[row, 0], sph[row, 1], sph[row, 2], sph[row, 3], o, d, tmin, tmax)
    if t < math.inf:
        cnt[TEST_HITS] += 1
    return t, 0.0, 0.0


@jit(inline="always")
def is_opaque(S, pid):
    """A blocker for shadow rays: its material lets no light through (kt, filter and
    transmit 0, and it casts shadows; MAT_PASSES)."""
    return S[L.S_MAT][S[L.S_PRIM_MAT][pid], L.MAT_PASSES] <= 0.0


@jit(inline="always")
def closer(t, pid, best_t, best_pid):
    """The tie rule: smaller t, or equal t and smaller pid."""
    return t < best_t or (t == best_t and pid < best_pid)


@jit(inline="always")
def closest_unbounded(S, o, d, tmin, tmax, cull, cnt, best_t, best_pid, best_u, best_v):
    """Fold the unbounded primitives (planes) into a running closest hit."""
    unb = S[L.S_UNBOUNDED]
    for k in range(unb.shape[0]):
        pid = unb[k]
        t, u, v = intersect_prim(S, pid, o, d, tmin, tmax, cull, cnt)
        if t < math.inf and closer(t, pid, best_t, best_pid):
            best_t, best_pid, best_u, best_v = t, pid, u, v
    return best_t, best_pid, best_u, best_v


@jit(inline="always")
def finish_closest(S, o, d, tmin, tmax, cull, cnt, best_t, best_pid, best_u, best_v):
    """The last step of every closest-hit query: fold in the unbounded primitives, and
    return (t, pid, u, v) with t = inf where nothing was hit."""
    best_t, best_pid, best_u, best_v = closest_unbounded(S, o, d, tmin, tmax, cull, cnt, best_t,
                                                         best_pid, best_u, best_v)
    if best_pid < 0:
        best_t = math.inf
    return best_t, best_pid, best_u, best_v


@jit(inline="always")
def any_unbounded(S, o, d, tmin, tmax, opaque_only, cnt):
    """pid of an unbounded primitive blocking (o, d) in (tmin, tmax), else -1."""
    unb = S[L.S_UNBOUNDED]
    for k in range(unb.shape[0]):
        pid = unb[k]
        if opaque_only and not is_opaque(S, pid):
            continue
        t, _, _ = intersect_prim(S, pid, o, d, tmin, tmax, False, cnt)
        if t < math.inf:
            return pid
    return -1
