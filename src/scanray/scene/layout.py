"""Column layout of the packed scene arrays, shared by the packer and every kernel.

The packed scene reaches kernels as one tuple ``S`` of arrays, indexed by the ``S_*``
constants below. Every primitive has a global id ``pid``; ``S[S_PRIM_KIND][pid]`` says which
kind-specific table holds it and ``S[S_PRIM_REF][pid]`` its row there.
"""

# primitive kinds
SPHERE = 0
PLANE = 1
TRIANGLE = 2
POLYGON = 3
BOX = 4
CYLINDER = 5
CONE = 6
DISC = 7
KIND_NAMES = ("sphere", "plane", "triangle", "polygon", "box", "cylinder", "cone", "disc")

# positions in the scene tuple S
S_SPH = 0  # (ns, 4) float64: centre xyz, radius
S_PLN = 1  # (np, 6) float64: point xyz, unit normal xyz
S_TRI = 2  # (nt, 3) int32: rows of S_VERTS holding v0, v1, v2 (indexed, not copied)
S_POLY_VERTS = 3  # (nv, 3) float64
S_POLY_INFO = 4  # (npoly, 2) int64: first vertex, vertex count
S_POLY_PLANE = 5  # (npoly, 4) float64: unit normal, offset w (n.x = w)
S_BOX = 6  # (nb, 6) float64: min xyz, max xyz
S_PRIM_KIND = 7  # (n,) int8
S_PRIM_REF = 8  # (n,) int32: row in the kind's table
S_PRIM_MAT = 9  # (n,) int32: row in S_MAT
S_PRIM_OBJ = 10  # (n,) int32: index of the scene object it came from
S_PRIM_FLAGS = 11  # (n,) int8: FLAG_* bits
S_UNBOUNDED = 12  # (nu,) int32: pids of planes, tested by every accelerator outside its tree
S_BOUNDED = 13  # (nbnd,) int32: pids that accelerators organise
S_MAT = 14  # (nm, MAT_N) float64
S_LIGHTS = 15  # (nl, LIGHT_N) float64
S_TRI_NORMALS = 16  # (nvn, 3) float64: per-vertex shading normals of smooth meshes only;
#                     vertex row r has its normal at row r + S_OBJ_ATTR[obj, 0] (FLAG_SMOOTH)
S_TRI_UV = 17  # (nvu, 2) float64: per-vertex uv of meshes that have them, row
#                r + S_OBJ_ATTR[obj, 1] (FLAG_UV)
S_TEX_INFO = 18  # (ntex, 4) int64: first texel, width, height, wrap (0 repeat, 1 clamp)
S_TEX_TEXELS = 19  # (ntexels, 3) float64: linear RGB, rows top to bottom
S_CYL = 20  # (ncyl, CYL_N) float64, columns CYL_*
S_CONE = 21  # (ncone, CONE_N) float64, columns CONE_*
S_DISC = 22  # (ndisc, DISC_N) float64, columns DISC_*
S_VERTS = 23  # (nv, 3) float64: mesh vertex positions (each vertex once, shared by faces)
S_OBJ_ATTR = 24  # (nobj, 2) int64: offset from a vertex row to its normal row, to its uv row
S_EMIT = 25  # (nt, EMIT_N) float64: the emitters' triangles (shading/emitters.py)
S_EMITTERS = 26  # (ne, EMITTERS_N) float64: one row an emitter (shading/emitters.py)
S_RAD_TRI = 27  # (ne, RAD_N) float64: radiosity elements the ray tracer looks up
#                (radiosity/hybrid.py; empty unless --indirect radiosity)
S_RAD_VL = 28  # (ne, 9) float64: their corners' reflected radiance
S_RAD_GRID = 29  # (8,) float64: the lookup grid's origin, 1 / cell, nx, ny, nz, tolerance
S_RAD_CELLS = 30  # (ncells + 1,) int64: CSR offsets into S_RAD_ITEMS
S_RAD_ITEMS = 31  # (m,) int32: element indices by cell
S_SKY = 32  # (nsky, SKY_N) float64: the sky's layers, rows SKY_* below; empty: a constant
#             background
S_N = 33

