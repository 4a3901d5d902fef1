"""The D-H JSON table (SPEC section 6, ``poe2dh/general-dh/v1``) and the aligned text table.

JSON numbers are written with full float64 precision, so a table in radians
round-trips exactly.  ``angle_unit: deg`` converts every angle (not pitch,
which stays length per radian).
"""

from __future__ import annotations

import math

import numpy as np

from .dh import DHModel, ModifiedDHModel, to_modified, to_standard
from .errors import InputError, ModelError
from .escape import visible
from .joints import HELICAL, PRISMATIC, TYPE_FROM_NAME, TYPE_NAMES
from .poe_files import _field, dumps, text_field

DH_SCHEMA = "poe2dh/general-dh/v1"
CONVENTIONS = ("standard", "modified")
ANGLE_UNITS = ("rad", "deg")

#: Field order of each row, per convention.
FIELDS = {
    "standard": {"base": ("theta", "d", "alpha", "a"), "joint": ("theta", "d", "alpha", "a"), "tool": ("theta", "d")},
    "modified": {"base": ("theta", "d"), "joint": ("alpha", "a", "theta", "d"), "tool": ("alpha", "a", "theta", "d")},
}
ANGLES = {"theta", "alpha"}
_DEG_PER_RAD = math.degrees(1.0)


def rad_from_deg(x: float) -> float:
    """Degrees -> radians as the inverse of the writer's math.degrees (x * 180/pi): divide by 180/pi.

    math.radians (x * pi/180) rounds differently, and a table in degrees then
    changed in the last digit on every read and write (about 5 % of angles);
    with the division, degrees(rad_from_deg(degrees(x))) == degrees(x) (no
    exception in 2e6 random angles), so a second read and write is byte-identical.
    """
    return float(x) / _DEG_PER_RAD


def _conv(x: float, name: str, angle_unit: str) -> float:
    x = float(x)
    if name in ANGLES and angle_unit == "deg":
        x = math.degrees(x)
    return x + 0.0


def to_dict(model: DHModel, convention: str = "standard", angle_unit: str = "rad") -> dict:
    """Standard D-H model -> JSON document in the given convention and angle unit."""
    if convention not in CONVENTIONS:
        raise InputError(f"unknown convention {convention!r} (expected standard or modified)")
    if angle_unit not in ANGLE_UNITS:
        raise InputError(f"unknown angle unit {angle_unit!r} (expected rad or deg)")
    m = model if convention == "standard" else to_modified(model)
    f = FIELDS[convention]

    def row(values, names):
        return {k: _conv(v, k, angle_unit) for k, v in zip(names, values)}

    joints = []
    for i in range(m.n):
        j = {"name": m.names[i], "type": TYPE_NAMES[m.types[i]], "pitch": float(m.pitch[i]) + 0.0,
             "scale": float(m.scale[i]) + 0.0}
        j.update(row(m.joints[i], f["joint"]))
        joints.append(j)
    return {
        "schema": DH_SCHEMA, "robot": m.robot, "base_link": m.base_link, "tip_link": m.tip_link,
        "convention": convention, "length_unit": m.length_unit, "angle_unit": angle_unit,
        "base": row(m.base, f["base"]), "joints": joints, "tool": row(m.tool, f["tool"]),
    }


def dumps_table(model: DHModel, convention: str = "standard", angle_unit: str = "rad") -> str:
    return dumps(to_dict(model, convention, angle_unit))


def _num(obj, key, where, angle_unit=None):
    val = _field(obj, key, where)
    if isinstance(val, bool) or not isinstance(val, (int, float)):
        raise InputError(f"{where}: field {key!r} must be a number")
    val = float(val)
    if not math.isfinite(val):
        raise InputError(f"{where}: field {key!r} is not finite")
    if key in ANGLES and angle_unit == "deg":
        val = rad_from_deg(val)
    return val


