"""D-H table as JSON (``poe2dh/general-dh/v1``): reader and writer."""

from __future__ import annotations

import json
import math

import numpy as np

from poe2dh.core.dh import DHModel
from poe2dh.core.joints import HELICAL, PRISMATIC, TYPE_FROM_NAME
from poe2dh.errors import InputError
from poe2dh.formats.document import field, text_field
from poe2dh.textio.files import dumps
from poe2dh.formats.table import (
    ANGLES,
    ANGLE_UNITS,
    DH_SCHEMA,
    FIELDS,
    TABLE_CONVENTIONS,
    build,
    hayati_fields,
    limits_from_fields,
    rad_from_deg,
    rounded,
    to_dict,
)

__all__ = ['json_text']


def json_text(model: DHModel, convention: str = "standard", angle_unit: str = "rad",
              precision: int | None = None) -> str:
    """The poe2dh/general-dh/v1 JSON document; full precision by default, else every number rounded to ``precision`` digits."""
    if precision is None:
        return dumps_table(model, convention, angle_unit)
    doc = to_dict(model, convention, angle_unit)

    def rnd(x):
        if isinstance(x, dict):
            return {k: rnd(v) for k, v in x.items()}
        if isinstance(x, list):
            return [rnd(v) for v in x]
        return rounded(x, precision) if isinstance(x, float) else x

    return json.dumps(rnd(doc), indent=2) + "\n"


def dumps_table(model: DHModel, convention: str = "standard", angle_unit: str = "rad") -> str:
    return dumps(to_dict(model, convention, angle_unit))


def _num(obj, key, where, angle_unit=None):
    val = field(obj, key, where)
    if isinstance(val, bool) or not isinstance(val, (int, float)):
        raise InputError(f"{where}: field {key!r} must be a number")
    val = float(val)
    if not math.isfinite(val):
        raise InputError(f"{where}: field {key!r} is not finite")
    if key in ANGLES and angle_unit == "deg":
        val = rad_from_deg(val)
    return val


def from_dict(doc: dict, where: str):
    """JSON document (any convention, either angle unit) -> standard DHModel, or HayatiModel for "hayati".

    In a hayati table a row (base or joint) with "beta" is a hayati step
    (x, y, alpha, beta; or Hayati's polar theta, a, alpha, beta, rewritten as
    the same transforms with a note), a row without it a D-H step (theta, d, alpha, a).
    """
    if not isinstance(doc, dict):
        raise InputError(f"{where}: top level must be a JSON object")
    schema = field(doc, "schema", where)
    if schema != DH_SCHEMA:
        raise InputError(f"{where}: unknown schema {schema!r} (expected {DH_SCHEMA!r})")
    convention = field(doc, "convention", where)
    if convention not in TABLE_CONVENTIONS:
        raise InputError(f"{where}: unknown convention {convention!r} (expected standard, modified or hayati)")
    au = doc.get("angle_unit", "rad")
    if au not in ANGLE_UNITS:
        raise InputError(f"{where}: unknown angle_unit {au!r} (expected rad or deg)")
    f = FIELDS[convention]
    hayati = convention == "hayati"
    kinds, polar = [], []

    def fields(obj, part):
        """The row's fields: fixed by the convention, or in a hayati table by whether the row has beta."""
        if not hayati or part == "tool":
            return f[part]
        row = f"{where}: {'base' if part == 'base' else 'joints[' + str(len(kinds) - 1) + ']'}"
        keys = obj.keys() if isinstance(obj, dict) else ()
        if "beta" in keys and "d" in keys:
            raise InputError(f"{row}: a hayati step (a row with 'beta') has no 'd'")
        if "beta" not in keys and {"x", "y"} & set(keys):
            raise InputError(f"{row}: a row with x, y is a hayati step and needs 'beta' (a row without it is a "
                             "dh step: theta, d, alpha, a)")
        names, kind, is_polar = hayati_fields(keys, row)
        kinds.append(kind)
        polar.append(is_polar)
        return names

    bobj = field(doc, "base", where)
    base = [_num(bobj, k, f"{where}: base", au) for k in fields(bobj, "base")]
    tool = [_num(field(doc, "tool", where), k, f"{where}: tool", au) for k in f["tool"]]
    jl = field(doc, "joints", where)
    if not isinstance(jl, list) or not jl:
        raise InputError(f"{where}: 'joints' must be a non-empty list")
    rows, types, pitch, scale, names, lows, ups = [], [], [], [], [], [], []
    for i, j in enumerate(jl):
        jw = f"{where}: joints[{i}]"
        tname = field(j, "type", jw)
        if not isinstance(tname, str) or tname not in TYPE_FROM_NAME:
            raise InputError(f"{jw}: unknown type {tname!r} (expected revolute, prismatic or helical)")
        t = TYPE_FROM_NAME[tname]
        types.append(t)
        names.append(text_field(j, "name", jw, f"joint{i + 1}"))
        pitch.append(_num(j, "pitch", jw) if (t == HELICAL or "pitch" in j) else 0.0)
        scale.append(_num(j, "scale", jw) if "scale" in j else 1.0)
        rows.append([_num(j, k, jw, au) for k in fields(j, "joint")])
        deg = au == "deg" and t != PRISMATIC  # a prismatic joint's limits are lengths
        lows.append((rad_from_deg if deg else float)(_num(j, "lower", jw)) if "lower" in j else None)
        ups.append((rad_from_deg if deg else float)(_num(j, "upper", jw)) if "upper" in j else None)
    if len(set(names)) != len(names):
        raise InputError(f"{where}: duplicate joint names")
    meta = dict(types=tuple(types), pitch=np.array(pitch), scale=np.array(scale), names=tuple(names),
                robot=text_field(doc, "robot", where, ""), base_link=text_field(doc, "base_link", where, "base"),
                tip_link=text_field(doc, "tip_link", where, "tool"),
                length_unit=text_field(doc, "length_unit", where, ""))
    meta["lower"], meta["upper"] = limits_from_fields(lows, ups)
    return build(convention, base, rows, tool, meta, where, tuple(kinds), tuple(polar))
