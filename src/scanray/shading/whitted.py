"""Whitted's local illumination model (Whitted 1980, eq. 1; Foley et al. 16.12), per light:

    diffuse  = kd * C * (L.N) * Il
    specular = ks * (R.V)^n * Il,   R = 2 (L.N) N - L   (Phong's highlight, white)

Ambient ka * C * Ia and the kr / kt terms are added by the caller. Shared by the ray tracer
and the rasteriser so both pipelines compute the same colour from the same inputs.
"""

from scanray._jit import jit


@jit
def light_terms(n, v, l, c, kd, ks, shininess, il):
    """(diffuse rgb, specular rgb) for unit normal n, unit view vector v (surface to eye),
    unit light vector l (surface to light), colour c and light colour il (already
    multiplied by its shadow transmittance). Zero when the light is behind the surface."""
    ndl = n[0] * l[0] + n[1] * l[1] + n[2] * l[2]
    if ndl <= 0.0:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    kdl = kd * ndl
    diff = (kdl * c[0] * il[0], kdl * c[1] * il[1], kdl * c[2] * il[2])
    spec = (0.0, 0.0, 0.0)
    if ks > 0.0:
        rx = 2.0 * ndl * n[0] - l[0]
        ry = 2.0 * ndl * n[1] - l[1]
        rz = 2.0 * ndl * n[2] - l[2]
        rdv = rx * v[0] + ry * v[1] + rz * v[2]
        if rdv > 0.0:
            s = ks * rdv ** shininess
            spec = (s * il[0], s * il[1], s * il[2])
    return diff, spec
