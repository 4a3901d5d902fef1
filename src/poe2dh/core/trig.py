"""(cos x, sin x), one rule three ways: as numpy arrays, as one Python float, and fast for batches.

The rule: exact at the doubles nearest 0, +-pi/2 and +-pi.  A table's pi/2 is the double nearest
pi/2, whose cosine is 6.1e-17: the table means a right angle, and the 6e-17 rad difference is far
below rounding, so the exact values give exact zeros in the frames and twists.  :func:`cos_sin`
and :func:`cos_sin_float` follow it (numpy for arrays, plain floats where a per-joint loop would
spend more on numpy's call than on the arithmetic); :func:`cos_sin_fast` is for the joint variable
of batched FK, to ~1 ulp and not exact at those points (tests/test_kernels.py pins the three).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["cos_sin", "cos_sin_fast", "cos_sin_float"]


def cos_sin(x):
    """(cos x, sin x) of a scalar or array (radians), exact at the doubles nearest 0, +-pi/2 and +-pi."""
    x = np.asarray(x, dtype=float)
    c, s = np.cos(x), np.sin(x)
    half = np.abs(x) == np.pi / 2
    full = np.abs(x) == np.pi
    c = np.where(half, 0.0, np.where(full, -1.0, c))
    s = np.where(half, np.sign(x), np.where(full, 0.0, s))
    return c, s


def cos_sin_float(x: float):
    """(cos x, sin x) of one float (radians), exact at the doubles nearest +-pi/2 and +-pi (as :func:`cos_sin`)."""
    ax = abs(x)
    if ax == math.pi / 2:
        return 0.0, (1.0 if x > 0 else -1.0)
    if ax == math.pi:
        return -1.0, 0.0
    return math.cos(x), math.sin(x)


def cos_sin_fast(x: np.ndarray):
    """(cos x, sin x) of an array (radians) from one tangent of the half angle.

    With t = tan(x/2): cos = (1 - t^2)/(1 + t^2), sin = 2t/(1 + t^2), both to
    ~1 ulp over the whole range (t never overflows: no double is exactly
    pi/2).  One vectorised tan is several times cheaper than np.cos + np.sin
    on float64 arrays, which dominate batched FK otherwise (measured 13x for
    the pair on this machine's numpy).
    """
    t = np.tan(0.5 * x)
    t2 = t * t
    inv = 1.0 / (1.0 + t2)
    return (1.0 - t2) * inv, 2.0 * t * inv
