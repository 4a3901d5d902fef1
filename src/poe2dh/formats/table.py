"""The D-H table as rows: conventions, fields, units and joint-variable terms that every table writer shares."""

from __future__ import annotations

import math
import warnings

import numpy as np

from poe2dh.core.dh import DHModel, ModifiedDHModel, to_modified, to_standard
from poe2dh.core.joints import HELICAL, PRISMATIC, REVOLUTE, TYPE_NAMES
from poe2dh.errors import InputError, InputNote, ModelError
from poe2dh.textio import escape

__all__ = ['ExportNote']


#: The row expression of each convention, for headers.
ROW_FORM = {"standard": "Rz(theta) Tz(d) Rx(alpha) Tx(a)", "modified": "Rx(alpha) Tx(a) Rz(theta) Tz(d)",
            "hayati": "Rz(theta) Tz(d) Rx(alpha) Tx(a) for a dh step, Tx(x) Ty(y) Rx(alpha) Ry(beta) for a hayati step"}


class ExportNote(UserWarning):
    """Something about an export the user should know (e.g. lengths of unknown unit written to a URDF as metres)."""


def num_text(x: float, precision: int | None) -> str:
    """Full precision (repr round-trips) or ``precision`` significant digits; never -0."""
    x = float(x) + 0.0
    if precision is None:
        return repr(x)
    s = f"{x:.{precision}g}"
    return "0" if float(s) == 0 else s


def rounded(x: float, precision: int | None) -> float:
    return float(x) + 0.0 if precision is None else float(num_text(x, precision)) + 0.0


def table_rows(model: DHModel, convention: str, angle_unit: str) -> list[dict]:
    """Base, joint and tool rows in the convention's joint field order; absent fields are None.

    Each row: label ('base', '1'..'n', 'tool'), name, type ('' for base/tool),
    values {field: number or None}, and for joints the index, one-letter type,
    pitch and scale.
    """
    doc = to_dict(model, convention, angle_unit)
    fields = FIELDS[convention]["joint"]
    # step: "dh"/"hayati" per row of a hayati table (None for the tool row and the other conventions)
    steps = list(model.kinds) + [None] if convention == "hayati" else [None] * (model.n + 2)
    rows = [dict(label="base", name=model.base_link, type="", kind=None, step=steps[0],
                 values={k: doc["base"].get(k) for k in fields})]
    for i, j in enumerate(doc["joints"]):
        rows.append(dict(label=str(i + 1), name=j["name"], type=j["type"], kind=model.types[i], index=i + 1,
                         pitch=j["pitch"], scale=j["scale"], step=steps[i + 1], values={k: j.get(k) for k in fields},
                         lower=j.get("lower"), upper=j.get("upper")))
    rows.append(dict(label="tool", name=model.tip_link, type="", kind=None, step=None,
                     values={k: doc["tool"].get(k) for k in fields}))
    return rows


def field_units(model: DHModel, angle_unit: str, esc=escape.visible) -> dict:
    """{field: its unit}, the length unit through esc (the writer's escape for the place it goes)."""
    lu = esc(model.length_unit) or "length"
    return {"theta": angle_unit, "alpha": angle_unit, "beta": angle_unit, "d": lu, "a": lu, "x": lu, "y": lu}


def variable_field(kind: str) -> str:
    """Which column joint i's variable adds to."""
    return {REVOLUTE: "theta", PRISMATIC: "d", HELICAL: "theta+d"}[kind]


def _q_terms(row: dict, angle_unit: str, precision: int | None) -> dict:
    """{field: coefficient text} of q_i in the row's variable cells ('' for a coefficient of 1)."""
    s, kind = row["scale"], row["kind"]

    def coef(c):
        return "" if c == 1.0 else num_text(c, precision) + " "

    if kind == REVOLUTE:
        return {"theta": coef(s)}
    if kind == PRISMATIC:
        return {"d": coef(s)}
    # Helical: d grows by s h q_rad; with the table in degrees q is in degrees too.
    per = math.pi / 180 if angle_unit == "deg" else 1.0
    return {"theta": coef(s), "d": coef(s * row["pitch"] * per)}


def _expression(value: float, coef: str, q: str, precision: int | None) -> str:
    """'q1', '2 q1 + 0.5', 'q1 - 1.5708': the cell of a joint variable with its zero offset."""
    off = num_text(value, precision)
    term = f"{coef}{q}"
    if float(off) == 0:
        return term
    return f"{term} - {off[1:]}" if off.startswith("-") else f"{term} + {off}"


