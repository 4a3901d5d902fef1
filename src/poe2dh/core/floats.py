"""Plain-float kernels for per-joint loops.

A loop over joints spends microseconds per numpy call on 3-vectors and 4x4
matrices; these do the same arithmetic on Python floats, each operation
rounded once (the same error order as numpy's, not always its last bit).
"""

from __future__ import annotations

import math


def dot3(a0: float, a1: float, a2: float, b0: float, b1: float, b2: float) -> float:
    """a . b of two 3-vectors."""
    return a0 * b0 + a1 * b1 + a2 * b2


def norm3(a0: float, a1: float, a2: float) -> float:
    """|a| of a 3-vector (sqrt of a . a)."""
    return math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)


def cross3(a0, a1, a2, b0, b1, b2):
    """a x b, as ``np.cross`` (each component a product difference)."""
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


def cos_sin(x: float):
    """(cos x, sin x) of one float, exact at the doubles nearest +-pi/2 and +-pi (as ``dh.cos_sin``)."""
    ax = abs(x)
    if ax == math.pi / 2:
        return 0.0, (1.0 if x > 0 else -1.0)
    if ax == math.pi:
        return -1.0, 0.0
    return math.cos(x), math.sin(x)
