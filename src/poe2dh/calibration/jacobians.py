"""Identification Jacobians: POE charts and the D-H parameter Jacobian, batched over configurations."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from poe2dh.core import lie
from poe2dh.core.dh import DHModel, dh_matrix, jk
from poe2dh.core.hayati import DH_STEP, HAYATI_STEP, HayatiModel, step_matrix
from poe2dh.core.joints import HELICAL, PRISMATIC, unit_twist
from poe2dh.core.poe import POEModel, check_q, normalised
from poe2dh.errors import InputError

__all__ = ['POEChart', 'poe_chart', 'chart_point', 'poe_jacobian', 'poe_fk_jacobian', 'dh_jacobian',
           'hayati_jacobian', 'unit_scales', 'scaled']


#: Parameter kinds: the unit of the column (angle rad, length, pitch length/rad, scale 1).
ANGLE, LENGTH, PITCH, SCALE = "angle", "length", "pitch", "scale"


#: The tool's (and a full base's) six coordinates, as twist components (w, v).
SIX = ("rx", "ry", "rz", "tx", "ty", "tz")


_E6 = np.eye(6)


_EZ_ROT = np.array([0.0, 0, 1, 0, 0, 0])


_EZ_TRANS = np.array([0.0, 0, 0, 0, 0, 1])


_EX_ROT = np.array([1.0, 0, 0, 0, 0, 0])


_EX_TRANS = np.array([0.0, 0, 0, 1, 0, 0])


_EY_ROT = np.array([0.0, 1, 0, 0, 0, 0])


_EY_TRANS = np.array([0.0, 0, 0, 0, 1, 0])


def _perpendicular_pair(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit u (3,) -> (u1, u2) with (u1, u2, u) right-handed orthonormal; deterministic."""
    k = int(np.argmin(np.abs(u)))  # the base axis least aligned with u keeps u x e_k well conditioned
    e = np.zeros(3)
    e[k] = 1.0
    u1 = np.cross(u, e)
    u1 /= np.linalg.norm(u1)
    return u1, np.cross(u, u1)


@dataclass(frozen=True, eq=False)
class POEChart:
    """Minimal local coordinates x around a base-form POE model (the chart's centre); x = 0 is the centre.

    Joint i (R/H), axis w through the foot point r: its normalised twist is
    ``Ad(E) (xibar_0 + x_pitch (0, w))`` with ``E = exp(x1 z1) exp(x2 z2) exp(x3 z3) exp(x4 z4)``,
    ``z1, z2`` rotations about ``u1, u2`` through r (tilts) and ``z3, z4``
    translations along ``u1, u2`` (shifts), ``u1, u2`` perpendicular to w.  These
    four move the line and nothing else (rotation about and translation along
    the axis leave a screw unchanged).  P joints: ``E = exp(x1 (u1, 0)) exp(x2 (u2, 0))``
    tilts the direction.  Scale ``s = s_0 + x_scale``.  Tool ``M = M_0 exp(x1 e1) ... exp(x6 e6)``
    (body axes rx, ry, rz, tx, ty, tz).  Angles in rad, lengths in the model's unit.
    """

    centre: POEModel
    xbar: np.ndarray  # (n, 6) normalised twists at the centre (pitch included)
    scale: np.ndarray  # (n,)
    directions: tuple  # per joint a (k, 6) array of the twists z_j, base frame at q = 0
    free_pitch: tuple  # per joint: is x_pitch a coordinate?
    free_scale: bool
    names: tuple
    kinds: tuple
    joint_slices: tuple  # per joint: slice of x for (tilts/shifts, [pitch], [scale])

    @property
    def size(self) -> int:
        return len(self.names)


def poe_chart(model: POEModel, pitch: bool = True, scale: bool = True) -> POEChart:
    """The chart of :class:`POEChart` at ``model``; ``pitch``/``scale`` False hold those fixed (C2)."""
    xbar, s, _ = normalised(model)
    dirs, free_pitch, names, kinds, slices = [], [], [], [], []
    for i, t in enumerate(model.types):
        label = model.names[i]
        start = len(names)
        if t == PRISMATIC:
            u1, u2 = _perpendicular_pair(xbar[i, 3:])
            dirs.append(np.array([np.r_[u1, 0, 0, 0], np.r_[u2, 0, 0, 0]]))
            names += [f"{label}.tilt1", f"{label}.tilt2"]
            kinds += [ANGLE, ANGLE]
        else:
            w = xbar[i, :3]
            r = np.cross(w, xbar[i, 3:])  # foot point of the axis
            u1, u2 = _perpendicular_pair(w)
            dirs.append(np.array([np.r_[u1, np.cross(r, u1)], np.r_[u2, np.cross(r, u2)],
                                  np.r_[0, 0, 0, u1], np.r_[0, 0, 0, u2]]))
            names += [f"{label}.tilt1", f"{label}.tilt2", f"{label}.shift1", f"{label}.shift2"]
            kinds += [ANGLE, ANGLE, LENGTH, LENGTH]
        fp = pitch and t == HELICAL
        free_pitch.append(fp)
        if fp:
            names.append(f"{label}.pitch")
            kinds.append(PITCH)
        if scale:
            names.append(f"{label}.scale")
            kinds.append(SCALE)
        slices.append(slice(start, len(names)))
    names += [f"tool.{c}" for c in SIX]
    kinds += [ANGLE] * 3 + [LENGTH] * 3
    return POEChart(model, xbar, s, tuple(dirs), tuple(free_pitch), scale, tuple(names), tuple(kinds),
                    tuple(slices))