# primitive flags
FLAG_CLOSED = 1  # part of a closed surface: back faces may be culled for primary rays
FLAG_SMOOTH = 2  # triangle with interpolated shading normals
FLAG_UV = 4  # triangle with texture coordinates

# cylinder columns: the side r = radius about the axis for 0 <= z <= height (z measured from
# base along the unit axis), closed by two discs when capped; REF is a unit vector
# perpendicular to the axis where the azimuth phi (texture u) is 0
CYL_BASE = 0  # 0..2
CYL_AXIS = 3  # 3..5, unit, base -> cap
CYL_HEIGHT = 6
CYL_RADIUS = 7
CYL_REF = 8  # 8..10
CYL_CAPPED = 11  # 1.0 capped (a closed solid), 0.0 open
CYL_N = 12
# cone columns: radius R0 at the base (z = 0) to R1 at the cap (z = height), either may be 0
CONE_BASE = 0  # 0..2
CONE_AXIS = 3  # 3..5, unit, base -> cap
CONE_HEIGHT = 6
CONE_R0 = 7
CONE_R1 = 8
CONE_REF = 9  # 9..11
CONE_CAPPED = 12
CONE_N = 13
# disc columns: the points of the plane through CENTER with HOLE <= distance <= RADIUS
DISC_CENTER = 0  # 0..2
DISC_NORMAL = 3  # 3..5, unit
DISC_RADIUS = 6
DISC_HOLE = 7
DISC_REF = 8  # 8..10
DISC_N = 11
# emitter triangle columns (S_EMIT): a triangle v0 + a e1 + b e2, its unit normal and the
# emitter's cumulative area up to and including it, as a fraction of the emitter's area
EMIT_V0 = 0  # 0..2
EMIT_E1 = 3  # 3..5
EMIT_E2 = 6  # 6..8
EMIT_NORMAL = 9  # 9..11
EMIT_CDF = 12
EMIT_N = 13
# emitter columns (S_EMITTERS)
EMITTER_FIRST = 0  # first row in S_EMIT
EMITTER_COUNT = 1  # rows in S_EMIT (0 for a sphere)
EMITTER_AREA = 2
EMITTER_RADIANCE = 3  # 3..5 Le, linear RGB
EMITTER_TWO_SIDED = 6  # 1: emits from both sides
EMITTER_SPHERE = 7  # 1: an analytic sphere, centre and radius below
EMITTER_CENTER = 8  # 8..10
EMITTER_RADIUS = 11
EMITTER_OBJ = 12  # the scene object it is
EMITTER_CENTROID = 13  # 13..15 area-weighted centre (the rasteriser's point light)
EMITTER_MEAN_NORMAL = 16  # 16..18 area-weighted normal (zero for closed or two-sided)
EMITTERS_N = 19
# radiosity element columns (S_RAD_TRI)
RAD_V0 = 0  # 0..2
RAD_E1 = 3  # 3..5
RAD_E2 = 6  # 6..8
RAD_NORMAL = 9  # 9..11, unit, the lit side
RAD_EDGE = 12  # longest edge
RAD_N = 13
# which part of a cylinder or cone a hit is on: phase one returns it as u, surface_at reads it
PART_SIDE = 0
PART_BASE = 1  # the disc closing the base end (normal -axis)
PART_CAP = 2  # the disc closing the cap end (normal +axis)

# sky rows (shading/sky.py): each layer, top layer first, is one header row followed by
# its colour map's entries, one a row; the value of direction d is v = G . d + OFFSET
SKY_G = 0  # header: 0..2, gradient in world space (its length is the frequency)
SKY_OFFSET = 3  # header
SKY_COUNT = 4  # header: colour map entries that follow (>= 1)
SKY_VALUE = 0  # entry: the map's value, ascending
SKY_COLOR = 1  # entry: 1..3 linear RGB
SKY_FILTER = 4  # entry: light of the layers below let through, tinted by the colour
SKY_TRANSMIT = 5  # entry: ... untinted
SKY_N = 6

