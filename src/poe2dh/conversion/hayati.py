"""POE <-> the parallel-safe table: Hayati steps where consecutive axes are closer to parallel, D-H steps elsewhere."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from poe2dh.conversion.standard import (ANGLE_SNAP, LENGTH_SNAP, clean_angle, clean_length,
    prismatic_step, screw_step, tool_step)
from poe2dh.core import lie
from poe2dh.core.hayati import DH_STEP, HAYATI_STEP, HayatiModel, frames, step_matrix
from poe2dh.core.joints import PRISMATIC, unit_twist
from poe2dh.core.poe import POEModel, length_scale, normalised

__all__ = ['poe_to_hayati', 'hayati_to_poe', 'hayati_from_dh', 'hayati_to_dh', 'choose_kind']


def choose_kind(direction) -> str:
    """The canonical kind of a step to a new z-axis of the given direction (in the current frame): Hayati iff |cos| > sin."""
    x, y, z = (float(c) for c in direction)
    return HAYATI_STEP if abs(z) > math.hypot(x, y) else DH_STEP


# --------------------------------------------------------------------------- POE -> table
def _clean_beta(x: float) -> float:
    """beta is in [-pi/2, pi/2] by construction: exact 0 within ANGLE_SNAP, never -0.0."""
    return 0.0 if abs(x) <= ANGLE_SNAP else x + 0.0


def _direction_angles(w) -> tuple[float, float]:
    """(alpha, beta) with (sin b, -sin a cos b, cos a cos b) = w (unit, in the current frame)."""
    wx, wy, wz = (float(x) for x in w)
    beta = math.atan2(wx, math.hypot(wy, wz))
    alpha = math.atan2(-wy, wz)
    return clean_angle(alpha), _clean_beta(beta)


def _crossing(p, tol_len: float) -> tuple[float, float]:
    """(x, y) of a crossing point, each an exact 0 within tol_len (a coincident axis crosses at the origin)."""
    return clean_length(float(p[0]), tol_len), clean_length(float(p[1]), tol_len)


def _hayati_screw(w, v, tol_len: float):
    """(x, y, alpha, beta) putting F's z on the line of unit w with twist (w, v) (|w_z| > 1/sqrt 2 here)."""
    w = w / np.linalg.norm(w)
    h = float(w @ v)
    tol_len = tol_len + LENGTH_SNAP * abs(h)  # v carries h w: its rounding ~eps |h| is noise in p
    r0 = np.cross(w, v)  # the axis point nearest F's origin
    p = r0 - (float(r0[2]) / float(w[2])) * w  # where the axis crosses F's xy-plane
    return (*_crossing(p, tol_len), *_direction_angles(w))


def _hayati_prismatic(v):
    """A prismatic axis has no position: it goes through F's origin, x = y = 0."""
    v = v / np.linalg.norm(v)
    return (0.0, 0.0, *_direction_angles(v))


def _hayati_tool(G, tol_len: float):
    """G = Tx(x) Ty(y) Rx(al) Ry(b) . Rz(tt) Tz(dt): the tool z-line crosses F's xy-plane at (x, y)."""
    g = G[:3, 2]
    b = G[:3, 3]
    p = b - (float(b[2]) / float(g[2])) * g
    ln = (*_crossing(p, tol_len), *_direction_angles(g))
    rest = lie.inv(step_matrix(HAYATI_STEP, ln)) @ G  # Rz(tt) Tz(dt) to rounding
    tt = clean_angle(math.atan2(float(rest[1, 0]), float(rest[0, 0])))
    return ln, (tt, clean_length(float(rest[2, 3]), tol_len))


def _clean_dh(p, tol_len):
    return (clean_angle(p[0]), clean_length(p[1], tol_len), clean_angle(p[2]), clean_length(p[3], tol_len))


def poe_to_hayati(model: POEModel) -> HayatiModel:
    """Base-form POE -> canonical mixed table: the D-H walk, each step Hayati iff its z-axes are nearer parallel than perpendicular."""
    L = length_scale(model)
    tol_len = LENGTH_SNAP * L
    xb, scale, pitch = normalised(model)
    F = np.eye(4)
    params, kinds = [], []
    for i in range(model.n):
        xi = lie.adjoint_apply(lie.inv(F), xb[i])
        w, v = xi[:3], xi[3:]
        prismatic = model.types[i] == PRISMATIC
        kind = choose_kind(v if prismatic else w)
        if kind == HAYATI_STEP:
            p = _hayati_prismatic(v) if prismatic else _hayati_screw(w, v, tol_len)
        else:
            # >= 45 degrees between the axes: the D-H rules never snap here and |d| stays ~ the offsets.
            origin = float(np.linalg.norm(F[:3, 3]))
            p, _ = prismatic_step(v) if prismatic else screw_step(w, v, L, origin, tol_len)
            p = _clean_dh(p, tol_len)
        params.append(p)
        kinds.append(kind)
        F = F @ step_matrix(kind, p)
    G = lie.inv(F) @ model.M
    kind = choose_kind(G[:3, 2])
    if kind == HAYATI_STEP:
        ln, ht = _hayati_tool(G, tol_len)
    else:
        ln, ht, _ = tool_step(G, L, float(np.linalg.norm(F[:3, 3])), tol_len)
        ln = _clean_dh(ln, tol_len)
        ht = (clean_angle(ht[0]), clean_length(ht[1], tol_len))
    params.append(ln)
    kinds.append(kind)
    return HayatiModel(
        base=np.array(params[0], dtype=float), joints=np.array(params[1:], dtype=float).reshape(model.n, 4),
        tool=np.array(ht, dtype=float), kinds=tuple(kinds), types=model.types,
        pitch=np.where(np.array(model.types) == "H", pitch, 0.0) + 0.0, scale=scale, names=model.names,
        robot=model.robot, base_link=model.base_link, tip_link=model.tip_link, length_unit=model.length_unit,
    )


def hayati_to_poe(table: HayatiModel) -> POEModel:
    """Mixed table -> base-form POE (the inverse walk): xi_i = s_i Ad(F_i) (e_z, h_i e_z) or s_i Ad(F_i) (0, e_z); M = F_n L_n Ht."""
    fr = frames(table)
    twists = np.empty((table.n, 6))
    for i in range(table.n):
        twists[i] = table.scale[i] * lie.adjoint_apply(fr[i], unit_twist(table.types[i], table.pitch[i]))
    return POEModel(twists, fr[-1], table.types, table.names, robot=table.robot, base_link=table.base_link,
                    tip_link=table.tip_link, length_unit=table.length_unit)


def _same_limits(table, source):
    # the same joints read the same way: a table's limits (in q's unit) hold for the other table
    return table if source.lower is None else replace(table, lower=source.lower, upper=source.upper)


def hayati_from_dh(dh) -> HayatiModel:
    """Standard (or modified) general D-H -> canonical mixed table of the same robot (and limits), via its POE model."""
    from poe2dh.conversion.standard import dh_to_poe

    return _same_limits(poe_to_hayati(dh_to_poe(dh)), dh)


def hayati_to_dh(table: HayatiModel):
    """Mixed table -> standard general D-H of the same robot and limits (ill-conditioned wherever the table has Hayati steps)."""
    from poe2dh.conversion.standard import poe_to_dh

    return _same_limits(poe_to_dh(hayati_to_poe(table)), table)
