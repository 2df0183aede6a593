"""Ray-primitive intersection routines: small jitted functions over tuples and array rows.

Each returns the ray parameter ``t`` of the nearest hit in the open interval
``(tmin, tmax)``, or ``inf`` when there is none (phase one of a two-phase hit, as in pbrt:
the normal and the rest are computed once, for the winner only).
"""
