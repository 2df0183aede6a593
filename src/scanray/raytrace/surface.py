"""Phase two of a hit: position, geometric and shading normals and uv, for the winner only."""

from scanray._jit import jit
from scanray.geometry.aabb import box_normal
from scanray.geometry.cone import cone_row_surface
from scanray.geometry.cylinder import cylinder_surface
from scanray.geometry.disc import disc_surface
from scanray.geometry.vec import cross, dot, madd, normalize, sub
from scanray.scene import layout as L


@jit(inline="always")
def surface_at(S, pid, o, d, t, u, v):
    """(p, ng, ns, uv) at the hit: point, geometric normal (outward / as wound), shading
    normal and texture coordinates. Normals are unit and not yet flipped toward the ray."""
    kind = S[L.S_PRIM_KIND][pid]
    ref = S[L.S_PRIM_REF][pid]
    p = madd(o, d, t)
    uv = (0.0, 0.0)
    if kind == L.SPHERE:
        s = S[L.S_SPH]
        ng = normalize(sub(p, (s[ref, 0], s[ref, 1], s[ref, 2])))
        ns = ng
    elif kind == L.PLANE:
        pl = S[L.S_PLN]
        ng = (pl[ref, 3], pl[ref, 4], pl[ref, 5])
        ns = ng
    elif kind == L.TRIANGLE:
        tri = S[L.S_TRI]
        v0 = (tri[ref, 0], tri[ref, 1], tri[ref, 2])
        e1 = sub((tri[ref, 3], tri[ref, 4], tri[ref, 5]), v0)
        e2 = sub((tri[ref, 6], tri[ref, 7], tri[ref, 8]), v0)
        ng = normalize(cross(e1, e2))
        ns = ng
        w = 1.0 - u - v
        flags = S[L.S_PRIM_FLAGS][pid]
        if (flags & L.FLAG_SMOOTH) != 0:
            tn = S[L.S_TRI_NORMALS]
            n = (w * tn[ref, 0] + u * tn[ref, 3] + v * tn[ref, 6],
                 w * tn[ref, 1] + u * tn[ref, 4] + v * tn[ref, 7],
                 w * tn[ref, 2] + u * tn[ref, 5] + v * tn[ref, 8])
            if dot(n, n) > 0.0:
                ns = normalize(n)
                # keep the shading normal on the geometric normal's side
                if dot(ns, ng) < 0.0:
                    ns = (-ns[0], -ns[1], -ns[2])
        if (flags & L.FLAG_UV) != 0:
            tu = S[L.S_TRI_UV]
            uv = (w * tu[ref, 0] + u * tu[ref, 2] + v * tu[ref, 4],
                  w * tu[ref, 1] + u * tu[ref, 3] + v * tu[ref, 5])
    elif kind == L.POLYGON:
        pp = S[L.S_POLY_PLANE]
        ng = (pp[ref, 0], pp[ref, 1], pp[ref, 2])
        ns = ng
    elif kind == L.CYLINDER:
        ng, uv = cylinder_surface(S[L.S_CYL], ref, p, u)  # u: the part hit
        ns = ng
    elif kind == L.CONE:
        ng, uv = cone_row_surface(S[L.S_CONE], ref, p, u)
        ns = ng
    elif kind == L.DISC:
        ng, uv = disc_surface(S[L.S_DISC], ref, p)
        ns = ng
    else:
        ng = box_normal(S[L.S_BOX], ref, p)
        ns = ng
    return p, ng, ns, uv
