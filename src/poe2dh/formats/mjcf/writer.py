"""D-H table as MuJoCo MJCF (one body per frame): the writer, and the table it carries for an exact read-back."""

from __future__ import annotations

import math
import warnings
from dataclasses import replace

import numpy as np

from poe2dh.core.joints import HELICAL, PRISMATIC, ROUNDING
from poe2dh.errors import InputError
from poe2dh.formats.table import HELICAL_WAYS, SCALE_WAYS

__all__ = ['TABLE_NUMERIC', 'kept_table', 'mjcf_text']

#: Name of the <custom><numeric> that carries the written D-H table (metres, radians) at full precision.
TABLE_NUMERIC = "poe2dh_dh_table"


#: MuJoCo's name of the worldbody, a base the writer hangs the chain from directly.
WORLD = "world"


def _elementary(axis, c, s) -> np.ndarray:
    """Rotation about a coordinate axis (+-e_k) with exact zeros, from (cos, sin) of the angle."""
    k = int(np.argmax(np.abs(axis)))
    s = s * float(np.sign(axis[k]))
    R = np.eye(3)
    i, j = (k + 1) % 3, (k + 2) % 3
    R[i, i] = R[j, j] = c
    R[j, i], R[i, j] = s, -s
    return R


def _elementary_quat(axis: str, angle: float) -> np.ndarray:
    from poe2dh.core.trig import cos_sin

    c, s = (float(v) for v in cos_sin(angle / 2))
    q = np.array([c, 0.0, 0.0, 0.0])
    q["xyz".index(axis) + 1] = s
    return q


def _qmul(a, b) -> np.ndarray:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def _compose(ops) -> tuple[np.ndarray, np.ndarray]:
    """(pos, quat w x y z) of a product of Rz/Rx rotations and Tz/Tx translations, in order."""
    from poe2dh.core.trig import cos_sin

    q = np.array([1.0, 0.0, 0.0, 0.0])
    T = np.eye(4)
    for op, x in ops:
        if x == 0:
            continue
        E = np.eye(4)
        if op[0] == "R":
            q = _qmul(q, _elementary_quat(op[1], x))
            c, s = (float(v) for v in cos_sin(x))
            E[:3, :3] = _elementary(np.eye(3)["xyz".index(op[1])], c, s)
        else:
            E["xyz".index(op[1]), 3] = x
        T = T @ E
    return T[:3, 3], q


