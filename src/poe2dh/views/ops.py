"""A table as the elementary transforms of each step: what the interactive page's own FK multiplies.

A step is a list of ops ``(op, parameter, value, slot, factor)``: ``op`` is one of
Rz, Tz, Rx, Tx, Ry, Ty (rotation about / translation along an axis of the current
frame, post-multiplied); its argument is ``value + factor * (scale[slot] * q[slot])``
where ``slot`` is a joint index (0-based) or None for a constant op.  The factor of
a joint's Rz is j and of its Tz is k, with ``Q(x) = Rz(j x) Tz(k x)`` (R: 1, 0; P: 0, 1;
H: 1, pitch).  Per convention (angles in rad, lengths in the model's unit):

* standard: base ``Rz Tz Rx Tx``, row i ``Rz(theta + j x) Tz(d + k x) Rx(alpha) Tx(a)``, tool ``Rz Tz``;
* modified: base ``Rz Tz``, row i ``Rx(alpha') Tx(a') Rz(theta + j x) Tz(d + k x)``, tool ``Rx Tx Rz Tz``;
* hayati: each step a D-H step as in standard, or a Hayati step (see :func:`hayati_step_ops`); tool ``Rz Tz``.

The page ships the table's numbers and these lists, never poses, so what it draws is
the table's FK.  :func:`frames` evaluates the same lists in Python (for the mesh
offsets, and to test the lists against the table's own FK).
"""

from __future__ import annotations

import math

import numpy as np

from poe2dh.core.dh import DHModel, ModifiedDHModel, jk
from poe2dh.core.hayati import HayatiModel, rows as hayati_rows
from poe2dh.core.trig import cos_sin
from poe2dh.errors import InputError

__all__ = ['CONVENTIONS', 'hayati_step_ops', 'chain_ops', 'walk', 'frames']


CONVENTIONS = ("standard", "modified", "hayati")


def _op(op, name, value, slot=None, factor=0.0):
    return [op, name, float(value), slot, float(factor)]


def hayati_step_ops(row: dict, joint=None) -> list:
    """Ops of one step of a hayati table, from its named parameters (a row of core.hayati.rows).

    A D-H row (theta, d, alpha, a): ``Rz Tz Rx Tx``; a Hayati row (x, y, alpha, beta):
    ``Tx(x) Ty(y) Rx(alpha) Ry(beta)`` (Hayati's polar rows are rewritten as these when read).
    ``joint`` = (slot, j, k) puts the joint's motion Q = Rz(j x) Tz(k x) in front (on the step's
    incoming z-axis).
    """
    slot, j, k = joint if joint is not None else (None, 0.0, 0.0)
    if row["kind"] == "dh":
        return [_op("Rz", "theta", row["theta"], slot, j), _op("Tz", "d", row["d"], slot, k),
                _op("Rx", "alpha", row["alpha"]), _op("Tx", "a", row["a"])]
    motion = [] if joint is None else [_op("Rz", "q", 0.0, slot, j), _op("Tz", "q", 0.0, slot, k)]
    return motion + [_op("Tx", "x", row["x"]), _op("Ty", "y", row["y"]), _op("Rx", "alpha", row["alpha"]),
                     _op("Ry", "beta", row["beta"])]


def _meta(table) -> list[dict]:
    """Per joint: name, type, pitch, scale, limits (q's unit; None where unbounded)."""
    def lim(x, i):
        if x is None or not math.isfinite(float(x[i])):
            return None
        return float(x[i])

    return [{"name": str(table.names[i]), "type": table.types[i], "pitch": float(table.pitch[i]),
             "scale": float(table.scale[i]), "lower": lim(table.lower, i), "upper": lim(table.upper, i)}
            for i in range(table.n)]