def one_line(s) -> str:
    return " ".join(escape.visible(s).split())


def header_line(model: DHModel, convention: str, angle_unit: str) -> str:
    """One line naming robot, links, convention and units (names flattened: it goes into comments)."""
    lu = one_line(model.length_unit) or "unspecified units"
    name = "parallel-safe (hayati)" if convention == "hayati" else convention
    return (f"{one_line(model.robot) or 'robot'}: {one_line(model.base_link)} -> {one_line(model.tip_link)}, "
            f"{model.n} joints, "
            f"{name} D-H (row = {ROW_FORM[convention]}), lengths in {lu}, angles in {angle_unit}")


def meta_lines(model: DHModel, convention: str, angle_unit: str) -> list[tuple[str, str]]:
    """(key, value) metadata of the table; values on one line (a name cannot break a header)."""
    return [("schema", DH_SCHEMA), ("robot", one_line(model.robot)), ("base_link", one_line(model.base_link)),
            ("tip_link", one_line(model.tip_link)), ("convention", convention),
            ("length_unit", one_line(model.length_unit)), ("angle_unit", angle_unit)]


def table_cells(model: DHModel, convention: str, angle_unit: str, precision: int | None, q_fmt, dash: str):
    """Per row: (label, name, type, [cell per field]); joint variable cells read 'q_i + offset'."""
    fields = FIELDS[convention]["joint"]
    out = []
    for r in table_rows(model, convention, angle_unit):
        cells = []
        terms = _q_terms(r, angle_unit, precision) if r["kind"] else {}
        for k in fields:
            v = r["values"][k]
            if v is None and k in terms:  # a hayati step has no d: a prismatic variable is d = q alone
                cells.append(_expression(0.0, terms[k], q_fmt(r["index"]), precision))
            elif v is None:
                cells.append(dash)
            elif k in terms:
                cells.append(_expression(v, terms[k], q_fmt(r["index"]), precision))
            else:
                cells.append(num_text(v, precision))
        if convention == "hayati":  # the step kind leads the row's cells
            cells.insert(0, r["step"] or dash)
        out.append((r["label"], r["name"], r["type"] or "fixed", cells))
    return out


def q_units(model: DHModel, angle_unit: str, esc=escape.visible) -> str:
    kinds = set(model.types)
    parts = []
    if kinds & {REVOLUTE, HELICAL}:
        parts.append(f"{angle_unit} for revolute{' and helical' if HELICAL in kinds else ''} joints")
    if PRISMATIC in kinds:
        parts.append(f"{esc(model.length_unit) or 'length'} for prismatic joints")
    return " and ".join(parts)


#: How to go on when a format cannot hold a joint scale, or a helical joint (the machine tables hold both).
SCALE_WAYS = ("convert with --unit-scale for the nearest model with every scale 1 (the FK change is reported), "
              "calibrate with --fix-scale, or write a JSON, CSV or YAML table, which keeps the scales")
HELICAL_WAYS = ("convert with --as-revolute for the nearest model without pitches (the FK change is reported), "
                "or write a JSON, CSV or YAML table, which keeps them")


def no_scale(model: DHModel, fmt: str) -> None:
    for i in range(model.n):
        if model.scale[i] != 1.0:
            raise InputError(f"joint {i + 1} ({model.names[i]!r}) has scale {float(model.scale[i])!r}; "
                             f"{fmt} has no joint scale (the joint variable would read s*q); {SCALE_WAYS}")


def unique_name(base: str, taken: set) -> str:
    name = base
    while name in taken:
        name += "_"
    taken.add(name)
    return name


def no_helical(model: DHModel, why: str) -> None:
    """InputError naming the first helical joint, for formats that cannot express one."""
    for i, t in enumerate(model.types):
        if t == HELICAL:
            raise InputError(f"joint {i + 1} ({model.names[i]!r}) is helical; {why}; {HELICAL_WAYS}")


# ---------------------------------------------------------------------------- URDF
DH_SCHEMA = "poe2dh/general-dh/v1"


CONVENTIONS = ("standard", "modified")


#: Every table convention: the D-H ones and the parallel-safe mixed table (a HayatiModel, not a DHModel).
TABLE_CONVENTIONS = CONVENTIONS + ("hayati",)


