"""Plain-float kernels for per-joint loops: 3-vectors, and frames as their top 3x4 rows.

A loop over joints spends microseconds per numpy call on 3-vectors and 4x4
matrices; these do the same arithmetic on Python floats, each operation
rounded once (the same error order as numpy's, not always its last bit).
"""

from __future__ import annotations

import math

from poe2dh.core.trig import cos_sin_float


def dot3(a0: float, a1: float, a2: float, b0: float, b1: float, b2: float) -> float:
    """a . b of two 3-vectors."""
    return a0 * b0 + a1 * b1 + a2 * b2


def norm3(a0: float, a1: float, a2: float) -> float:
    """|a| of a 3-vector (sqrt of a . a)."""
    return math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)


def cross3(a0, a1, a2, b0, b1, b2):
    """a x b, as ``np.cross`` (each component a product difference)."""
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


#: The identity frame as its top 3x4 rows (the layout of :func:`mul_dh`, :func:`mul_rows`, :func:`inv_rows`).
IDENTITY = ((1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, 1.0, 0.0))


def inv_apply(F, x):
    """(w, v) = Ad(F^-1) x, with F^-1 = [[R^T, -R^T p], [0, 1]] (as ``lie.adjoint_apply(lie.inv(F), x)``)."""
    (r00, r01, r02, p0), (r10, r11, r12, p1), (r20, r21, r22, p2) = F
    # Sums start from +0, so an exact zero is never -0.0 (whose atan2 would be -pi, not pi).
    q0 = -((0.0 + r00 * p0 + r10 * p1) + r20 * p2)
    q1 = -((0.0 + r01 * p0 + r11 * p1) + r21 * p2)
    q2 = -((0.0 + r02 * p0 + r12 * p1) + r22 * p2)
    x0, x1, x2, x3, x4, x5 = x
    w0 = (0.0 + r00 * x0 + r20 * x2) + r10 * x1
    w1 = (0.0 + r01 * x0 + r21 * x2) + r11 * x1
    w2 = (0.0 + r02 * x0 + r22 * x2) + r12 * x1
    v0 = ((0.0 + r00 * x3 + r20 * x5) + r10 * x4) + (q1 * w2 - q2 * w1)  # + q x w
    v1 = ((0.0 + r01 * x3 + r21 * x5) + r11 * x4) + (q2 * w0 - q0 * w2)
    v2 = ((0.0 + r02 * x3 + r22 * x5) + r12 * x4) + (q0 * w1 - q1 * w0)
    return (w0, w1, w2), (v0, v1, v2)


def mul_rows(F, B):
    """Top 3x4 of [F; 0 0 0 1] @ [B; 0 0 0 1], both given as their top 3x4 rows."""
    (b00, b01, b02, b03), (b10, b11, b12, b13), (b20, b21, b22, b23) = B
    # Each sum starts from +0 (as a BLAS product does), so an exact zero is never -0.0.
    return tuple((0.0 + f0 * b00 + f1 * b10 + f2 * b20, 0.0 + f0 * b01 + f1 * b11 + f2 * b21,
                  0.0 + f0 * b02 + f1 * b12 + f2 * b22, 0.0 + f0 * b03 + f1 * b13 + f2 * b23 + f3)
                 for f0, f1, f2, f3 in F)


def mul_dh(F, theta, d, alpha, a):
    """Top 3x4 of F @ dh_matrix(theta, d, alpha, a), F as its top 3x4 rows: Rz, Tz, Rx, Tx applied to F's columns.

    ``mul_dh(IDENTITY, ...)`` is the step itself (``dh_matrix``'s top rows); :func:`poe2dh.core._soa.mul_dh`
    is the same product on batches (tests/test_kernels.py pins them entry for entry).
    """
    ct, st = cos_sin_float(theta)
    ca, sa = cos_sin_float(alpha)
    (f00, f01, f02, f03), (f10, f11, f12, f13), (f20, f21, f22, f23) = F
    # Sums start from +0, so an exact zero is never -0.0 (written out: this runs once per joint).
    x0, x1, x2 = 0.0 + ct * f00 + st * f01, 0.0 + ct * f10 + st * f11, 0.0 + ct * f20 + st * f21
    y0, y1, y2 = 0.0 + ct * f01 - st * f00, 0.0 + ct * f11 - st * f10, 0.0 + ct * f21 - st * f20
    return ((x0, 0.0 + ca * y0 + sa * f02, 0.0 + ca * f02 - sa * y0, f03 + d * f02 + a * x0),
            (x1, 0.0 + ca * y1 + sa * f12, 0.0 + ca * f12 - sa * y1, f13 + d * f12 + a * x1),
            (x2, 0.0 + ca * y2 + sa * f22, 0.0 + ca * f22 - sa * y2, f23 + d * f22 + a * x2))


def inv_rows(F):
    """Top 3x4 of ``lie.inv(F)``."""
    (r00, r01, r02, p0), (r10, r11, r12, p1), (r20, r21, r22, p2) = F
    return ((r00, r10, r20, -((0.0 + r00 * p0 + r10 * p1) + r20 * p2)),
            (r01, r11, r21, -((0.0 + r01 * p0 + r11 * p1) + r21 * p2)),
            (r02, r12, r22, -((0.0 + r02 * p0 + r12 * p1) + r22 * p2)))
