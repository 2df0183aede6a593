"""3-vectors as tuples of floats: Numba keeps them in registers, no allocation."""

import math

from scanray._jit import jit


@jit
def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@jit
def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@jit
def mul(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


@jit
def hadamard(a, b):
    return (a[0] * b[0], a[1] * b[1], a[2] * b[2])


@jit
def madd(a, b, s):
    """a + b*s, the ray point o + t*d."""
    return (a[0] + b[0] * s, a[1] + b[1] * s, a[2] + b[2] * s)


@jit
def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@jit
def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@jit
def length(a):
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


@jit
def normalize(a):
    n = math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
    if n == 0.0:
        return a
    inv = 1.0 / n
    return (a[0] * inv, a[1] * inv, a[2] * inv)


@jit
def row3(arr, i, k):
    """Row ``i`` of a 2-D array, columns k..k+2, as a tuple."""
    return (arr[i, k], arr[i, k + 1], arr[i, k + 2])