ANGLE_UNITS = ("rad", "deg")


#: Field order of each row, per convention.
FIELDS = {
    "standard": {"base": ("theta", "d", "alpha", "a"), "joint": ("theta", "d", "alpha", "a"), "tool": ("theta", "d")},
    "modified": {"base": ("theta", "d"), "joint": ("alpha", "a", "theta", "d"), "tool": ("alpha", "a", "theta", "d")},
    # hayati: the columns of both step kinds; a dh row leaves x, y, beta empty, a hayati row theta, d, a.
    "hayati": {"base": ("theta", "d", "alpha", "a", "x", "y", "beta"),
               "joint": ("theta", "d", "alpha", "a", "x", "y", "beta"), "tool": ("theta", "d")},
}


ANGLES = {"theta", "alpha", "beta"}


_DEG_PER_RAD = math.degrees(1.0)


def rad_from_deg(x: float) -> float:
    """Degrees -> radians as the inverse of the writer's math.degrees (x * 180/pi): divide by 180/pi.

    math.radians (x * pi/180) rounds differently, and a table in degrees then
    changed in the last digit on every read and write (about 5 % of angles);
    with the division, degrees(rad_from_deg(degrees(x))) == degrees(x) (no
    exception in 2e6 random angles), so a second read and write is byte-identical.
    """
    return float(x) / _DEG_PER_RAD


def field_value(x: float, name: str, angle_unit: str) -> float:
    x = float(x)
    if name in ANGLES and angle_unit == "deg":
        x = math.degrees(x)
    return x + 0.0


def to_dict(model: DHModel, convention: str = "standard", angle_unit: str = "rad") -> dict:
    """Standard D-H model (or HayatiModel, convention "hayati") -> JSON document in the convention and angle unit."""
    if convention == "hayati":
        return _hayati_dict(model, angle_unit)
    if convention not in CONVENTIONS:
        raise InputError(f"unknown convention {convention!r} (expected standard or modified)")
    if angle_unit not in ANGLE_UNITS:
        raise InputError(f"unknown angle unit {angle_unit!r} (expected rad or deg)")
    m = model if convention == "standard" else to_modified(model)
    f = FIELDS[convention]

    def row(values, names):
        return {k: field_value(v, k, angle_unit) for k, v in zip(names, values)}

    joints = []
    for i in range(m.n):
        j = {"name": m.names[i], "type": TYPE_NAMES[m.types[i]], "pitch": float(m.pitch[i]) + 0.0,
             "scale": float(m.scale[i]) + 0.0}
        j.update(row(m.joints[i], f["joint"]))
        j.update(_limit_fields(m, i, angle_unit))
        joints.append(j)
    return {
        "schema": DH_SCHEMA, "robot": m.robot, "base_link": m.base_link, "tip_link": m.tip_link,
        "convention": convention, "length_unit": m.length_unit, "angle_unit": angle_unit,
        "base": row(m.base, f["base"]), "joints": joints, "tool": row(m.tool, f["tool"]),
    }


def _hayati_dict(table, angle_unit: str) -> dict:
    """HayatiModel -> JSON document: a hayati row has x, y, alpha, beta; a dh row theta, d, alpha, a."""
    from poe2dh.core.hayati import HayatiModel, PARAMETERS

    if not isinstance(table, HayatiModel):
        raise InputError("the hayati convention writes a HayatiModel (poe2dh.conversion.hayati.poe_to_hayati)")
    if angle_unit not in ANGLE_UNITS:
        raise InputError(f"unknown angle unit {angle_unit!r} (expected rad or deg)")

    def row(kind, values):
        return {k: field_value(v, k, angle_unit) for k, v in zip(PARAMETERS[kind], values)}

    joints = []
    for i in range(table.n):
        j = {"name": table.names[i], "type": TYPE_NAMES[table.types[i]], "pitch": float(table.pitch[i]) + 0.0,
             "scale": float(table.scale[i]) + 0.0}
        j.update(row(table.kinds[i + 1], table.joints[i]))
        j.update(_limit_fields(table, i, angle_unit))
        joints.append(j)
    return {
        "schema": DH_SCHEMA, "robot": table.robot, "base_link": table.base_link, "tip_link": table.tip_link,
        "convention": "hayati", "length_unit": table.length_unit, "angle_unit": angle_unit,
        "base": row(table.kinds[0], table.base), "joints": joints,
        "tool": {k: field_value(v, k, angle_unit) for k, v in zip(("theta", "d"), table.tool)},
    }