def chain_ops(table, convention: str) -> dict:
    """{'convention', 'steps': [{'row', 'kind', 'params', 'ops'}], 'joints': [...]} of a table in its convention.

    Steps are the base row, one per joint, and the tool row, in product order; ``params``
    are the row's named numbers as the table holds them (the page's table shows them).
    """
    if convention not in CONVENTIONS:
        raise InputError(f"unknown convention {convention!r} (expected {', '.join(CONVENTIONS)})")
    want = {"standard": DHModel, "modified": ModifiedDHModel, "hayati": HayatiModel}[convention]
    if not isinstance(table, want):
        raise InputError(f"{convention} page: expected a {want.__name__}, got {type(table).__name__}")
    joints = [(i, *jk(table.types[i], table.pitch[i])) for i in range(table.n)]
    steps = []

    def add(row, kind, params, ops):
        steps.append({"row": row, "kind": kind, "params": params, "ops": ops})

    if convention == "standard":
        tb, db, ab, aab = table.base
        add("base", "dh", dict(theta=tb, d=db, alpha=ab, a=aab),
            [_op("Rz", "theta", tb), _op("Tz", "d", db), _op("Rx", "alpha", ab), _op("Tx", "a", aab)])
        for i, (slot, j, k) in enumerate(joints):
            th, d, al, a = table.joints[i]
            add(table.names[i], "dh", dict(theta=th, d=d, alpha=al, a=a),
                [_op("Rz", "theta", th, slot, j), _op("Tz", "d", d, slot, k), _op("Rx", "alpha", al),
                 _op("Tx", "a", a)])
        tt, dt = table.tool
        add("tool", "tool", dict(theta=tt, d=dt), [_op("Rz", "theta", tt), _op("Tz", "d", dt)])
    elif convention == "modified":
        tb, db = table.base
        add("base", "dh", dict(theta=tb, d=db), [_op("Rz", "theta", tb), _op("Tz", "d", db)])
        for i, (slot, j, k) in enumerate(joints):
            al, a, th, d = table.joints[i]
            add(table.names[i], "dh", dict(alpha=al, a=a, theta=th, d=d),
                [_op("Rx", "alpha", al), _op("Tx", "a", a), _op("Rz", "theta", th, slot, j),
                 _op("Tz", "d", d, slot, k)])
        al, a, tt, dt = table.tool
        add("tool", "tool", dict(alpha=al, a=a, theta=tt, d=dt),
            [_op("Rx", "alpha", al), _op("Tx", "a", a), _op("Rz", "theta", tt), _op("Tz", "d", dt)])
    else:
        rows = hayati_rows(table)
        for i, r in enumerate(rows[:-1]):
            names = ("theta", "d", "alpha", "a") if r["kind"] == "dh" else ("x", "y", "alpha", "beta")
            add(r["row"], r["kind"], {k: r[k] for k in names}, hayati_step_ops(r, joints[i - 1] if i else None))
        t = rows[-1]
        add("tool", "tool", dict(theta=t["theta"], d=t["d"]), [_op("Rz", "theta", t["theta"]), _op("Tz", "d", t["d"])])
    for s in steps:
        s["params"] = {k: float(v) for k, v in s["params"].items()}
        s["row"] = str(s["row"])
    return {"convention": convention, "steps": steps, "joints": _meta(table)}


def _apply(F: np.ndarray, op: str, v: float) -> np.ndarray:
    """F @ op(v): the op in the current frame (post-multiplied)."""
    T = np.eye(4)
    if op[0] == "T":
        T["xyz".index(op[1].lower()), 3] = v
        return F @ T
    c, s = (float(x) for x in cos_sin(v))
    a, b = {"Rx": (1, 2), "Ry": (2, 0), "Rz": (0, 1)}[op]
    T[a, a], T[a, b], T[b, a], T[b, b] = c, -s, s, c
    return F @ T


def walk(chain: dict, q) -> dict:
    """The ops of :func:`chain_ops` at q (base frame): 'frames' (steps, 4, 4) after each step (the last is the
    tool), 'axes' [(frame joint i acts in: z on its axis, origin after its motion)], 'path' (P, 3): the origin
    after each non-zero translation (the skeleton).  The page's script computes the same, in JavaScript."""
    q = np.asarray(q, dtype=float)
    scale = [j["scale"] for j in chain["joints"]]
    F, out, axes, path = np.eye(4), [], {}, [np.zeros(3)]
    for s in chain["steps"]:
        for op, _, v, slot, f in s["ops"]:
            if slot is not None:
                axes.setdefault(slot, [F, None])
                v = v + f * (scale[slot] * q[slot])
            F = _apply(F, op, v)
            if slot is not None:
                axes[slot][1] = F[:3, 3].copy()
            if op[0] == "T" and v != 0:
                path.append(F[:3, 3].copy())
        out.append(F)
    return {"frames": np.array(out), "axes": [tuple(axes[i]) for i in sorted(axes)], "path": np.array(path)}


def frames(chain: dict, q) -> np.ndarray:
    """(len(steps), 4, 4): the frame after each step of :func:`chain_ops` at q (base frame); the last is the tool."""
    return walk(chain, q)["frames"]
