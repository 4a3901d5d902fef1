"""Structure-of-arrays rigid transforms for batched forward kinematics.

A frame is a list of 12 entries ``[r00, r01, r02, r10, ..., r22, p0, p1, p2]``,
each a scalar or a length-N array.  Updating column by column touches N
contiguous doubles per operation, which beats chained (N, 3, 3) matmuls
(measured: ~2x Pinocchio's per-call loop, where the matmuls only match it).
"""

from __future__ import annotations

import numpy as np

from poe2dh.core.trig import cos_sin, cos_sin_fast


def from_matrix(T: np.ndarray) -> list:
    """4x4 constant -> SoA frame of Python floats (broadcast on first use)."""
    return [float(x) for x in T[:3, :3].ravel()] + [float(x) for x in T[:3, 3]]


def to_matrix(F: list, N: int) -> np.ndarray:
    """SoA frame -> (N, 4, 4) array."""
    out = np.zeros((N, 4, 4))
    for k in range(9):
        out[:, k // 3, k % 3] = F[k]
    for k in range(3):
        out[:, k, 3] = F[9 + k]
    out[:, 3, 3] = 1.0
    return out


def mul_const(F: list, T: np.ndarray) -> list:
    """F @ T for a constant 4x4 T."""
    R = [F[0:3], F[3:6], F[6:9]]
    p = F[9:12]
    out = [None] * 12
    for i in range(3):
        for j in range(3):
            out[3 * i + j] = R[i][0] * T[0, j] + R[i][1] * T[1, j] + R[i][2] * T[2, j]
        out[9 + i] = R[i][0] * T[0, 3] + R[i][1] * T[1, 3] + R[i][2] * T[2, 3] + p[i]
    return out


def mul_dh(F: list, ct, st, d, calpha: float, salpha: float, a: float, b: float = 0.0) -> list:
    """F @ Rz(theta) Tz(d) Tx(a) Ty(b) Rx(alpha) with (cos, sin) of theta given (b = 0: Rz Tz Rx Tx, Tx and Rx commute)."""
    x = [F[0], F[3], F[6]]
    y = [F[1], F[4], F[7]]
    z = [F[2], F[5], F[8]]
    p = [F[9], F[10], F[11]]
    x1 = [ct * x[i] + st * y[i] for i in range(3)]
    y1 = [ct * y[i] - st * x[i] for i in range(3)]
    p1 = [p[i] + d * z[i] + a * x1[i] for i in range(3)]
    if b != 0.0:
        p1 = [p1[i] + b * y1[i] for i in range(3)]
    y2 = [calpha * y1[i] + salpha * z[i] for i in range(3)]
    z2 = [calpha * z[i] - salpha * y1[i] for i in range(3)]
    return [x1[0], y2[0], z2[0], x1[1], y2[1], z2[1], x1[2], y2[2], z2[2], p1[0], p1[1], p1[2]]


def mul_screw(F: list, w: np.ndarray, r: np.ndarray, h: float, t) -> list:
    """F @ exp([xi] t) for a unit screw: axis w through r (r . w = 0), pitch h.

    exp = [R, (1 - cos t) r - sin t (w x r) + h t w], R = cos t I + sin t [w] + (1 - cos t) w w^T.
    """
    c, s = cos_sin_fast(t)
    c1 = 1.0 - c
    wr = np.cross(w, r)
    Rrows = [F[0:3], F[3:6], F[6:9]]
    out = [None] * 12
    for i in range(3):
        a0, a1, a2 = Rrows[i]
        u = a0 * w[0] + a1 * w[1] + a2 * w[2]
        # row_i(A) @ [w]  =  (a1 w2 - a2 w1, a2 w0 - a0 w2, a0 w1 - a1 w0)
        k0 = a1 * w[2] - a2 * w[1]
        k1 = a2 * w[0] - a0 * w[2]
        k2 = a0 * w[1] - a1 * w[0]
        cu = c1 * u
        out[3 * i + 0] = c * a0 + s * k0 + cu * w[0]
        out[3 * i + 1] = c * a1 + s * k1 + cu * w[1]
        out[3 * i + 2] = c * a2 + s * k2 + cu * w[2]
        # row_i(A) @ translation
        ar = a0 * r[0] + a1 * r[1] + a2 * r[2]
        awr = a0 * wr[0] + a1 * wr[1] + a2 * wr[2]
        out[9 + i] = F[9 + i] + c1 * ar - s * awr + (h * t) * u
    return out


def mul_translation(F: list, v: np.ndarray, t) -> list:
    """F @ exp([(0, v)] t) = F @ translation(t v)."""
    out = list(F)
    for i in range(3):
        out[9 + i] = F[9 + i] + t * (F[3 * i] * v[0] + F[3 * i + 1] * v[1] + F[3 * i + 2] * v[2])
    return out


def mul_ry(F: list, cb: float, sb: float) -> list:
    """F @ Ry(beta) with (cos, sin) of beta given: x <- cb x - sb z, z <- sb x + cb z (columns)."""
    out = list(F)
    for r in range(3):
        x, z = F[3 * r], F[3 * r + 2]
        out[3 * r] = cb * x - sb * z
        out[3 * r + 2] = sb * x + cb * z
    return out


def chain(first: np.ndarray, steps, tool, Q: np.ndarray) -> np.ndarray:
    """FK of a D-H or hayati table, (N, 4, 4): ``first . prod_i [Rz(theta_i + j_i x_i) Tz(d_i + k_i x_i) Tx(a_i)
    Ty(b_i) Rx(alpha_i) Ry(beta_i)] . Rz(tt) Tz(dt)`` with x_i = s_i Q[:, i].

    ``first`` is the base step's 4x4, ``steps`` per joint (j, k, s, theta, d, alpha, a, b, beta) (a D-H
    row has b = beta = 0, a Hayati row theta = d = 0), ``tool`` (tt, dt).  Constant angles take the
    exact :func:`~poe2dh.core.trig.cos_sin`, a joint's moving angle the fast one.
    """
    F = from_matrix(first)
    for i, (j, k, s, theta, d, alpha, a, b, beta) in enumerate(steps):
        x = s * Q[:, i]
        th = theta + j * x if j else theta
        dd = d + k * x if k else d
        ca, sa = cos_sin(alpha)
        ct, st = cos_sin_fast(th) if np.ndim(th) else cos_sin(th)
        F = mul_dh(F, ct, st, dd, float(ca), float(sa), a, b)
        if beta != 0.0:
            cb, sb = cos_sin(beta)
            F = mul_ry(F, float(cb), float(sb))
    tt, dt = tool
    ct, st = cos_sin(tt)
    F = mul_dh(F, float(ct), float(st), dt, 1.0, 0.0, 0.0)
    return to_matrix(F, Q.shape[0])
