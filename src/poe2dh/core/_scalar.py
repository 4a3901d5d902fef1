"""Plain-float kernels for per-joint loops, rounding as numpy's small-array calls do.

A loop over joints spends microseconds per numpy call on 3-vectors and 4x4
matrices; these do the same arithmetic on Python floats.  numpy's ``x @ y``
on float64 (vector dot, matrix product) goes to BLAS, which accumulates each
entry with fused multiply-adds in index order; ``fma`` below is that
correctly rounded a*b + c, so ``dot3`` and ``matmul4`` round exactly like
them and the loops' results do not change.  Elementwise numpy arithmetic
(``np.cross``, ``einsum`` of a 3x3 by a 3-vector) rounds each operation and
is written out operation by operation in the callers.
"""

from __future__ import annotations

import math


_SPLIT = 134217729.0  # 2^27 + 1: Veltkamp's split of a double into two 26-bit halves


_TWO53 = 9007199254740992.0


_INF = math.inf


def fma(a: float, b: float, c: float) -> float:
    """a * b + c rounded once (to nearest), for finite a, b, c away from overflow and underflow.

    The product is split exactly into p + e (Dekker), p + c into s + t
    (Knuth's two-sum); then RN(s + RO(t + e)) is the correctly rounded sum of
    the three (Boldo and Melquiond's rounding-to-odd theorem), RO being
    rounding to odd: the inexact t + e moved to its odd-mantissa neighbour.
    """
    p = a * b
    s = p + c
    x = _SPLIT * a
    ah = x - (x - a)
    al = a - ah
    x = _SPLIT * b
    bh = x - (x - b)
    bl = b - bh
    e = ((ah * bh - p) + ah * bl + al * bh) + al * bl
    if e == 0.0:  # exact product (a or b 0, +-1, a power of 2, few-bit mantissas)
        return s
    z = s - p
    t = (p - (s - z)) + (c - z)
    u = t + e
    z = u - t
    r = (t - (u - z)) + (e - z)
    if r != 0.0 and not int(math.frexp(u)[0] * _TWO53) & 1:
        u = math.nextafter(u, _INF if r > 0.0 else -_INF)
    return s + u


def dot3(a0: float, a1: float, a2: float, b0: float, b1: float, b2: float) -> float:
    """a . b of two 3-vectors, as numpy's float64 ``a @ b``: fused multiply-adds in index order."""
    return fma(a2, b2, fma(a1, b1, a0 * b0))


def norm3(a0: float, a1: float, a2: float) -> float:
    """|a|, as ``np.linalg.norm`` of a float64 3-vector (sqrt of ``a @ a``)."""
    return math.sqrt(fma(a2, a2, fma(a1, a1, a0 * a0)))


def cross3(a0, a1, a2, b0, b1, b2):
    """a x b, as ``np.cross`` (each component a product difference, two roundings)."""
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


def cos_sin(x: float):
    """(cos x, sin x) of one float, exact at the doubles nearest +-pi/2 and +-pi (as ``dh.cos_sin``)."""
    ax = abs(x)
    if ax == math.pi / 2:
        return 0.0, (1.0 if x > 0 else -1.0)
    if ax == math.pi:
        return -1.0, 0.0
    return math.cos(x), math.sin(x)
