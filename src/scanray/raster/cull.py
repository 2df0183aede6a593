"""Back-face culling by the sign of the projected triangle's area (Foley et al. 15.2.4).

In NDC (y up) a triangle whose world normal (v1 - v0) x (v2 - v0) faces the eye is
counter-clockwise; the image's y axis points down, which flips the sign. So with the doubled
signed area in image coordinates

    A = (x1 - x0)(y2 - y0) - (y1 - y0)(x2 - x0),

A < 0 is a front face and A > 0 a back face (v . n >= 0 in the ray tracer's words). The test
runs on the snapped integer coordinates, so it is exact, and the same for a triangle and its
clipped pieces (clipping keeps the winding).
"""

from scanray._jit import jit


@jit
def signed_area(x0, y0, x1, y1, x2, y2):
    """Doubled signed area in snapped image coordinates (int64, exact)."""
    return (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0)


@jit
def is_back_face(area):
    """True for a back face (area > 0 in image coordinates, y down)."""
    return area > 0