@dataclass(frozen=True)
class _Point:
    """The model at chart coordinates x, with the spatial (dE E^-1) directions the Jacobian needs."""

    twists: np.ndarray  # (n, 6) unnormalised (s xibar)
    xbar: np.ndarray  # (n, 6)
    scale: np.ndarray
    etas: tuple  # per joint (k, 6): d(E) E^-1 per unit of each tilt/shift coordinate
    pitch_dirs: np.ndarray  # (n, 6): (0, w) of each joint's current axis
    M: np.ndarray
    tool_etas: np.ndarray  # (6, 6): dM M^-1 (base frame at q = 0) per unit of each tool coordinate


def _point(chart: POEChart, x) -> _Point:
    x = np.zeros(chart.size) if x is None else np.asarray(x, dtype=float)
    if x.shape != (chart.size,):
        raise InputError(f"chart coordinates must have shape ({chart.size},), got {x.shape}")
    n = chart.centre.n
    xbar = np.empty((n, 6))
    scale = chart.scale.copy()
    etas, pdirs = [], np.zeros((n, 6))
    for i in range(n):
        sl = chart.joint_slices[i]
        c = x[sl]
        Z = chart.directions[i]
        k = Z.shape[0]
        E = np.eye(4)
        eta = np.empty_like(Z)
        for j in range(k):
            # d/dc_j of A exp(c_j z_j) B, right-trivialised, is Ad(A) z_j: z_j commutes with its own exp.
            eta[j] = lie.adjoint_apply(E, Z[j])
            E = E @ lie.exp(c[j] * Z[j])
        base_twist = chart.xbar[i].copy()
        pos = k
        if chart.free_pitch[i]:
            base_twist[3:] += c[pos] * base_twist[:3]
            pos += 1
        if chart.free_scale:
            scale[i] = chart.scale[i] + c[pos]
        xbar[i] = lie.adjoint_apply(E, base_twist)
        pdirs[i, 3:] = xbar[i, :3]
        etas.append(eta)
    xt = x[-6:]
    M = chart.centre.M.copy()
    tool_etas = np.empty((6, 6))
    for j in range(6):
        tool_etas[j] = lie.adjoint_apply(M, _E6[j])
        M = M @ lie.exp(xt[j] * _E6[j])
    return _Point(scale[:, None] * xbar, xbar, scale, tuple(etas), pdirs, M, tool_etas)


def chart_point(chart: POEChart, x) -> POEModel:
    """The base-form POE model at chart coordinates x (the centre's types, names and metadata)."""
    p = _point(chart, x)
    return replace(chart.centre, twists=p.twists, M=p.M)


def poe_fk_jacobian(chart: POEChart, Q, x=None) -> tuple[np.ndarray, np.ndarray]:
    """(FK (N, 4, 4), spatial-twist Jacobian (N, 6, p)) of the model at chart coordinates x, at q (N, n).

    Column of a tilt/shift of joint i (direction eta): the joint factor becomes
    exp(e eta) exp(xi q) exp(-e eta), so the pose moves by Ad(P_(i-1)) eta - Ad(P_i) eta,
    P_i = exp(xi_1 q_1) ... exp(xi_i q_i).  Pitch: Ad(P_(i-1)) (0, w) s q.  Scale:
    Ad(P_(i-1)) xibar q (both commute with the joint's own exponential).  Tool: Ad(P_n) eta_tool.
    """
    Q, _ = check_q(Q, chart.centre.n)
    p = _point(chart, x)
    N = Q.shape[0]
    J = np.empty((N, 6, chart.size))
    P = np.broadcast_to(np.eye(4), (N, 4, 4))
    for i in range(chart.centre.n):
        sl = chart.joint_slices[i]
        Pn = P @ lie.exp(Q[:, i, None] * p.twists[i])
        eta = p.etas[i]
        k = eta.shape[0]
        cols = lie.adjoint_apply(P[:, None], eta[None]) - lie.adjoint_apply(Pn[:, None], eta[None])
        J[:, :, sl.start:sl.start + k] = np.swapaxes(cols, 1, 2)
        pos = sl.start + k
        if chart.free_pitch[i]:
            J[:, :, pos] = lie.adjoint_apply(P, p.pitch_dirs[i]) * (p.scale[i] * Q[:, i, None])
            pos += 1
        if chart.free_scale:
            J[:, :, pos] = lie.adjoint_apply(P, p.xbar[i]) * Q[:, i, None]
        P = Pn
    J[:, :, -6:] = np.swapaxes(lie.adjoint_apply(P[:, None], p.tool_etas[None]), 1, 2)
    return P @ p.M, J


