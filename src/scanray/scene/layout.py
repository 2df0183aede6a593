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
KIND_NAMES = ("sphere", "plane", "triangle", "polygon", "box")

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
S_VERTS = 20  # (nv, 3) float64: mesh vertex positions (each vertex once, shared by faces)
S_OBJ_ATTR = 21  # (nobj, 2) int64: offset from a vertex row to its normal row, to its uv row
S_N = 22

# primitive flags
FLAG_CLOSED = 1  # part of a closed surface: back faces may be culled for primary rays
FLAG_SMOOTH = 2  # triangle with interpolated shading normals
FLAG_UV = 4  # triangle with texture coordinates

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
MAT_N = 17
PATTERN_SOLID = 0
PATTERN_CHECKER = 1
PATTERN_TEXTURE = 2

# light columns
LIGHT_KIND = 0  # LIGHT_POINT | LIGHT_DIRECTIONAL
LIGHT_POS = 1  # 1..3
LIGHT_DIR = 4  # 4..6, unit, the way the light travels
LIGHT_COLOR = 7  # 7..9
LIGHT_FALLOFF = 10  # 0 none, 1 inverse square
LIGHT_N = 11
LIGHT_POINT = 0
LIGHT_DIRECTIONAL = 1