# material columns
MAT_COLOR = 0  # 0..2
MAT_COLOR2 = 3  # 3..5
MAT_PATTERN = 6  # PATTERN_*
MAT_SCALE = 7
MAT_KA = 8
MAT_KD = 9
MAT_KS = 10
MAT_SHININESS = 11
MAT_KR = 12
MAT_KT = 13
MAT_IOR = 14
MAT_TEXTURE = 15  # row in S_TEX_INFO, -1 for none
MAT_TWO_SIDED = 16
# POV-Ray's finish and pigment semantics (docs/scene-format.md, "materials"); a material
# that uses none of them (MAT_EXT = 0) is shaded by the classic Whitted code, unchanged
MAT_FILTER = 17  # transmitted light tinted by the colour: (filter * C + transmit)
MAT_TRANSMIT = 18  # transmitted light untinted; local terms scale by 1 - filter - transmit
MAT_SPECULAR = 19  # POV-Ray's highlight: specular * (N.H)^(1 / roughness)
MAT_ROUGHNESS = 20
MAT_BRILLIANCE = 21  # diffuse (N.L)^brilliance
MAT_METALLIC = 22  # highlights tinted by the surface colour
MAT_FADE_DIST = 23  # interior attenuation 1 / (1 + (d / fade_distance)^fade_power)
MAT_FADE_POW = 24
MAT_PASSES = 25  # 1 when shadow rays pass the surface (kt, filter, transmit or no shadow)
MAT_CASTS = 26  # 0: casts no shadow at all (POV-Ray's no_shadow)
MAT_EXT = 27  # 1 when any of MAT_FILTER .. MAT_METALLIC differs from its default
MAT_PATTERN_XF = 28  # 1: the pattern is read at MAT_PXF (3x4, pattern from world) @ p
MAT_PXF = 29  # 29..40, row-major 3x4
MAT_EMISSION = 41  # 41..43 emitted radiance, linear RGB
MAT_N = 44
PATTERN_SOLID = 0
PATTERN_CHECKER = 1
PATTERN_TEXTURE = 2

# light columns
LIGHT_KIND = 0  # LIGHT_POINT | LIGHT_DIRECTIONAL
LIGHT_POS = 1  # 1..3
LIGHT_DIR = 4  # 4..6, unit, the way the light travels
LIGHT_COLOR = 7  # 7..9
LIGHT_FALLOFF = 10  # 0 none, 1 inverse square
LIGHT_SHADOWLESS = 11  # 1: no shadow rays, the light reaches every facing point
LIGHT_FADE_DIST = 12  # > 0: POV-Ray's 2 / (1 + (d / fade_distance)^fade_power)
LIGHT_FADE_POW = 13
LIGHT_NO_HIGHLIGHTS = 14  # 1: diffuse only (POV-Ray's shadowless "fill" lights)
LIGHT_LOBE = 15  # 1: a point light shining as cos(angle to LIGHT_DIR) (an emitter's stand-in)
LIGHT_SPOT = 16  # 1: a spot light aimed along LIGHT_DIR (POV-Ray's spotlight)
LIGHT_SPOT_COS_RADIUS = 17  # cos of the half-angle of full light
LIGHT_SPOT_COS_FALLOFF = 18  # cos of the half-angle past which there is none
LIGHT_SPOT_TIGHTNESS = 19
LIGHT_AREA_U = 20  # 20..22 an area light's first axis (the whole side)
LIGHT_AREA_V = 23  # 23..25 its second axis
LIGHT_AREA_NU = 26  # lights along the first axis (1: not an area light)
LIGHT_AREA_NV = 27
LIGHT_AREA_JITTER = 28  # 1: each light at a random point of its cell
LIGHT_AREA_ILLUM = 29  # 1: each light shades from where it is; 0: all from the centre
#                        (POV-Ray's default: the area only softens the shadow)
LIGHT_N = 30
LIGHT_POINT = 0
LIGHT_DIRECTIONAL = 1
