"""The closed-form form factor from a point to a polygon (Lambert 1760; Nusselt's analogue;
Baum, Rushmeier & Winget 1989 use it for the same purpose as here):

    F(x, n -> polygon) = 1/(2 pi) sum_k gamma_k  n . (R_k x R_k+1) / |R_k x R_k+1|

with R_k = v_k - x and gamma_k the angle between R_k and R_k+1; exact for an unoccluded
polygon wholly above the point's tangent plane. The solver uses it where the hemicube is
weakest: receivers next to the shooter, where a point at the shooter's centre sees a
neighbour very differently from the whole patch (two squares meeting at a right angle:
0.14 from the centre of one, 0.20 area to area), and the error does not shrink with the
mesh because the neighbours' geometry is the same at every scale.

The NumPy functions are the reference; the ``_jit`` ones are the solver's, in scalar
arithmetic (tests/radiosity compare them).
"""

from __future__ import annotations

import math

import numpy as np

from scanray._jit import jit


def point_to_triangle(x: np.ndarray, n: np.ndarray, T: np.ndarray) -> np.ndarray:
    """(k,) form factors from points x ((k, 3)) with unit normals n ((k, 3)) to triangles
    T ((k, 9)), unoccluded; each triangle must lie on or above its point's plane."""
    V = T.reshape(-1, 3, 3) - x[:, None, :]
    R = V / np.maximum(np.linalg.norm(V, axis=2, keepdims=True), 1e-300)
    f = np.zeros(len(x))
    for k in range(3):
        a, b = R[:, k], R[:, (k + 1) % 3]
        c = np.cross(a, b)
        s = np.linalg.norm(c, axis=1)
        g = np.arctan2(s, np.einsum("ij,ij->i", a, b))
        f += g * np.einsum("ij,ij->i", n, c) / np.maximum(s, 1e-300)
    return np.abs(f) / (2.0 * np.pi)


def clip_to_front(V: np.ndarray, o: np.ndarray, m: np.ndarray, tol: float) -> np.ndarray:
    """The part of the convex polygon V ((k, 3)) on the front of the plane through o with
    normal m, (v - o) . m >= -tol (Sutherland & Hodgman 1974, one plane): (k', 3), empty
    when none is left; V itself when all of it is."""
    d = (V - o) @ m + tol
    out = []
    for k in range(len(V)):
        a, b, da, db = V[k], V[(k + 1) % len(V)], d[k], d[(k + 1) % len(V)]
        if da >= 0.0:
            out.append(a)
        if (da >= 0.0) != (db >= 0.0):
            out.append(a + da / (da - db) * (b - a))
    return np.array(out, dtype=np.float64).reshape(-1, 3)


def point_to_polygon(x: np.ndarray, n: np.ndarray, V: np.ndarray) -> float:
    """The form factor from the point x with unit normal n to the polygon V ((k, 3)),
    unoccluded, on or above x's plane (the formula of the module docstring)."""
    R = V - x
    R = R / np.maximum(np.linalg.norm(R, axis=1, keepdims=True), 1e-300)
    f = 0.0
    for k in range(len(V)):
        a, b = R[k], R[(k + 1) % len(V)]
        c = np.cross(a, b)
        s = float(np.linalg.norm(c))
        f += math.atan2(s, float(a @ b)) * float(n @ c) / max(s, 1e-300)
    return abs(f) / (2.0 * math.pi)


@jit(inline="always")
def clip_to_front_jit(T, o, m, tol, out):
    """:func:`clip_to_front` of the triangle T ((9,) float64) into ``out`` ((4, 3)
    float64: a plane cuts a triangle into at most 4 corners); returns the corner count."""
    nv = 0
    for k in range(3):
        k1 = (k + 1) % 3
        da = ((T[3 * k] - o[0]) * m[0] + (T[3 * k + 1] - o[1]) * m[1]
              + (T[3 * k + 2] - o[2]) * m[2] + tol)
        db = ((T[3 * k1] - o[0]) * m[0] + (T[3 * k1 + 1] - o[1]) * m[1]
              + (T[3 * k1 + 2] - o[2]) * m[2] + tol)
        if da >= 0.0:
            for i in range(3):
                out[nv, i] = T[3 * k + i]
            nv += 1
        if (da >= 0.0) != (db >= 0.0):
            s = da / (da - db)
            for i in range(3):
                out[nv, i] = T[3 * k + i] + s * (T[3 * k1 + i] - T[3 * k + i])
            nv += 1
    return nv


@jit(inline="always")
def point_to_polygon_jit(x0, x1, x2, n0, n1, n2, V, nv):
    """:func:`point_to_polygon` from the point (x0, x1, x2) with unit normal (n0, n1, n2)
    to the polygon V[:nv] ((k, 3) float64), in scalar arithmetic (no temporaries)."""
    f = 0.0
    if nv < 3:
        return 0.0
    ax, ay, az = V[0, 0] - x0, V[0, 1] - x1, V[0, 2] - x2
    r = 1.0 / max(math.sqrt(ax * ax + ay * ay + az * az), 1e-300)
    fx, fy, fz = ax * r, ay * r, az * r  # the first corner, to close the loop
    ax, ay, az = fx, fy, fz
    for k in range(nv):
        if k + 1 < nv:
            bx, by, bz = V[k + 1, 0] - x0, V[k + 1, 1] - x1, V[k + 1, 2] - x2
            r = 1.0 / max(math.sqrt(bx * bx + by * by + bz * bz), 1e-300)
            bx, by, bz = bx * r, by * r, bz * r
        else:
            bx, by, bz = fx, fy, fz
        cx = ay * bz - az * by
        cy = az * bx - ax * bz
        cz = ax * by - ay * bx
        s = math.sqrt(cx * cx + cy * cy + cz * cz)
        g = math.atan2(s, ax * bx + ay * by + az * bz)
        f += g * (n0 * cx + n1 * cy + n2 * cz) / max(s, 1e-300)
        ax, ay, az = bx, by, bz
    return abs(f) / (2.0 * math.pi)
