"""The closed-form form factor from a point to a polygon (Lambert 1760; Nusselt's analogue;
Baum, Rushmeier & Winget 1989 use it for the same purpose as here):

    F(x, n -> polygon) = 1/(2 pi) sum_k gamma_k  n . (R_k x R_k+1) / |R_k x R_k+1|

with R_k = v_k - x and gamma_k the angle between R_k and R_k+1; exact for an unoccluded
polygon wholly above the point's tangent plane. The solver uses it where the hemicube is
weakest: receivers next to the shooter, where a point at the shooter's centre sees a
neighbour very differently from the whole patch (two squares meeting at a right angle:
0.14 from the centre of one, 0.20 area to area), and the error does not shrink with the
mesh because the neighbours' geometry is the same at every scale.
"""

from __future__ import annotations

import numpy as np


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
