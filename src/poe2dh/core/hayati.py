"""The parallel-safe table: general D-H with Hayati steps where consecutive z-axes are near-parallel.

``T(q) = Hb . prod_i [Q_i(s_i q_i) L_i] . Ht`` exactly as in the general D-H
model, ``Q_i(x) = Rz(j x) Tz(k x)``, ``Ht = Rz(tt) Tz(dt)``; each of ``Hb``,
``L_1 .. L_n`` is either

* a D-H step ``Rz(theta) Tz(d) Rx(alpha) Tx(a)``, parameters (theta, d, alpha, a), or
* a Hayati step ``Tx(x) Ty(y) Rx(alpha) Ry(beta)``, parameters (x, y, alpha, beta):
  the new z-axis crosses the current xy-plane at ``(x, y, 0)`` with direction
  ``(sin beta, -sin alpha cos beta, cos alpha cos beta)``.

A D-H step's d runs off to offset / sin(angle) where the two z-axes are
near-parallel; a Hayati step has no d and is regular there, but its crossing
point runs off where the axes are near-perpendicular.  So the canonical table
takes a Hayati step exactly when the two z-axes are closer to parallel than to
perpendicular (|cos| > sin of the angle between them, anti-parallel included),
a D-H step otherwise: no tuning constant, and every step is at least 45 degrees
away from its own singularity.  The crossing point is Cartesian, not polar
``(a, theta)`` as in Hayati's published step ``Rz(theta) Tx(a) Rx(alpha) Ry(beta)``:
at a coincident pair (a = 0) the polar theta is undefined and only turns the
frames as the next row's theta does, and at a short offset it is known only
to sigma / a.  Nothing turns about z at a Cartesian step, so the frame after
it is fixed by the new axis alone.  :func:`cartesian_steps` rewrites polar
rows (files written before, the literature) as the same transforms.

Angles in radians, lengths in the model's unit.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from poe2dh.core import _soa
from poe2dh.core.render import Shown
from poe2dh.core.dh import check_table, dh_matrix, jk
from poe2dh.core.poe import check_q
from poe2dh.core.trig import cos_sin
from poe2dh.errors import InputNote, ModelError

__all__ = ['HayatiModel', 'DH_STEP', 'HAYATI_STEP', 'STEP_KINDS', 'PARAMETERS', 'POLAR_PARAMETERS', 'step_matrix',
           'polar_step', 'cartesian_steps', 'hayati_row_fields', 'polar_note', 'fk', 'rows', 'from_rows']


DH_STEP, HAYATI_STEP = "dh", "hayati"


STEP_KINDS = (DH_STEP, HAYATI_STEP)


#: Parameter names of each step kind, in the order they are stored.
PARAMETERS = {DH_STEP: ("theta", "d", "alpha", "a"), HAYATI_STEP: ("x", "y", "alpha", "beta")}


#: Hayati's published (polar) step Rz(theta) Tx(a) Rx(alpha) Ry(beta): read, and rewritten as a Cartesian step.
POLAR_PARAMETERS = ("theta", "a", "alpha", "beta")


TOOL_PARAMETERS = ("theta", "d")


@dataclass(frozen=True, eq=False, repr=False)
class HayatiModel(Shown):
    """The parallel-safe table: a D-H table whose steps are D-H steps or Hayati steps (see the module).

    A row's four numbers are (theta, d, alpha, a) for a ``"dh"`` step and
    (x, y, alpha, beta) for a ``"hayati"`` step ``Tx(x) Ty(y) Rx(alpha) Ry(beta)``.

    The joint fields (types, pitch, scale, names), the link and unit fields and the joint limits are
    :class:`~poe2dh.core.dh.DHModel`'s (angles in rad, lengths in the length unit).

    Parameters
    ----------
    base : array-like, shape (4,)
        Hb's four numbers, of the kind ``kinds[0]``.
    joints : array-like, shape (n, 4)
        Row i's four numbers, of the kind ``kinds[i]``.
    tool : array-like, shape (2,)
        Ht's (theta, d).
    kinds : sequence of {"dh", "hayati"}, length n + 1
        The kind of Hb, then of each row.
    """

    base: np.ndarray
    joints: np.ndarray
    tool: np.ndarray
    kinds: tuple
    types: tuple
    pitch: np.ndarray | None = None
    scale: np.ndarray | None = None
    names: tuple = ()
    robot: str = ""
    base_link: str = "base"
    tip_link: str = "tool"
    length_unit: str = ""
    lower: np.ndarray | None = None  # joint limits in q's unit (as on the D-H model), or None
    upper: np.ndarray | None = None

    def __post_init__(self):
        check_table(self, (4,), (2,), "Hayati table")
        kinds = tuple(self.kinds)
        if len(kinds) != self.n + 1:
            raise ModelError(f"Hayati table: {len(kinds)} step kinds for {self.n} joints (expected base + one per joint)")
        for i, k in enumerate(kinds):
            if k not in STEP_KINDS:
                where = "base" if i == 0 else f"joint {i} ({self.names[i - 1]!r})"
                raise ModelError(f"Hayati table: {where} has unknown step kind {k!r} (expected 'dh' or 'hayati')")
        object.__setattr__(self, "kinds", kinds)

    @property
    def n(self) -> int:
        return self.joints.shape[0]

    def step(self, i: int) -> tuple[str, np.ndarray]:
        """(kind, 4 parameters) of step i: 0 is Hb, i >= 1 is L_i."""
        return self.kinds[i], (self.base if i == 0 else self.joints[i - 1])


def _ry(beta) -> np.ndarray:
    c, s = cos_sin(beta)
    T = np.zeros(np.shape(beta) + (4, 4))
    T[..., 0, 0], T[..., 0, 2], T[..., 1, 1], T[..., 2, 0], T[..., 2, 2], T[..., 3, 3] = c, s, 1.0, -s, c, 1.0
    return T


def step_matrix(kind: str, params) -> np.ndarray:
    """4x4 of one step: "dh" Rz(theta) Tz(d) Rx(alpha) Tx(a); "hayati" Tx(x) Ty(y) Rx(alpha) Ry(beta)."""
    p0, p1, p2, p3 = (float(x) for x in params)
    if kind == DH_STEP:
        return dh_matrix(p0, p1, p2, p3)
    if kind == HAYATI_STEP:
        # Tx and Rx commute: Tx(x) Ty(y) Rx(alpha) is the D-H step Rx(alpha) Tx(x) moved by y along the current y.
        T = dh_matrix(0.0, 0.0, p2, p0)
        T[1, 3] = p1
        return T @ _ry(p3)
    raise ModelError(f"unknown step kind {kind!r} (expected 'dh' or 'hayati')")


# --------------------------------------------------------------------------- polar rows -> Cartesian
def _wrap(x: float) -> float:
    """An angle in (-pi, pi], never -0.0."""
    x = math.remainder(x, 2 * math.pi)
    return (math.pi if x <= -math.pi else x) + 0.0


def _turned(turn: float, x: float, y: float, alpha: float, beta: float) -> tuple:
    """Rz(turn) Tx(x) Ty(y) Rx(alpha) Ry(beta) = Tx(x') Ty(y') Rx(alpha') Ry(beta') Rz(turn'): (x', y', alpha', beta', turn').

    Rz(turn) moves the crossing point and turns the frame about the current z; alpha', beta' follow
    the canonical rule from the new axis direction u (beta' = atan2(u_x, |u_yz|), alpha' =
    atan2(-u_y, u_z)), and turn' is what is left: a turn about the new z-axis.
    """
    if turn == 0.0:
        return x, y, alpha, beta, 0.0
    ct, st = (float(v) for v in cos_sin(turn))
    R = dh_matrix(turn, 0.0, alpha, 0.0)[:3, :3] @ _ry(beta)[:3, :3]
    u = R[:, 2]
    alpha2 = math.atan2(-float(u[1]), float(u[2]))
    beta2 = math.atan2(float(u[0]), math.hypot(float(u[1]), float(u[2])))
    rest = (dh_matrix(0.0, 0.0, alpha2, 0.0)[:3, :3] @ _ry(beta2)[:3, :3]).T @ R
    return (ct * x - st * y + 0.0, st * x + ct * y + 0.0, _wrap(alpha2), beta2 + 0.0,
            math.atan2(float(rest[1, 0]), float(rest[0, 0])) + 0.0)


def polar_step(theta: float, a: float, alpha: float, beta: float) -> tuple:
    """Hayati's polar step -> (x, y, alpha', beta', turn): Rz(theta) Tx(a) Rx(alpha) Ry(beta) = Tx(x) Ty(y) Rx(alpha') Ry(beta') Rz(turn)."""
    # Rz(theta) Tx(a) = Tx(a cos theta) Ty(a sin theta) Rz(theta): the polar step is a Cartesian one turned by theta.
    return _turned(float(theta), float(a), 0.0, float(alpha), float(beta))


def cartesian_steps(kinds, steps, polar, tool) -> tuple[list, list]:
    """Rows as read -> (steps, tool) of the same transforms with every Hayati step Cartesian.

    ``steps`` (n+1 rows of 4: Hb, L_1 .. L_n), ``kinds`` their kinds, ``polar[k]`` True where
    step k is a Hayati step given in polar form (theta, a, alpha, beta); ``tool`` (theta_t, d_t).
    A polar step leaves a turn about the new z-axis (:func:`polar_step`).  It commutes with the
    joint's own Rz Tz, so it passes into the next row: a D-H row's theta or the tool's theta takes
    it, a Hayati row is turned by it (its crossing point and direction, :func:`_turned`) and passes
    on what is left.  Rows before the first polar one are kept as they are.
    """
    out, turn = [], 0.0
    for kind, p, is_polar in zip(kinds, steps, polar):
        p = [float(v) for v in p]
        if kind == DH_STEP:
            out.append([_wrap(p[0] + turn), p[1], p[2], p[3]] if turn else p)
            turn = 0.0
            continue
        if is_polar:
            theta, a, alpha, beta = p
            x, y, alpha, beta, turn = _turned(_wrap(theta + turn), a, 0.0, alpha, beta)
        else:
            x, y, alpha, beta, turn = _turned(turn, *p)
        out.append([x, y, alpha, beta])
    tool = [float(v) for v in tool]
    return out, ([_wrap(tool[0] + turn), tool[1]] if turn else tool)


# --------------------------------------------------------------------------- table -> POE
def frames(table: HayatiModel) -> np.ndarray:
    """(n+1, 4, 4): F_1 = Hb, F_(i+1) = F_i L_i (joint i's frame, z on its axis), last the tool F_n L_n Ht."""
    out = np.empty((table.n + 1, 4, 4))
    F = step_matrix(*table.step(0))
    for i in range(table.n):
        out[i] = F
        F = F @ step_matrix(*table.step(i + 1))
    out[table.n] = F @ dh_matrix(table.tool[0], table.tool[1], 0.0, 0.0)
    return out


# --------------------------------------------------------------------------- FK
def fk(table: HayatiModel, q) -> np.ndarray:
    """Forward kinematics of a parallel-safe table, as :func:`poe2dh.core.dh.fk` of a D-H table: q of shape
    (n,) or (N, n) (rad, or the length unit for P) -> the tool pose in the base frame, (4, 4) or (N, 4, 4)."""
    Q, batched = check_q(q, table.n)
    steps = []
    for i in range(table.n):
        kind, (p0, p1, p2, p3) = table.step(i + 1)
        j, k = jk(table.types[i], table.pitch[i])
        # Q_i L_i = Rz(j x + theta) Tz(k x + d) Rx(alpha) Tx(a) for a D-H step; for a Hayati step
        # Rz(j x) Tz(k x) Tx(x) Ty(y) Rx(alpha) Ry(beta) (theta = d = 0; Tx and Rx commute).
        steps.append((j, k, table.scale[i], p0, p1, p2, p3, 0.0, 0.0) if kind == DH_STEP else
                     (j, k, table.scale[i], 0.0, 0.0, p2, p0, p1, p3))
    T = _soa.chain(step_matrix(*table.step(0)), steps, table.tool, Q)
    return T if batched else T[0]


# --------------------------------------------------------------------------- rows (for writers and readers)
def rows(table: HayatiModel) -> list[dict]:
    """The table as n+2 rows for writers: {"row", "kind", named parameters}; row is "base", a joint name, or "tool".

    Kinds are "dh", "hayati" and (last row) "tool"; a joint row also carries
    "type" (R/P/H), "pitch" and "scale".  :func:`from_rows` inverts this.
    """
    out = [{"row": "base", "kind": table.kinds[0], **dict(zip(PARAMETERS[table.kinds[0]], map(float, table.base)))}]
    for i in range(table.n):
        kind = table.kinds[i + 1]
        out.append({"row": table.names[i], "kind": kind, "type": table.types[i], "pitch": float(table.pitch[i]),
                    "scale": float(table.scale[i]), **dict(zip(PARAMETERS[kind], map(float, table.joints[i])))})
    out.append({"row": "tool", "kind": "tool", **dict(zip(TOOL_PARAMETERS, map(float, table.tool)))})
    return out


def hayati_row_fields(keys, where: str) -> tuple[tuple, bool]:
    """(fields, polar) of a Hayati row with the given keys: x, y, alpha, beta, or Hayati's polar theta, a, alpha, beta.

    A row that has x or y is Cartesian; one that has theta or a (and neither) polar; ModelError
    naming ``where`` if it has both, since which of them is meant is then unknown.
    """
    keys = set(keys)
    cartesian, polar = keys & {"x", "y"}, keys & {"theta", "a"}
    if cartesian and polar:
        raise ModelError(f"{where}: a hayati step has x, y (its crossing point) or Hayati's polar theta, a, "
                         f"not both (found {', '.join(sorted(cartesian | polar))})")
    return (POLAR_PARAMETERS, True) if polar else (PARAMETERS[HAYATI_STEP], False)


def polar_note(where: str, labels) -> str:
    """The one-line note of a read that rewrote polar Hayati rows (labels: 'base', joint names)."""
    return (f"{where}: hayati rows {', '.join(labels)} are in Hayati's polar form (theta, a): rewritten as x, y "
            "(the same transforms, the same robot)")


def from_rows(table_rows: list[dict], **meta) -> HayatiModel:
    """Inverse of :func:`rows` (meta: robot, base_link, tip_link, length_unit); ModelError naming the row if malformed.

    A Hayati row may also be in Hayati's polar form (theta, a, alpha, beta): it is rewritten as the
    same transform in the Cartesian form (:func:`cartesian_steps`), with an InputNote warning.
    """
    if len(table_rows) < 3:
        raise ModelError(f"Hayati table: {len(table_rows)} rows, expected base, at least one joint, tool")

    def values(r, names, label):
        missing = [k for k in names if k not in r]
        if missing:
            raise ModelError(f"Hayati table: row {label!r} has no {missing[0]!r}")
        return [float(r[k]) for k in names]

    steps, kinds, polar = [], [], []
    for r in table_rows[:-1]:
        label = r.get("row", "?")
        kind = r.get("kind")
        if kind not in STEP_KINDS:
            raise ModelError(f"Hayati table: row {label!r} has step kind {kind!r} (expected 'dh' or 'hayati')")
        fields, is_polar = (hayati_row_fields(r, f"Hayati table: row {label!r}") if kind == HAYATI_STEP
                            else (PARAMETERS[kind], False))
        kinds.append(kind)
        polar.append(is_polar)
        steps.append(values(r, fields, label))
    tool = values(table_rows[-1], TOOL_PARAMETERS, table_rows[-1].get("row", "tool"))
    if any(polar):
        steps, tool = cartesian_steps(kinds, steps, polar, tool)
        warnings.warn(polar_note("Hayati table", [r.get("row", "?") for r, p in zip(table_rows, polar) if p]),
                      InputNote, stacklevel=2)
    joints = table_rows[1:-1]
    return HayatiModel(
        base=np.array(steps[0]), joints=np.array(steps[1:]).reshape(len(joints), 4),
        tool=np.array(tool), kinds=tuple(kinds), types=tuple(r.get("type", "R") for r in joints),
        pitch=np.array([float(r.get("pitch", 0.0)) for r in joints]),
        scale=np.array([float(r.get("scale", 1.0)) for r in joints]),
        names=tuple(r["row"] for r in joints) if all("row" in r for r in joints) else (), **meta)