def mjcf_text(model, convention: str = "standard", angle_unit: str = "rad", precision: int | None = None,
              limits: dict | None = None) -> str:
    """MJCF whose bodies carry the D-H joint frames: joint i a hinge/slide on z of body i, lengths in metres.

    Standard rows: body 1 sits at the base row Hb, body i + 1 at row i's
    Rz(theta) Tz(d) Rx(alpha) Tx(a), the tip body at row n and the tool
    Rz(theta_t) Tz(d_t); modified rows: body i at Rx(alpha_i) Tx(a_i)
    Rz(theta_i) Tz(d_i) (the base's Rz Tz composed into body 1), the tip at
    the tool row.  Orientations are quaternions; joint ranges in angle_unit
    (<compiler angle>).  At full precision the standard table itself (metres,
    radians) goes into <custom><numeric name="poe2dh_dh_table"> as
    n, base, rows, tool: MuJoCo keeps it as model data, and reading the file
    back gives this table digit for digit (see kept_table) where the body
    poses alone would give it to rounding.
    """
    from poe2dh.core.units import METRES_PER
    from poe2dh.textio.escape import xml_attr, xml_comment
    from poe2dh.formats.table import (ANGLE_UNITS, CONVENTIONS, header_line, joint_limits, num_text, to_dict,
                                      unique_name, with_limits)

    if convention not in CONVENTIONS:
        raise InputError(f"unknown convention {convention!r} (expected standard or modified)")
    if angle_unit not in ANGLE_UNITS:
        raise InputError(f"unknown angle unit {angle_unit!r} (expected rad or deg)")
    if precision is not None and not 1 <= precision <= 17:
        raise InputError(f"--precision must be between 1 and 17 significant digits, got {precision}")
    for i, t in enumerate(model.types):
        if t == HELICAL:
            raise InputError(f"joint {i + 1} ({model.names[i]!r}) is helical; MJCF has no helical joint; {HELICAL_WAYS}")
    for i in range(model.n):
        # A scale within rounding of 1 (a unit axis after a rotation) is 1: q is written unscaled.
        if abs(model.scale[i] - 1.0) > ROUNDING:
            raise InputError(f"joint {i + 1} ({model.names[i]!r}) has scale {float(model.scale[i])!r}; "
                             f"MJCF has no joint scale (the joint variable would read s*q); {SCALE_WAYS}")
    unit = model.length_unit
    if unit and unit not in METRES_PER:
        raise InputError(f"cannot convert length unit {unit!r} to metres for MJCF "
                         f"(known: {', '.join(sorted(METRES_PER))})")
    k = METRES_PER.get(unit, 1.0)
    if model.base_link == model.tip_link or model.tip_link == WORLD:
        raise InputError(f"base and tip bodies ({model.base_link!r}, {model.tip_link!r}) must differ "
                         f"and the tip cannot be {WORLD!r}")
    model = with_limits(model, limits)
    doc = to_dict(model, convention, "rad")
    b, t = doc["base"], doc["tool"]
    rows = doc["joints"]

    def std(r):
        return [("Rz", r["theta"]), ("Tz", k * r["d"]), ("Rx", r["alpha"]), ("Tx", k * r["a"])]

    def mod(r):
        return [("Rx", r["alpha"]), ("Tx", k * r["a"]), ("Rz", r["theta"]), ("Tz", k * r["d"])]

    if convention == "standard":
        places = [std(b)] + [std(r) for r in rows[:-1]]
        tip_ops = std(rows[-1]) + [("Rz", t["theta"]), ("Tz", k * t["d"])]
    else:
        places = [[("Rz", b["theta"]), ("Tz", k * b["d"])] + mod(rows[0])] + [mod(r) for r in rows[1:]]
        tip_ops = mod(t)

    def n(x):
        return num_text(x, precision)

    def at(ops):
        p, q = _compose(ops)
        return f'pos="{" ".join(n(v) for v in p)}" quat="{" ".join(n(v) for v in q)}"'

    taken = {model.base_link, model.tip_link}
    lines = [
        "<!--",
        f"  {xml_comment(header_line(replace(model, length_unit='m'), convention, 'rad'))}.",
        "  Generated by poe2dh: body dh_joint_i is the frame of joint i's variable (z on its axis), every",
        "  joint turns or slides along z of its body; lengths in metres, joint ranges in "
        f"{'radians' if angle_unit == 'rad' else 'degrees'}.",
        "  Kinematics only (no geometry, no inertia); joint names and signs as in the source.",
        "-->",
        f"<mujoco model={xml_attr(model.robot or 'robot', 'robot')}>",
        f'  <compiler angle="{"radian" if angle_unit == "rad" else "degree"}" autolimits="true"/>',
        "  <worldbody>",
    ]
    # A base named 'world' is MuJoCo's worldbody itself (the name is reserved): the chain hangs from it.
    depth = 2 if model.base_link == WORLD else 3
    if depth == 3:
        lines.append(f"    <body name={xml_attr(model.base_link, 'base link')}>")
    for i in range(model.n):
        name = unique_name(f"dh_joint_{i + 1}", taken)
        pad = "  " * depth
        lines.append(f"{pad}<body name={xml_attr(name, 'body')} {at(places[i])}>")
        lo, up = joint_limits(model, i, k)
        rng = f' range="{n(lo)} {n(up)}"' if lo is not None and up is not None and lo < up else ""
        jtype = "slide" if model.types[i] == PRISMATIC else "hinge"
        if lo is not None and up is not None and lo < up:
            lo, up = ((k * lo, k * up) if jtype == "slide" else (lo, up) if angle_unit == "rad"
                      else (math.degrees(lo), math.degrees(up)))
        rng = f' range="{n(lo)} {n(up)}"' if lo is not None and up is not None and lo < up else ""
        lines.append(f'{pad}  <joint name={xml_attr(model.names[i], "joint")} type="{jtype}" axis="0 0 1"{rng}/>')
        lines.append(f'{pad}  <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>')
        depth += 1
    pad = "  " * depth
    lines.append(f"{pad}<body name={xml_attr(model.tip_link, 'tip link')} {at(tip_ops)}>")
    lines.append(f'{pad}  <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>')
    lines.append(f"{pad}</body>")
    for d in range(depth - 1, 1, -1):
        lines.append("  " * d + "</body>")
    lines.append("  </worldbody>")
    if precision is None:
        data = [float(model.n), *_std_row(model.base, k), *(v for r in model.joints for v in _std_row(r, k)),
                float(model.tool[0]), k * float(model.tool[1])]
        lines += ["  <custom>", f'    <numeric name="{TABLE_NUMERIC}" data="{" ".join(n(v) for v in data)}"/>',
                  "  </custom>"]
    lines.append("</mujoco>")
    return "\n".join(lines) + "\n"


