"""Whitted's local illumination model (Whitted 1980, eq. 1; Foley et al. 16.12), per light:

    diffuse  = kd * C * (L.N) * Il
    specular = ks * (R.V)^n * Il,   R = 2 (L.N) N - L   (Phong's highlight, white)

Ambient ka * C * Ia and the kr / kt terms are added by the caller. Shared by the ray tracer
and the rasteriser so both pipelines compute the same colour from the same inputs.
"""

import math

from scanray._jit import jit
from scanray.scene import layout as L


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


@jit
def metallic_tint(metallic, c, cosa):
    """POV-Ray's ``metallic``: a highlight's colour moves from white toward the surface
    colour C, less so at grazing angles (Bayer's empirical Fresnel curve, POV-Ray 3.7
    core/render/trace.cpp ComputeMetallic)."""
    x = abs(math.acos(min(1.0, max(-1.0, cosa)))) / (0.5 * math.pi)
    f = min(1.0, max(0.0, 0.014567225 / ((x - 1.12) * (x - 1.12)) - 0.011612903))
    k = metallic * (1.0 - f)
    return 1.0 + k * (c[0] - 1.0), 1.0 + k * (c[1] - 1.0), 1.0 + k * (c[2] - 1.0)


@jit(inline="always")
def opacity(M, mi):
    """1 - filter - transmit: the share of a surface's own light (ambient, diffuse) that a
    partly transparent pigment keeps (POV-Ray 3.7's TransColour::Opacity)."""
    return 1.0 - M[mi, L.MAT_FILTER] - M[mi, L.MAT_TRANSMIT]


@jit
def finish_terms(n, v, l, c, M, mi, il):
    """:func:`light_terms` for material row ``mi`` of the table M, with POV-Ray's finish
    (POV-Ray 3.7 reference 3.5.4; trace.cpp ComputeDiffuseColour, ComputePhongColour,
    ComputeSpecularColour) where the material uses it:

        diffuse   = kd (1 - filter - transmit) C (N.L)^brilliance Il
        phong     = ks (R.V)^shininess Il T
        specular  = specular (N.H)^(1/roughness) Il T,   H = (L + V) / |L + V|
        T         = the metallic tint (1 when metallic = 0)

    A material with none of them (MAT_EXT = 0) goes through light_terms unchanged."""
    kd = M[mi, L.MAT_KD]
    ks = M[mi, L.MAT_KS]
    sh = M[mi, L.MAT_SHININESS]
    if M[mi, L.MAT_EXT] == 0.0:
        return light_terms(n, v, l, c, kd, ks, sh, il)
    ndl = n[0] * l[0] + n[1] * l[1] + n[2] * l[2]
    if ndl <= 0.0:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    bri = M[mi, L.MAT_BRILLIANCE]
    kdl = kd * opacity(M, mi) * (ndl if bri == 1.0 else ndl ** bri)
    diff = (kdl * c[0] * il[0], kdl * c[1] * il[1], kdl * c[2] * il[2])
    met = M[mi, L.MAT_METALLIC]
    _, (sr, sg, sb) = light_terms(n, v, l, c, 0.0, ks, sh, il)  # Phong's highlight
    if met > 0.0 and sr + sg + sb > 0.0:
        tint = metallic_tint(met, c, ndl)
        sr *= tint[0]
        sg *= tint[1]
        sb *= tint[2]
    spc = M[mi, L.MAT_SPECULAR]
    if spc > 0.0:
        hx = l[0] + v[0]
        hy = l[1] + v[1]
        hz = l[2] + v[2]
        hl = math.sqrt(hx * hx + hy * hy + hz * hz)
        if hl > 0.0:
            ndh = (n[0] * hx + n[1] * hy + n[2] * hz) / hl
            if ndh > 0.0:
                s = spc * ndh ** (1.0 / M[mi, L.MAT_ROUGHNESS])
                tint = (1.0, 1.0, 1.0)
                if met > 0.0:
                    tint = metallic_tint(met, c, (hx * l[0] + hy * l[1] + hz * l[2]) / hl)
                sr += s * il[0] * tint[0]
                sg += s * il[1] * tint[1]
                sb += s * il[2] * tint[2]
    return diff, (sr, sg, sb)


@jit
def interior_fade(M, mi, depth):
    """POV-Ray's interior fade over ``depth`` units travelled inside (fade colour black):
    1 / (1 + (depth / fade_distance)^fade_power), or exp(-depth / fade_distance) for a power
    of 1000 or more (reference 3.5.9.2); 1 without a fade distance."""
    fd = M[mi, L.MAT_FADE_DIST]
    if fd <= 0.0:
        return 1.0
    fp = M[mi, L.MAT_FADE_POW]
    if fp >= 1000.0:
        return math.exp(-depth / fd)
    return 1.0 / (1.0 + (depth / fd) ** fp)
