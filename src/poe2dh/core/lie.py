"""SE(3) primitives: hat, vee, exp, log, Ad, inv.

Convention: a twist is ``xi = (w, v)``, angular part first, shape ``(..., 6)``;
a transform is a homogeneous 4x4 matrix, shape ``(..., 4, 4)``.  Every function
takes any number of leading batch axes.  For one transform Pinocchio's
``exp6``/``log6`` are equivalent; these exist because batching is the point
(FK over many configurations, Jacobians over many samples).
"""

from __future__ import annotations

import numpy as np

__all__ = ['hat3', 'vee3', 'hat', 'vee', 'exp', 'log', 'exp3', 'log3', 'Ad', 'inv', 'compose']


def hat3(w: np.ndarray) -> np.ndarray:
    """(..., 3) vector -> (..., 3, 3) skew matrix with hat3(w) @ x == cross(w, x)."""
    w = np.asarray(w, dtype=float)
    W = np.zeros(w.shape[:-1] + (3, 3))
    W[..., 0, 1], W[..., 0, 2] = -w[..., 2], w[..., 1]
    W[..., 1, 0], W[..., 1, 2] = w[..., 2], -w[..., 0]
    W[..., 2, 0], W[..., 2, 1] = -w[..., 1], w[..., 0]
    return W


def vee3(W: np.ndarray) -> np.ndarray:
    """(..., 3, 3) skew matrix -> (..., 3) vector; the inverse of hat3 (antisymmetric part)."""
    W = np.asarray(W, dtype=float)
    return 0.5 * np.stack(
        [W[..., 2, 1] - W[..., 1, 2], W[..., 0, 2] - W[..., 2, 0], W[..., 1, 0] - W[..., 0, 1]], axis=-1
    )


def hat(xi: np.ndarray) -> np.ndarray:
    """(..., 6) twist (w, v) -> (..., 4, 4) matrix [[hat3(w), v], [0, 0]]."""
    xi = np.asarray(xi, dtype=float)
    X = np.zeros(xi.shape[:-1] + (4, 4))
    X[..., :3, :3] = hat3(xi[..., :3])
    X[..., :3, 3] = xi[..., 3:]
    return X


def vee(X: np.ndarray) -> np.ndarray:
    """(..., 4, 4) twist matrix -> (..., 6) twist (w, v); the inverse of hat."""
    X = np.asarray(X, dtype=float)
    return np.concatenate([vee3(X[..., :3, :3]), X[..., :3, 3]], axis=-1)


def _sinc_terms(t: np.ndarray):
    """A = sin t / t, B = (1 - cos t) / t^2, C = (t - sin t) / t^3, each accurate at t -> 0."""
    small = t < 1e-4
    ts = np.where(small, 1.0, t)
    t2 = t * t
    A = np.where(small, 1 - t2 / 6 + t2 * t2 / 120, np.sin(ts) / ts)
    # 1 - cos t = 2 sin^2(t/2) avoids the cancellation of 1 - cos t near 0.
    B = np.where(small, 0.5 - t2 / 24 + t2 * t2 / 720, 2 * np.sin(ts / 2) ** 2 / (ts * ts))
    C = np.where(small, 1 / 6 - t2 / 120 + t2 * t2 / 5040, (ts - np.sin(ts)) / (ts**3))
    return A, B, C


def exp3(w: np.ndarray) -> np.ndarray:
    """(..., 3) rotation vector -> (..., 3, 3) rotation matrix (Rodrigues)."""
    w = np.asarray(w, dtype=float)
    t = np.linalg.norm(w, axis=-1)
    A, B, _ = _sinc_terms(t)
    W = hat3(w)
    return np.eye(3) + A[..., None, None] * W + B[..., None, None] * (W @ W)


def exp(xi: np.ndarray) -> np.ndarray:
    """(..., 6) twist (w, v) -> (..., 4, 4) transform exp([xi])."""
    xi = np.asarray(xi, dtype=float)
    w, v = xi[..., :3], xi[..., 3:]
    t = np.linalg.norm(w, axis=-1)
    A, B, C = _sinc_terms(t)
    W = hat3(w)
    W2 = W @ W
    T = np.zeros(xi.shape[:-1] + (4, 4))
    T[..., :3, :3] = np.eye(3) + A[..., None, None] * W + B[..., None, None] * W2
    V = np.eye(3) + B[..., None, None] * W + C[..., None, None] * W2
    T[..., :3, 3] = np.einsum("...ij,...j->...i", V, v)
    T[..., 3, 3] = 1.0
    return T


