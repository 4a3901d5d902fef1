"""The parallel-safe table: general D-H with Hayati steps where consecutive z-axes are near-parallel.

``T(q) = Hb . prod_i [Q_i(s_i q_i) L_i] . Ht`` exactly as in the general D-H
model, ``Q_i(x) = Rz(j x) Tz(k x)``, ``Ht = Rz(tt) Tz(dt)``; each of ``Hb``,
``L_1 .. L_n`` is either

* a D-H step ``Rz(theta) Tz(d) Rx(alpha) Tx(a)``, parameters (theta, d, alpha, a), or
* a Hayati step ``Rz(theta) Tx(a) Rx(alpha) Ry(beta)``, parameters (theta, a, alpha, beta):
  the new z-axis crosses the current xy-plane at ``(a cos theta, a sin theta, 0)``
  with direction ``Rz(theta) (sin beta, -sin alpha cos beta, cos alpha cos beta)``.

A D-H step's d runs off to offset / sin(angle) where the two z-axes are
near-parallel; a Hayati step has no d and is regular there, but its crossing
point runs off where the axes are near-perpendicular.  So the canonical table
takes a Hayati step exactly when the two z-axes are closer to parallel than to
perpendicular (|cos| > sin of the angle between them, anti-parallel included),
a D-H step otherwise: no tuning constant, and every step is at least 45 degrees
away from its own singularity.

Angles in radians, lengths in the model's unit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from poe2dh.core import _soa
from poe2dh.core._render import Shown
from poe2dh.core.dh import _validate, cos_sin, dh_matrix, jk
from poe2dh.core.poe import check_q
from poe2dh.errors import ModelError

__all__ = ['HayatiModel', 'DH_STEP', 'HAYATI_STEP', 'STEP_KINDS', 'PARAMETERS', 'step_matrix', 'fk', 'rows', 'from_rows']


DH_STEP, HAYATI_STEP = "dh", "hayati"


STEP_KINDS = (DH_STEP, HAYATI_STEP)


#: Parameter names of each step kind, in the order they are stored.
PARAMETERS = {DH_STEP: ("theta", "d", "alpha", "a"), HAYATI_STEP: ("theta", "a", "alpha", "beta")}


TOOL_PARAMETERS = ("theta", "d")


@dataclass(frozen=True, eq=False, repr=False)
class HayatiModel(Shown):
    """Mixed table: base (4,), joints (n, 4), tool (2,) = theta, d; kinds[0] is Hb's kind, kinds[i] L_i's.

    A row's four numbers are (theta, d, alpha, a) for a ``"dh"`` step and
    (theta, a, alpha, beta) for a ``"hayati"`` step.  Joint metadata (types,
    pitch, scale, names) and the link/unit fields are as in the D-H model.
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
        _validate(self, (4,), (2,), "Hayati table")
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
    """4x4 of one step: "dh" Rz(theta) Tz(d) Rx(alpha) Tx(a); "hayati" Rz(theta) Tx(a) Rx(alpha) Ry(beta)."""
    p0, p1, p2, p3 = (float(x) for x in params)
    if kind == DH_STEP:
        return dh_matrix(p0, p1, p2, p3)
    if kind == HAYATI_STEP:
        # Tx and Rx commute: Rz Tx Rx Ry = [Rz Tz(0) Rx Tx] Ry, a D-H step with d = 0 followed by Ry.
        return dh_matrix(p0, 0.0, p2, p1) @ _ry(p3)
    raise ModelError(f"unknown step kind {kind!r} (expected 'dh' or 'hayati')")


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
def _mul_ry(F: list, cb: float, sb: float) -> list:
    """F @ Ry(beta): x <- cb x - sb z, z <- sb x + cb z (columns)."""
    out = list(F)
    for r in range(3):
        x, z = F[3 * r], F[3 * r + 2]
        out[3 * r] = cb * x - sb * z
        out[3 * r + 2] = sb * x + cb * z
    return out


def fk(table: HayatiModel, q) -> np.ndarray:
    """Mixed-table FK: q (n,) -> (4, 4) or (N, n) -> (N, 4, 4), tool pose in the base frame."""
    Q, batched = check_q(q, table.n)
    F = _soa.from_matrix(step_matrix(*table.step(0)))
    for i in range(table.n):
        kind, (p0, p1, p2, p3) = table.step(i + 1)
        j, k = jk(table.types[i], table.pitch[i])
        x = table.scale[i] * Q[:, i]
        th = p0 + j * x if j else p0
        # Q_i L_i = Rz(j x + theta) Tz(k x + d) Rx(alpha) Tx(a) [Ry(beta)], a Hayati step having d = 0
        # (Tx and Rx commute, so its Tx(a) Rx(alpha) is the D-H step's Rx(alpha) Tx(a)).
        d, a = (p1, p3) if kind == DH_STEP else (0.0, p1)
        dd = d + k * x if k else d
        ca, sa = cos_sin(p2)
        ct, st = _soa.cos_sin(th) if np.ndim(th) else cos_sin(th)
        F = _soa.mul_dh(F, ct, st, dd, float(ca), float(sa), a)
        if kind == HAYATI_STEP and p3 != 0.0:
            cb, sb = cos_sin(p3)
            F = _mul_ry(F, float(cb), float(sb))
    ct, st = cos_sin(table.tool[0])
    F = _soa.mul_dh(F, float(ct), float(st), table.tool[1], 1.0, 0.0, 0.0)
    T = _soa.to_matrix(F, Q.shape[0])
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


def from_rows(table_rows: list[dict], **meta) -> HayatiModel:
    """Inverse of :func:`rows` (meta: robot, base_link, tip_link, length_unit); ModelError naming the row if malformed."""
    if len(table_rows) < 3:
        raise ModelError(f"Hayati table: {len(table_rows)} rows, expected base, at least one joint, tool")

    def values(r, names, label):
        missing = [k for k in names if k not in r]
        if missing:
            raise ModelError(f"Hayati table: row {label!r} has no {missing[0]!r}")
        return [float(r[k]) for k in names]

    steps, kinds = [], []
    for r in table_rows[:-1]:
        label = r.get("row", "?")
        kind = r.get("kind")
        if kind not in STEP_KINDS:
            raise ModelError(f"Hayati table: row {label!r} has step kind {kind!r} (expected 'dh' or 'hayati')")
        kinds.append(kind)
        steps.append(values(r, PARAMETERS[kind], label))
    joints = table_rows[1:-1]
    return HayatiModel(
        base=np.array(steps[0]), joints=np.array(steps[1:]).reshape(len(joints), 4),
        tool=np.array(values(table_rows[-1], TOOL_PARAMETERS, table_rows[-1].get("row", "tool"))),
        kinds=tuple(kinds), types=tuple(r.get("type", "R") for r in joints),
        pitch=np.array([float(r.get("pitch", 0.0)) for r in joints]),
        scale=np.array([float(r.get("scale", 1.0)) for r in joints]),
        names=tuple(r["row"] for r in joints) if all("row" in r for r in joints) else (), **meta)
