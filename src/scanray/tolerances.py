"""Every epsilon in scanray, each with its reason (no bare ``.001`` anywhere else)."""

#: Relative offset of a secondary ray origin along the geometric normal, scaled by the
#: magnitude of the hit point (pbrt's OffsetRayOrigin idea): large enough to step over the
#: rounding error of the hit point, small enough to stay invisible at any scene scale.
ORIGIN_OFFSET_REL = 1e-9 * 2048
#: Absolute floor for that offset, for hits near the world origin.
ORIGIN_OFFSET_ABS = 1e-7
#: Determinant below which a ray is parallel to a triangle (Moller-Trumbore) or a plane.
PARALLEL_EPS = 1e-14
#: Rays whose accumulated weight (max RGB component) falls below this stop recursing:
#: they could change an 8-bit pixel by less than half a step.
WEIGHT_CUTOFF = 1.0 / 512.0
#: A polygon is planar if every vertex lies within this fraction of its size from the plane.
PLANARITY_REL = 1e-6
#: Degenerate geometry: a triangle whose doubled area is below this fraction of its squared
#: longest edge is a sliver we refuse to intersect (it has no normal).
DEGENERATE_REL = 1e-12
#: Accelerator cells are filled with primitive boxes grown by this fraction of the scene
#: size, so a hit exactly on a cell face is found in either cell.
CELL_PAD_REL = 1e-9

# --- mesh framing -----------------------------------------------------------------------------
#: An automatic floor (``--floor``) lies this fraction of the model's size below its lowest
#: point: a model whose base is flat and exactly on the floor would otherwise be coplanar with
#: it and the two surfaces would fight pixel by pixel; 1e-4 is far below a pixel at any framing.
FLOOR_GAP_REL = 1e-4
