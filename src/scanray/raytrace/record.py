"""Row layout of the ray-tree record that ``scanray explain`` reads.

The integrator writes one row per ray it follows (camera, reflected, transmitted, shadow)
into a float64 buffer when that buffer has rows; the render kernel passes an empty one, so
the explain path and the render path are the same code.
"""

REC_KIND = 0  # RAY_*
REC_PARENT = 1  # row of the ray that spawned this one, -1 for the camera ray
REC_DEPTH = 2
REC_ORIGIN = 3  # 3..5
REC_DIR = 6  # 6..8
REC_PID = 9  # primitive hit (-1 miss); for shadow rays: the blocker, -1 none
REC_T = 10
REC_WEIGHT = 11  # 11..13: product of kr / kt factors down the tree
REC_AMBIENT = 14  # 14..16: unweighted local terms at this hit
REC_DIFFUSE = 17  # 17..19
REC_SPECULAR = 20  # 20..22
REC_BACKGROUND = 23  # 23..25: background seen by a ray that missed
REC_STOP = 26  # STOP_*
REC_LIGHT = 27  # shadow rays: light index
REC_TRANSMIT = 28  # 28..30: shadow rays: light let through (1 = unblocked, 0 = blocked)
REC_MAT = 31  # material index at the hit
REC_NORMAL = 32  # 32..34: shading normal, facing the ray
REC_ENTERING = 35  # 1 if the ray entered the surface from outside
REC_KR = 36  # the reflection / transmission factors applied to the children
REC_KT = 37
REC_TIR = 38  # 1 if total internal reflection sent the transmitted share to the reflection
REC_AREA = 39  # shadow rays: 1 when the row stands for all the rays to an area light
REC_EMISSION = 40  # 40..42: the surface's emitted radiance (an emitter seen)
REC_N = 43

RAY_PRIMARY = 0
RAY_REFLECTED = 1
RAY_TRANSMITTED = 2
RAY_SHADOW = 3
RAY_NAMES = ("primary", "reflected", "transmitted", "shadow")

STOP_NONE = 0  # shaded; children (if any) follow
STOP_MAX_DEPTH = 1  # would have spawned rays but max_depth was reached
STOP_WEIGHT = 2  # children cut off: weight below the threshold
STOP_MISS = 3  # left the scene: background
STOP_TIR = 4  # total internal reflection: the transmitted share went to the reflection
STOP_NAMES = ("shaded", "max depth", "weight cut-off", "miss (background)",
              "total internal reflection")