def poe_jacobian(chart: POEChart, Q, x=None) -> np.ndarray:
    """Spatial-twist identification Jacobian (N, 6, p) of the POE chart at coordinates x (default 0)."""
    return poe_fk_jacobian(chart, Q, x)[1]


def dh_jacobian(dh: DHModel, Q, base: str = "dh", tool: str = "dh", pitch: bool = True,
                scale: bool = True) -> tuple[np.ndarray, tuple, tuple]:
    """(spatial-twist Jacobian (N, 6, p), names, kinds) of a standard general D-H model at q (N, n).

    Each row factor Rz, Tz, Rx, Tx is exp(x zeta) for a fixed unit twist zeta, so its column is
    Ad(prefix through that factor) zeta.  ``base="full"`` replaces Hb's 4 parameters by a
    6-parameter frame Hb exp(dx) (body axes of joint 1's frame); ``tool="full"`` replaces Ht's 2
    by T exp(dx) (tool axes).  Pitch columns for H joints, scale columns, each optional.
    """
    Q, _ = check_q(Q, dh.n)
    N = Q.shape[0]
    cols, names, kinds = [], [], []

    def add(col, name, kind):
        cols.append(col)
        names.append(name)
        kinds.append(kind)

    Hb = dh_matrix(*dh.base)
    if base == "full":
        for j in range(6):
            add(lie.adjoint_apply(Hb, _E6[j]), f"base.{SIX[j]}", ANGLE if j < 3 else LENGTH)
    elif base == "dh":
        Gb = dh_matrix(dh.base[0], dh.base[1], 0.0, 0.0)
        for name, col, kind in (("theta", _EZ_ROT, ANGLE), ("d", _EZ_TRANS, LENGTH)):
            add(col, f"base.{name}", kind)
        add(lie.adjoint_apply(Gb, _EX_ROT), "base.alpha", ANGLE)
        add(lie.adjoint_apply(Gb, _EX_TRANS), "base.a", LENGTH)
    else:
        raise InputError(f"unknown base parameterisation {base!r} (expected dh or full)")
    F = np.broadcast_to(Hb, (N, 4, 4))
    for i in range(dh.n):
        theta, d, alpha, a = dh.joints[i]
        jj, kk = jk(dh.types[i], dh.pitch[i])
        x = dh.scale[i] * Q[:, i]
        G = F @ dh_matrix(theta + jj * x, d + kk * x, 0.0, 0.0)
        label = dh.names[i]
        # Rz and Tz act about the same axis, so theta and d both move along F's z.
        add(lie.adjoint_apply(F, _EZ_ROT), f"{label}.theta", ANGLE)
        add(lie.adjoint_apply(F, _EZ_TRANS), f"{label}.d", LENGTH)
        add(lie.adjoint_apply(G, _EX_ROT), f"{label}.alpha", ANGLE)
        add(lie.adjoint_apply(G, _EX_TRANS), f"{label}.a", LENGTH)  # Rx(alpha) keeps e_x
        if pitch and dh.types[i] == HELICAL:
            add(lie.adjoint_apply(F, _EZ_TRANS) * x[:, None], f"{label}.pitch", PITCH)
        if scale:
            add(lie.adjoint_apply(F, unit_twist(dh.types[i], dh.pitch[i])) * Q[:, i, None], f"{label}.scale", SCALE)
        F = G @ dh_matrix(0.0, 0.0, alpha, a)
    if tool == "full":
        T = F @ dh_matrix(dh.tool[0], dh.tool[1], 0.0, 0.0)
        for j in range(6):
            add(lie.adjoint_apply(T, _E6[j]), f"tool.{SIX[j]}", ANGLE if j < 3 else LENGTH)
    elif tool == "dh":
        add(lie.adjoint_apply(F, _EZ_ROT), "tool.theta", ANGLE)
        add(lie.adjoint_apply(F, _EZ_TRANS), "tool.d", LENGTH)
    else:
        raise InputError(f"unknown tool parameterisation {tool!r} (expected dh or full)")
    # base columns are constants (6,): the base frame does not move with q
    return np.stack([np.broadcast_to(c, (N, 6)) for c in cols], axis=2), tuple(names), tuple(kinds)