def from_dict(doc: dict, where: str) -> DHModel:
    """JSON document (either convention, either angle unit) -> standard DHModel."""
    if not isinstance(doc, dict):
        raise InputError(f"{where}: top level must be a JSON object")
    schema = _field(doc, "schema", where)
    if schema != DH_SCHEMA:
        raise InputError(f"{where}: unknown schema {schema!r} (expected {DH_SCHEMA!r})")
    convention = _field(doc, "convention", where)
    if convention not in CONVENTIONS:
        raise InputError(f"{where}: unknown convention {convention!r} (expected standard or modified)")
    au = doc.get("angle_unit", "rad")
    if au not in ANGLE_UNITS:
        raise InputError(f"{where}: unknown angle_unit {au!r} (expected rad or deg)")
    f = FIELDS[convention]
    base = [_num(_field(doc, "base", where), k, f"{where}: base", au) for k in f["base"]]
    tool = [_num(_field(doc, "tool", where), k, f"{where}: tool", au) for k in f["tool"]]
    jl = _field(doc, "joints", where)
    if not isinstance(jl, list) or not jl:
        raise InputError(f"{where}: 'joints' must be a non-empty list")
    rows, types, pitch, scale, names = [], [], [], [], []
    for i, j in enumerate(jl):
        jw = f"{where}: joints[{i}]"
        tname = _field(j, "type", jw)
        if tname not in TYPE_FROM_NAME:
            raise InputError(f"{jw}: unknown type {tname!r} (expected revolute, prismatic or helical)")
        t = TYPE_FROM_NAME[tname]
        types.append(t)
        names.append(text_field(j, "name", jw, f"joint{i + 1}"))
        pitch.append(_num(j, "pitch", jw) if (t == HELICAL or "pitch" in j) else 0.0)
        scale.append(_num(j, "scale", jw) if "scale" in j else 1.0)
        rows.append([_num(j, k, jw, au) for k in f["joint"]])
    if len(set(names)) != len(names):
        raise InputError(f"{where}: duplicate joint names")
    meta = dict(types=tuple(types), pitch=np.array(pitch), scale=np.array(scale), names=tuple(names),
                robot=text_field(doc, "robot", where, ""), base_link=text_field(doc, "base_link", where, "base"),
                tip_link=text_field(doc, "tip_link", where, "tool"),
                length_unit=text_field(doc, "length_unit", where, ""))
    return build(convention, base, rows, tool, meta, where)


def build(convention: str, base, rows, tool, meta: dict, where: str) -> DHModel:
    """Rows of either convention (angles in rad) -> standard DHModel; model errors name the file."""
    try:
        if convention == "standard":
            return DHModel(np.array(base), np.array(rows), np.array(tool), **meta)
        return to_standard(ModifiedDHModel(np.array(base), np.array(rows), np.array(tool), **meta))
    except ModelError as e:
        raise ModelError(f"{where}: {e}") from None


def _fmt(x: float, digits: int | None) -> str:
    x = float(x) + 0.0
    if digits is None:
        return repr(x)
    return f"{x:.{digits}g}"


def text_table(model: DHModel, convention: str = "standard", angle_unit: str = "rad",
               digits: int | None = 6) -> str:
    """Aligned table: header with robot, links, convention and units; base row, joint rows, tool row."""
    m = model if convention == "standard" else to_modified(model)
    f = FIELDS[convention]
    lu = model.length_unit or "length"
    unit = {"theta": angle_unit, "alpha": angle_unit, "d": lu, "a": lu}
    cols = ["row", "name", "type", "variable"] + [f"{k} [{unit[k]}]" for k in f["joint"]] + \
        [f"pitch [{lu}/rad]", "scale"]
    body = []

    def vals(values, names):
        return {k: _fmt(_conv(v, k, angle_unit), digits) for k, v in zip(names, values)}

    b = vals(m.base, f["base"])
    body.append(["base", visible(model.base_link), "-", "-"] + [b.get(k, "-") for k in f["joint"]] + ["-", "-"])
    for i in range(m.n):
        t = m.types[i]
        var = {"R": "theta", "P": "d", "H": "theta, d"}[t]
        r = vals(m.joints[i], f["joint"])
        body.append([str(i + 1), visible(m.names[i]), TYPE_NAMES[t], var] + [r[k] for k in f["joint"]] +
                    [_fmt(m.pitch[i], digits) if t == HELICAL else "0" if t != PRISMATIC else "-",
                     _fmt(m.scale[i], digits)])
    tl = vals(m.tool, f["tool"])
    body.append(["tool", visible(model.tip_link), "-", "-"] + [tl.get(k, "-") for k in f["joint"]] + ["-", "-"])
    widths = [max(len(r[c]) for r in [cols] + body) for c in range(len(cols))]
    head = (f"# {visible(model.robot or 'robot')}: {visible(model.base_link)} -> {visible(model.tip_link)}, {m.n} joints, "
            f"{convention} D-H ({'Rx(alpha) Tx(a) Rz(theta) Tz(d) per row' if convention == 'modified' else 'Rz(theta) Tz(d) Rx(alpha) Tx(a) per row'}), "
            f"lengths in {lu}, angles in {angle_unit}; the joint variable moves the 'variable' column of its own row")
    lines = [head, "  ".join(c.ljust(w) for c, w in zip(cols, widths)).rstrip()]
    for r in body:
        lines.append("  ".join(c.ljust(w) if k < 4 else c.rjust(w) for k, (c, w) in enumerate(zip(r, widths))).rstrip())
    return "\n".join(lines) + "\n"