def _std_row(r, k) -> list:
    """A standard row theta, d, alpha, a with its lengths in metres."""
    return [float(r[0]), k * float(r[1]), float(r[2]), k * float(r[3])]


def kept_table(chain, stored_in: str = f"<numeric name={TABLE_NUMERIC!r}>"):
    """The D-H table our writer stored in the file (stored_in: where, for the note), when it still describes the
    chain read; else None.

    Kept only when its size fits and its FK equals the body tree's (the POE
    model read) to rounding at random configurations (1e-12 of the reach, or
    of the sum of the table's lengths when larger): a file whose bodies were
    edited after it was written is converted from its bodies.
    """
    from poe2dh.core import dh as dh_mod, poe
    from poe2dh.core.dh import DHModel
    from poe2dh.errors import InputNote, ModelError

    if chain.table is None:
        return None
    model = chain.model
    data = list(chain.table)
    n = model.n
    # n, base, rows, tool (metres, radians); an SDF's table adds each joint's pitch (metres per radian)
    if len(data) not in (7 + 4 * n, 7 + 5 * n) or data[0] != n or not all(math.isfinite(x) for x in data):
        return None
    a = np.array(data[1:7 + 4 * n])
    pitch = np.array(data[7 + 4 * n:]) if len(data) == 7 + 5 * n else None
    try:
        table = DHModel(a[:4], a[4:-2].reshape(n, 4), a[-2:], model.types, pitch=pitch, names=model.names,
                        robot=model.robot, base_link=model.base_link, tip_link=model.tip_link, length_unit="m")
    except ModelError:
        return None
    Q = poe.sample_configurations(model, 16, np.random.default_rng(0), chain.lower, chain.upper)
    T, T_ref = dh_mod.fk(table, Q), poe.fk(model, Q)
    L = poe.length_scale(model)
    err = max(float(np.abs(T[:, :3, 3] - T_ref[:, :3, 3]).max()) / L, float(np.abs(T[:, :3, :3] - T_ref[:, :3, :3]).max()))
    # Rounding grows with the table's lengths (a near-parallel pair's long d): 1e-12 of their sum, at least of L.
    S = float(np.abs(table.joints[:, [1, 3]]).sum() + np.abs(table.base[[1, 3]]).sum() + abs(table.tool[1]))
    if err > 1e-12 * max(1.0, S / L):
        warnings.warn(f"{chain.path}: the D-H table stored in {stored_in} differs from the "
                      f"bodies by {err:.3g} (x reach); the table is converted from the bodies", InputNote,
                      stacklevel=3)
        return None
    return table