def log3(R: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation matrix -> (..., 3) rotation vector with angle in [0, pi].

    The angle comes from atan2(|sin|, cos), accurate over the whole range; near
    pi the axis is read off the symmetric part R + R^T, where the
    antisymmetric part has lost its digits, and signed by the antisymmetric part.
    """
    R = np.asarray(R, dtype=float)
    s_vec = vee3(R)  # sin(t) * axis
    s = np.linalg.norm(s_vec, axis=-1)
    c = 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0)
    t = np.arctan2(s, c)
    out = np.empty(R.shape[:-2] + (3,))
    near_pi = c < -0.5
    # t <= 2pi/3: t / sin t is bounded, the antisymmetric part is accurate.
    A, _, _ = _sinc_terms(np.where(near_pi, 1.0, t))
    out[...] = s_vec / A[..., None]
    if np.any(near_pi):
        Rn = R[near_pi]
        cn = c[near_pi]
        S = 0.5 * (Rn + np.swapaxes(Rn, -1, -2)) - cn[:, None, None] * np.eye(3)  # (1 - c) u u^T
        k = np.argmax(np.diagonal(S, axis1=-2, axis2=-1), axis=-1)
        col = S[np.arange(len(k)), :, k]
        u = col / np.linalg.norm(col, axis=-1, keepdims=True)
        sign = np.sign(np.einsum("...i,...i->...", u, s_vec[near_pi]))
        sign = np.where(sign == 0, 1.0, sign)
        out[near_pi] = (sign * t[near_pi])[:, None] * u
    return out


def log(T: np.ndarray) -> np.ndarray:
    """(..., 4, 4) transform -> (..., 6) twist xi with exp([xi]) == T, |w| in [0, pi]."""
    T = np.asarray(T, dtype=float)
    w = log3(T[..., :3, :3])
    p = T[..., :3, 3]
    t = np.linalg.norm(w, axis=-1)
    # V^-1 = I - W/2 + k W^2 with k = 1/t^2 - cot(t/2) / (2 t); the half-angle
    # cotangent stays finite at t = pi, where (1 + cos t) / sin t is 0/0.
    small = t < 1e-4
    ts = np.where(small, 1.0, t)
    k = np.where(small, 1 / 12 + t * t / 720, 1 / ts**2 - np.cos(ts / 2) / (2 * ts * np.sin(ts / 2)))
    W = hat3(w)
    Vinv = np.eye(3) - 0.5 * W + k[..., None, None] * (W @ W)
    v = np.einsum("...ij,...j->...i", Vinv, p)
    return np.concatenate([w, v], axis=-1)


def inv(T: np.ndarray) -> np.ndarray:
    """(..., 4, 4) transform -> its inverse [[R^T, -R^T p], [0, 1]]."""
    T = np.asarray(T, dtype=float)
    out = np.zeros_like(T)
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    out[..., :3, :3] = Rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", Rt, T[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def Ad(T: np.ndarray) -> np.ndarray:
    """(..., 4, 4) transform -> (..., 6, 6) adjoint acting on (w, v) twists: [[R, 0], [hat(p) R, R]]."""
    T = np.asarray(T, dtype=float)
    R, p = T[..., :3, :3], T[..., :3, 3]
    A = np.zeros(T.shape[:-2] + (6, 6))
    A[..., :3, :3] = R
    A[..., 3:, 3:] = R
    A[..., 3:, :3] = hat3(p) @ R
    return A


def adjoint_apply(T: np.ndarray, xi: np.ndarray) -> np.ndarray:
    """Ad(T) @ xi without forming the 6x6 matrix: (R w, p x R w + R v)."""
    T = np.asarray(T, dtype=float)
    xi = np.asarray(xi, dtype=float)
    R, p = T[..., :3, :3], T[..., :3, 3]
    w = np.einsum("...ij,...j->...i", R, xi[..., :3])
    v = np.einsum("...ij,...j->...i", R, xi[..., 3:]) + np.cross(p, w)
    return np.concatenate([w, v], axis=-1)


def compose(*Ts: np.ndarray) -> np.ndarray:
    """Product T_1 @ T_2 @ ... of transforms (broadcast over batch axes)."""
    out = Ts[0]
    for T in Ts[1:]:
        out = out @ T
    return out