def hayati_fields(keys, where: str) -> tuple[tuple, str, bool]:
    """(fields, kind, polar) of one row of a hayati table with the given keys, by the reading rule: a row
    with beta is a hayati step (x, y, alpha, beta, or Hayati's polar theta, a, alpha, beta), else a dh step."""
    from poe2dh.core.hayati import DH_STEP, HAYATI_STEP, PARAMETERS, hayati_row_fields

    if "beta" not in keys:
        return PARAMETERS[DH_STEP], DH_STEP, False
    fields, polar = hayati_row_fields(keys, where)  # a ModelError (an InputError) naming where, if both forms
    return fields, HAYATI_STEP, polar


def _limit_fields(m, i: int, angle_unit: str) -> dict:
    """Joint i's finite limits as {'lower': .., 'upper': ..} in q's unit (angle unit for R/H, length unit for P)."""
    if m.lower is None:
        return {}
    deg = angle_unit == "deg" and m.types[i] != PRISMATIC
    out = {}
    for k, v in (("lower", m.lower[i]), ("upper", m.upper[i])):
        if math.isfinite(v):
            out[k] = (math.degrees(v) if deg else float(v)) + 0.0
    return out


def with_limits(model, limits: dict | None):
    """The model with position limits from {joint name: (lower, upper, ...)} (URDF values: rad, m) when it has none.

    Joint limits live on the table (``lower``/``upper``, in q's unit); this is
    how a caller holding the URDF reader's dictionary puts them there.
    """
    if not limits or model.lower is not None:
        return model
    from dataclasses import replace

    lows = [(limits.get(nm) or (None,))[0] for nm in model.names]
    ups = [(limits.get(nm) or (None, None))[1] for nm in model.names]
    for i, (lo, up) in enumerate(zip(lows, ups)):
        if lo is not None and up is not None and not lo < up:  # URDF: lower >= upper means no limits
            lows[i] = ups[i] = None
    lower, upper = limits_from_fields(lows, ups)
    return model if lower is None else replace(model, lower=lower, upper=upper)


def joint_limits(model, i: int, k: float = 1.0):
    """(lower, upper) of joint i, prismatic lengths times k, or (None, None) when either is unbounded."""
    if model.lower is None or not (math.isfinite(model.lower[i]) and math.isfinite(model.upper[i])):
        return None, None
    kk = k if model.types[i] == PRISMATIC else 1.0
    return float(model.lower[i]) * kk, float(model.upper[i]) * kk


def limits_from_fields(lows: list, ups: list):
    """Per-joint limits read from a file (None where absent) -> (lower, upper) arrays, or (None, None) if none."""
    if all(x is None for x in lows + ups):
        return None, None
    return (np.array([-math.inf if x is None else x for x in lows]),
            np.array([math.inf if x is None else x for x in ups]))


def build(convention: str, base, rows, tool, meta: dict, where: str, kinds: tuple = (), polar: tuple = ()):
    """Rows of a convention (angles in rad) -> standard DHModel, or HayatiModel (kinds: base's, then each row's).

    ``polar[k]`` marks a hayati step k given in Hayati's polar form: the rows are rewritten as the same
    transforms with Cartesian steps, and an InputNote says so (naming the file and the rows).
    """
    try:
        if convention == "hayati":
            from poe2dh.core.hayati import HayatiModel, cartesian_steps, polar_note

            if any(polar):
                steps, tool = cartesian_steps(kinds, [base] + list(rows), polar, tool)
                base, rows = steps[0], steps[1:]
                labels = ["base"] + list(meta.get("names") or [f"joint{i + 1}" for i in range(len(rows))])
                warnings.warn(polar_note(where, [lb for lb, p in zip(labels, polar) if p]), InputNote, stacklevel=3)
            return HayatiModel(np.array(base, dtype=float), np.array(rows, dtype=float).reshape(len(rows), 4),
                               np.array(tool, dtype=float), kinds=tuple(kinds), **meta)
        if convention == "standard":
            return DHModel(np.array(base), np.array(rows), np.array(tool), **meta)
        return to_standard(ModifiedDHModel(np.array(base), np.array(rows), np.array(tool), **meta))
    except ModelError as e:
        raise ModelError(f"{where}: {e}") from None
