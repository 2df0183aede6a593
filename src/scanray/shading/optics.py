"""Mirror reflection and Snell refraction (Whitted 1980; pbrt-v4 section 9.3)."""

import math

from scanray._jit import jit


@jit
def reflect(d, n):
    """R = D - 2 (D.N) N: the mirror direction of incoming direction d about normal n."""
    k = 2.0 * (d[0] * n[0] + d[1] * n[1] + d[2] * n[2])
    return (d[0] - k * n[0], d[1] - k * n[1], d[2] - k * n[2])


@jit
def refract(d, n, eta):
    """Transmitted direction of unit d through a surface with unit normal n facing d
    (d.n <= 0), eta = n1 / n2. Returns (ok, t); ok is False on total internal reflection.

    Snell: n1 sin(i) = n2 sin(t); T = eta D + (eta cos i - cos t) N,
    cos t = sqrt(1 - eta^2 (1 - cos^2 i)); no real cos t means TIR.
    """
    cosi = -(d[0] * n[0] + d[1] * n[1] + d[2] * n[2])
    k = 1.0 - eta * eta * (1.0 - cosi * cosi)
    if k < 0.0:
        return False, (0.0, 0.0, 0.0)
    c = eta * cosi - math.sqrt(k)
    t = (eta * d[0] + c * n[0], eta * d[1] + c * n[1], eta * d[2] + c * n[2])
    ln = math.sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2])
    return True, (t[0] / ln, t[1] / ln, t[2] / ln)