def hayati_jacobian(table: HayatiModel, Q, pitch: bool = True, scale: bool = True) -> tuple[np.ndarray, tuple, tuple]:
    """(spatial-twist Jacobian (N, 6, p), names, kinds) of a mixed D-H / Hayati table at q (N, n).

    As :func:`dh_jacobian`: every factor is exp(x zeta) for a fixed unit twist zeta, its column
    Ad(prefix through that factor) zeta.  A Hayati step Tx(x) Ty(y) Rx(alpha) Ry(beta) gives
    columns e_x, e_y (trans) at the prefix (the translations commute), e_x (rot) after them and
    e_y (rot) after Rx(alpha); the step's prefix is the running frame times the joint motion.
    Columns: Hb 4, per joint its step's 4 (names from :data:`poe2dh.core.hayati.PARAMETERS`),
    the pitch of H joints and the scale (each optional), Ht 2: the order of :func:`dh_jacobian`.
    """
    Q, _ = check_q(Q, table.n)
    N = Q.shape[0]
    cols, names, kinds = [], [], []

    def add(col, name, kind):
        cols.append(np.broadcast_to(col, (N, 6)))
        names.append(name)
        kinds.append(kind)

    def step(F, kind, params, label):
        """Columns of one step after the prefix F (N, 4, 4) (joint motion included); returns F . step."""
        p0, p1, alpha, p3 = params
        if kind == DH_STEP:
            G = F @ dh_matrix(p0, p1, 0.0, 0.0)
            add(lie.adjoint_apply(F, _EZ_ROT), f"{label}.theta", ANGLE)
            add(lie.adjoint_apply(F, _EZ_TRANS), f"{label}.d", LENGTH)
            add(lie.adjoint_apply(G, _EX_ROT), f"{label}.alpha", ANGLE)
            add(lie.adjoint_apply(G, _EX_TRANS), f"{label}.a", LENGTH)  # Rx(alpha) keeps e_x
            return G @ dh_matrix(0.0, 0.0, alpha, p3)
        add(lie.adjoint_apply(F, _EX_TRANS), f"{label}.x", LENGTH)
        add(lie.adjoint_apply(F, _EY_TRANS), f"{label}.y", LENGTH)
        G = F @ step_matrix(HAYATI_STEP, (p0, p1, 0.0, 0.0))
        add(lie.adjoint_apply(G, _EX_ROT), f"{label}.alpha", ANGLE)
        G = G @ dh_matrix(0.0, 0.0, alpha, 0.0)
        add(lie.adjoint_apply(G, _EY_ROT), f"{label}.beta", ANGLE)
        return G @ step_matrix(HAYATI_STEP, (0.0, 0.0, 0.0, p3))

    F = step(np.broadcast_to(np.eye(4), (N, 4, 4)), table.kinds[0], table.base, "base")
    for i in range(table.n):
        jj, kk = jk(table.types[i], table.pitch[i])
        x = table.scale[i] * Q[:, i]
        label = table.names[i]
        extra = []  # pitch and scale move the joint's own motion: columns at the prefix F, after the step's
        if pitch and table.types[i] == HELICAL:
            extra.append((lie.adjoint_apply(F, _EZ_TRANS) * x[:, None], f"{label}.pitch", PITCH))
        if scale:
            extra.append((lie.adjoint_apply(F, unit_twist(table.types[i], table.pitch[i])) * Q[:, i, None],
                          f"{label}.scale", SCALE))
        # Rz(j x) Tz(k x), the joint's own motion, comes before its step
        F = step(F @ dh_matrix(jj * x, kk * x, 0.0, 0.0), table.kinds[i + 1], table.joints[i], label)
        for col in extra:
            add(*col)
    add(lie.adjoint_apply(F, _EZ_ROT), "tool.theta", ANGLE)
    add(lie.adjoint_apply(F, _EZ_TRANS), "tool.d", LENGTH)
    return np.stack(cols, axis=2), tuple(names), tuple(kinds)


def unit_scales(kinds, L: float) -> np.ndarray:
    """Per-column factor that makes a column unit-free: L for lengths and pitches, 1 otherwise."""
    return np.array([L if k in (LENGTH, PITCH) else 1.0 for k in kinds])


def scaled(J: np.ndarray, kinds, L: float) -> np.ndarray:
    """(N, 6, p) spatial-twist Jacobian -> (6N, p) unit-free matrix: v rows / L, length columns * L."""
    A = np.array(J, dtype=float)
    A[:, 3:, :] /= L
    A *= unit_scales(kinds, L)
    return A.reshape(-1, A.shape[-1])
