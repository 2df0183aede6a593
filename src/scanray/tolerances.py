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
#: A transform keeps a cylinder, cone or disc circular when it maps two perpendicular radii to
#: perpendicular vectors of equal length within this fraction (rotation matrices built from
#: cos/sin are orthogonal to ~1e-16; anything beyond 1e-9 is a real stretch or shear).
CIRCLE_REL = 1e-9
#: A cylinder's or cone's side accepts hits this fraction of (|o - base|_1 + height + radii)
#: beyond its ends, and its caps this much beyond their radii: 256 ulps, over the few ulps
#: z and rho round by, so a ray through a rim always meets the side or a cap (no pinholes
#: along the rim), and far under the accelerators' box pads (1e-9), whose bounds therefore
#: still hold every hit.
RIM_SLACK_REL = 2.0**-44
#: A polygon is planar if every vertex lies within this fraction of its size from the plane.
PLANARITY_REL = 1e-6
#: Degenerate geometry: a polygon whose doubled area (|Newell normal|) is below this fraction
#: of its squared size has no normal, and the scene loader refuses it (scene/load.py).
DEGENERATE_REL = 1e-12
#: A mesh triangle whose doubled area |e1 x e2| is at most this fraction of |e1| |e2| (the
#: sine of its angle at v0) is never hit: kept in the mesh (its pid, its vertices) but in no
#: accelerator, brute force included (scene/pack.py). Moller-Trumbore's determinant of such
#: a sliver is of the order of its rounding error, so its u, v and t are noise: a sliver
#: far from the origin "hit" rays a thousand units away from it.
FLAT_TRIANGLE_REL = 1e-8
#: The camera's up vector is parallel to the viewing direction (no image plane can be
#: built) when |forward x up| is below this fraction of |forward| |up| (scene/load.py).
CAMERA_PARALLEL_REL = 1e-9
#: Accelerator cells are filled with primitive boxes grown by this fraction of the scene
#: size, so a hit exactly on a cell face is found in either cell.
CELL_PAD_REL = 1e-9
#: BVH node boxes are the primitives' boxes grown by this fraction of the scene's largest
#: coordinate magnitude. The intersection routines round (Moller-Trumbore accepts u = -1e-17
#: as 0, a sphere root lands an ulp off the surface), so a reported hit may lie a few ulps
#: of |o - v0| outside its exact box; the margin keeps such hits inside the box, so the BVH
#: finds every hit brute force finds (rays starting within ~1e6 scene sizes of the scene).
BVH_PAD_REL = 1e-9
#: Slab exits are computed with the inverse direction scaled by 1 + 2 gamma(4) (Ize 2013,
#: "Robust BVH Ray Traversal", JCGT 2(2), where the exit itself is scaled by 1 + 2 gamma(3)):
#: the rounding of (bound - o) * inv, which puts a computed entry at most (1 + u)^3 above the
#: exact one, and that of the scaling, which puts the exit at most (1 - u)^4 below, can then
#: never cut off a ray that exactly grazes a box. Scaling the inverse once a ray keeps the
#: widening off each node visit's chain of dependent operations.
SLAB_ROBUST = 2.0 * (4 * 2.0**-53) / (1.0 - 4 * 2.0**-53)
#: Bounding spheres (accel ``bsphere``) are grown, in the ray test, by this fraction of
#: (radius + distance from the ray origin to the centre): it covers the rounding of the
#: ray-sphere test (errors ~ eps |c - o|) and hits that the primitive routine reports a few
#: ulps outside the primitive, so the bound never rejects a hit brute force finds.
BSPHERE_PAD_REL = 1e-9
#: Welzl's smallest enclosing circle (geometry/bsphere.py) counts a point as inside when its
#: squared distance is within this fraction of r^2: rounding of the circle through three
#: points must not make its own defining points look outside and re-trigger a rebuild.
CIRCLE_SLACK_REL = 1e-12
#: Checker cells are offset by this fraction of a square (shading/pattern.py), so a floor at
#: exactly y = 0 whose hit points round to +-1e-17 does not flip parity pixel by pixel
#: (speckle).
CHECKER_BIAS = 1e-7

# --- rasteriser -----------------------------------------------------------------------------
#: Planes are drawn as squares of this many scene sizes on a side (then clipped): at 1e4 the
#: quad's far edge lies within a pixel of the horizon for eye heights down to 1e-4 scene sizes
#: at 4k resolution, so the plane looks infinite, like the ray tracer's.
RASTER_PLANE_EXTENT = 1e4
#: The camera's near plane, as a fraction of the scene size (eye included). Depth is stored as
#: float32 1/w (reversed, see raster/rasterize.py), whose relative precision does not depend on
#: the near plane, so it can sit this close; it only hides geometry nearer than this to the eye.
RASTER_NEAR_REL = 1e-6
#: Sub-pixel precision of the scan converter: vertices snap to 1/256 pixel (8 bits), so
#: edge functions are exact int64 products and shared edges are watertight.
RASTER_SUBPIXEL_BITS = 8
#: Shadow-map slope bias uses tan(angle to the light) clamped here (grazing light, cos < 0.05):
#: beyond it the bias would push the shadow off its caster (peter-panning).
SHADOW_MAX_SLOPE = 20.0
#: Cross-checks of raster against ray-traced depth: relative difference allowed, from the
#: icosphere's sagitta (2e-4 r at level 5) and float32 depth (6e-8), with margin.
RASTER_DEPTH_REL = 2e-3
#: Sphere level of detail: a sphere's icosphere is the coarsest whose sagitta, seen from the
#: eye at the sphere's nearest point, is under this many pixels. A quarter pixel keeps the
#: faceted silhouette within a quarter pixel of the round one, under the half-pixel that
#: one sample per pixel resolves (shading normals are the sphere's own, interpolated), while
#: a sphere a few pixels wide gets level 0-1.
RASTER_LOD_PIXELS = 0.25

# --- mesh framing -----------------------------------------------------------------------------
#: An automatic floor (``--floor``) lies this fraction of the model's size below its lowest
#: point: a model whose base is flat and exactly on the floor would otherwise be coplanar with
#: it and the two surfaces would fight pixel by pixel; 1e-4 is far below a pixel at any framing.
FLOOR_GAP_REL = 1e-4
