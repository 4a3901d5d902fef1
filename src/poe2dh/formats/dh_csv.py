"""D-H table as CSV: reader and writer."""

from __future__ import annotations

import csv
import io
import math
import re

import numpy as np

from poe2dh.core.dh import DHModel
from poe2dh.core.joints import HELICAL, PRISMATIC, REVOLUTE, TYPE_FROM_NAME
from poe2dh.errors import InputError
from poe2dh.textio import escape
from poe2dh.core.units import check_unit
from poe2dh.textio.files import check_text, is_number
from poe2dh.formats.table import (
    ANGLES,
    DH_SCHEMA,
    FIELDS,
    ROW_FORM,
    TABLE_CONVENTIONS,
    build,
    field_units,
    hayati_fields,
    limits_from_fields,
    meta_lines,
    num_text,
    rad_from_deg,
    table_rows,
    variable_field,
)

__all__ = ['csv_text', 'is_dh_csv', 'dh_from_csv']


def csv_text(model: DHModel, convention: str = "standard", angle_unit: str = "rad",
             precision: int | None = None) -> str:
    """D-H CSV: '# key: value' metadata lines, a header with units, rows base, 1..n, tool.

    Columns: row, name, type, variable (the column the joint variable adds
    to), the convention's four fields in its order, pitch, scale.  Fields a
    base or tool row does not have are empty.  Convention "hayati" takes a
    HayatiModel and adds a 'step' column (dh or hayati) after 'variable'; the
    columns are then theta, d, alpha, a, x, y, beta, a row leaving empty what its
    step does not have (x, y, beta of a dh step; theta, d, a of a hayati step).
    """
    fields = FIELDS[convention]["joint"]
    unit = field_units(model, angle_unit)
    lu = escape.visible(model.length_unit) or "length"
    out = io.StringIO()
    limits = model.lower is not None  # optional columns: joint limits in q's unit, empty where unbounded
    for k, v in meta_lines(model, convention, angle_unit):
        if k == "convention":
            v = f"{v}  (row = {ROW_FORM[convention]}; the joint variable adds to the column named in 'variable')"
        out.write(f"# {k}: {v}\n")
    w = csv.writer(out, lineterminator="\n")
    step = ["step"] if convention == "hayati" else []
    w.writerow(["row", "name", "type", "variable"] + step + [f"{k} [{unit[k]}]" for k in fields] +
               [f"pitch [{lu}/rad]", "scale"] + (["lower", "upper"] if limits else []))
    for r in table_rows(model, convention, angle_unit):
        cells = [r["label"], escape.csv_name(r["name"]), r["type"], variable_field(r["kind"]) if r["kind"] else ""]
        cells += [r["step"] or ""] if step else []
        cells += ["" if r["values"][k] is None else num_text(r["values"][k], precision) for k in fields]
        if r["kind"]:
            cells += [num_text(r["pitch"], precision), num_text(r["scale"], precision)]
        else:
            cells += ["", ""]
        if limits:
            cells += ["" if r.get(k) is None else num_text(r[k], precision) for k in ("lower", "upper")]
        w.writerow(cells)
    return out.getvalue()


COLUMNS = ("row", "name", "type", "variable", "step", "theta", "d", "alpha", "a", "x", "y", "beta", "pitch", "scale",
           "lower", "upper")


#: The numeric cells of a step row, and those only a hayati table has.
STEP_CELLS = ("theta", "d", "alpha", "a", "x", "y", "beta")


_HAYATI_ONLY = ("x", "y", "beta")


META_KEYS = ("schema", "robot", "base_link", "tip_link", "convention", "length_unit", "angle_unit")


_HEAD = re.compile(r"^\s*([A-Za-z_]+)\s*(?:\[\s*([^\]]*?)\s*\])?\s*$")


_PI = re.compile(r"(?a)^([+-]?)\s*(\d+(?:\.\d*)?(?:[eE][+-]?\d+)?|\.\d+)?\s*\*?\s*(?:pi|π)\s*(?:/\s*(\d+(?:\.\d*)?))?$")


_TYPE_LETTER = {"r": REVOLUTE, "p": PRISMATIC, "h": HELICAL}


def _content_lines(text: str):
    """(line number, line) of the lines that are not blank and not '#' comments."""
    for k, line in enumerate(text.splitlines(), 1):
        if line.strip() and not line.lstrip().startswith("#"):
            yield k, line


def _header_names(line: str) -> list[str]:
    cells = next(csv.reader([line]))
    out = []
    for c in cells:
        m = _HEAD.match(c)
        out.append(m.group(1).lower() if m else c.strip().lower())
    return out


def is_dh_csv(text: str) -> bool:
    """True when the first content line is a header naming theta and alpha (a POE matrix is numbers only)."""
    for _, line in _content_lines(text):
        names = _header_names(line)
        return "theta" in names and "alpha" in names
    return False


def _number(cell: str, where: str, angle: bool) -> float:
    """A float, or for angles a multiple of pi such as 'pi/2' or '-2*pi/3'."""
    s = cell.strip()
    if is_number(s):
        x = float(s)
    else:
        m = _PI.match(s) if angle else None
        if not m:
            raise InputError(f"{where}: not a number: {cell!r}")
        sign = -1.0 if m.group(1) == "-" else 1.0
        coef = float(m.group(2)) if m.group(2) else 1.0
        den = float(m.group(3)) if m.group(3) else 1.0
        if den == 0:
            raise InputError(f"{where}: division by zero in {cell!r}")
        x = sign * coef * math.pi / den
    if not math.isfinite(x):
        raise InputError(f"{where}: {cell!r} is not finite")
    return x


def _limit(cell, where: str, angle: bool, deg: bool):
    """An optional limit cell: None when empty, radians when the table is in degrees (pi forms for radians)."""
    if not cell:
        return None
    x = _number(cell, where, angle and not deg)
    return rad_from_deg(x) if deg else x


def _metadata(text: str, where: str) -> dict:
    meta = {}
    for k, line in enumerate(text.splitlines(), 1):
        s = line.strip()
        if not s.startswith("#"):
            continue
        key, sep, value = s[1:].partition(":")
        key = key.strip().lower()
        if sep and key in META_KEYS:
            value = value.strip()
            if key in ("convention", "angle_unit"):
                value = value.split()[0].lower() if value.split() else ""
            # Two '# convention:' lines: which one the writer meant is unknown, so refuse.
            if len(value) > 256:
                raise InputError(f"{where}:{k}: '# {key}:' is {len(value)} characters long (at most 256)")
            if key in meta:
                raise InputError(f"{where}:{k}: a second '# {key}:' line (the first is {meta[key]!r})")
            if key in ("robot", "base_link", "tip_link"):  # written by escape.visible: read its escapes back
                value = check_text(escape.unvisible(value), f"{where}:{k}: '# {key}:'")
            meta[key] = value
    return meta


def _columns(head_no: int, head_line: str, where: str) -> tuple[list, dict]:
    """(column names, {column: unit in its [brackets]}) of the header line; InputError on an unknown or repeated one."""
    cols, units = [], {}
    for c in next(csv.reader([head_line])):
        m = _HEAD.match(c)
        name = m.group(1).lower() if m else c.strip().lower()
        if name not in COLUMNS:
            raise InputError(f"{where}:{head_no}: unknown column {c.strip()!r} (expected some of {', '.join(COLUMNS)})")
        if name in cols:
            raise InputError(f"{where}:{head_no}: column {name!r} appears twice")
        cols.append(name)
        if m and m.group(2):
            units[name] = m.group(2)
    for need in ("theta", "d", "alpha", "a"):
        if need not in cols:
            raise InputError(f"{where}:{head_no}: no {need!r} column (a D-H table needs theta, d, alpha and a)")
    return cols, units


def _convention(meta: dict, cols: list, head_no: int, where: str) -> str:
    """The '# convention:' line's, checked against the columns (only a hayati table has step, x, y, beta)."""
    convention = meta.get("convention")
    if convention is None:
        raise InputError(f"{where}: no '# convention: standard' (or modified) line; a D-H table is ambiguous "
                         "without it")
    if convention not in TABLE_CONVENTIONS:
        raise InputError(f"{where}: unknown convention {convention!r} (expected standard, modified or hayati)")
    extra = [c for c in ("step",) + _HAYATI_ONLY if c in cols]
    if convention != "hayati" and extra:
        raise InputError(f"{where}:{head_no}: a {convention} D-H table has no "
                         f"{extra[0]} column (it belongs to the hayati convention)")
    return convention


def _table_units(meta: dict, units: dict, where: str) -> tuple[str, str]:
    """(angle unit, length unit) the header's [units] and the metadata lines agree on; InputError otherwise."""
    angle_units = {units[k].lower() for k in ("theta", "alpha", "beta") if k in units}
    if meta.get("angle_unit"):
        angle_units.add(meta["angle_unit"])
    if len(angle_units) > 1:
        raise InputError(f"{where}: angle units disagree ({', '.join(sorted(angle_units))})")
    if not angle_units:
        raise InputError(f"{where}: angle unit not given: write 'theta [rad]' or 'theta [deg]' in the header "
                         "or a '# angle_unit: rad' line")
    au = angle_units.pop()
    if au not in ("rad", "deg"):
        raise InputError(f"{where}: unknown angle unit {au!r} (expected rad or deg)")
    length_units = {units[k] for k in ("d", "a", "x", "y") if k in units}
    if len(length_units) > 1:
        raise InputError(f"{where}: length units of {', '.join(k for k in ('d', 'a', 'x', 'y') if k in units)} "
                         f"disagree ({', '.join(sorted(length_units))})")
    lu = length_units.pop() if length_units else ""
    if meta.get("length_unit") and lu and meta["length_unit"] != lu:
        raise InputError(f"{where}: length unit {lu!r} in the header but {meta['length_unit']!r} in the metadata")
    return au, check_unit(lu or meta.get("length_unit", ""), where)


class _Steps:
    """Which fields each row holds: the convention's, or in a hayati table its step's (kinds and polar, in row order)."""

    def __init__(self, convention: str):
        self.convention, self.fields, self.kinds, self.polar = convention, dict(FIELDS[convention]), [], []

    def of(self, cell: dict, lw: str, label: str):
        """A hayati table's row fields (its step's), the kind appended to kinds; the convention's otherwise."""
        if self.convention != "hayati":
            return self.fields[label]
        kind = (cell.get("step") or ("hayati" if cell.get("beta") else "dh")).lower()
        if kind not in ("dh", "hayati"):
            raise InputError(f"{lw}: unknown step {cell['step']!r} (expected dh or hayati)")
        if kind == "hayati" and cell.get("d") and _number(cell["d"], f"{lw}: d", False) != 0:
            raise InputError(f"{lw}: a hayati step has no d (its row form is Tx(x) Ty(y) Rx(alpha) Ry(beta))")
        for k in _HAYATI_ONLY:
            if kind == "dh" and cell.get(k) and _number(cell[k], f"{lw}: {k}", k in ANGLES) != 0:
                raise InputError(f"{lw}: a dh step has no {k} (write step 'hayati' for a hayati step)")
        # a hayati row's filled cells decide between x, y and Hayati's polar theta, a
        keys = {k for k in ("theta", "a", "x", "y") if cell.get(k)} | {"beta"} if kind == "hayati" else ()
        names, _, is_polar = hayati_fields(keys, lw)
        self.kinds.append(kind)
        self.polar.append(is_polar)
        return names


def _cells(line: str, cols: list, lw: str) -> dict:
    """{column: its stripped cell} of a body line (a name's escapes read back)."""
    cells = next(csv.reader([line]))
    if len(cells) > len(cols) and any(c.strip() for c in cells[len(cols):]):
        raise InputError(f"{lw}: {len(cells)} cells for {len(cols)} columns")
    cells = [c.strip() for c in cells] + [""] * (len(cols) - len(cells))
    cell = dict(zip(cols, cells))
    if "name" in cell:
        cell["name"] = check_text(escape.csv_name_read(cell["name"]), f"{lw}: name")
    return cell


def _end_row(cell: dict, lw: str, label: str, fields, convention: str) -> list:
    """The base or tool row's values in its fields (empty cells 0); InputError for a non-zero cell it has not."""
    values = {}
    for k in STEP_CELLS:
        if k not in cell:
            continue
        if k in fields:
            values[k] = _number(cell[k], f"{lw}: {k}", k in ANGLES) if cell[k] else 0.0
        elif cell[k] and _number(cell[k], f"{lw}: {k}", k in ANGLES) != 0:
            owner = "joint 1's row" if label == "base" else "the tool row of the other convention"
            raise InputError(f"{lw}: the {convention} {label} row has no {k} (it belongs to {owner})")
    return [values[k] for k in fields]


def _joint_type(cell: dict, lw: str) -> str:
    """R, P or H: the type cell (a name or a letter), else what the variable cell says it moves."""
    t = cell.get("type", "").lower()
    if t in TYPE_FROM_NAME:
        return TYPE_FROM_NAME[t]
    if t in _TYPE_LETTER:
        return _TYPE_LETTER[t]
    if t == "":
        var = cell.get("variable", "").lower()
        return PRISMATIC if var == "d" else HELICAL if var in ("theta+d", "theta, d") else REVOLUTE
    raise InputError(f"{lw}: unknown joint type {cell['type']!r} (expected revolute, prismatic or helical)")


def _joint_row(cell: dict, lw: str, i: int, steps: _Steps, au: str) -> dict:
    """Joint i's row: its values (radians), type, pitch, scale, limits and name; InputError naming the line."""
    t = _joint_type(cell, lw)
    jfields = steps.of(cell, lw, "joint")
    vals = []
    for k in jfields:
        if not cell.get(k):
            raise InputError(f"{lw}: joint {i} has no {k}")
        vals.append(_number(cell[k], f"{lw}: {k}", k in ANGLES))
    if t == HELICAL and not cell.get("pitch"):
        raise InputError(f"{lw}: helical joint {i} needs a pitch")
    p = _number(cell["pitch"], f"{lw}: pitch", False) if cell.get("pitch") else 0.0
    if t != HELICAL and p != 0:
        raise InputError(f"{lw}: joint {i} is {'revolute' if t == REVOLUTE else 'prismatic'} but has pitch {p}")
    sc = _number(cell["scale"], f"{lw}: scale", False) if cell.get("scale") else 1.0
    if au == "deg":
        vals = [rad_from_deg(v) if k in ANGLES else v for k, v in zip(jfields, vals)]
    deg = au == "deg" and t != PRISMATIC  # a prismatic joint's limits are lengths
    return dict(values=vals, type=t, pitch=p, scale=sc, name=cell.get("name") or f"joint{i}",
                lower=_limit(cell.get("lower"), f"{lw}: lower", t != PRISMATIC, deg),
                upper=_limit(cell.get("upper"), f"{lw}: upper", t != PRISMATIC, deg))


def dh_from_csv(text: str, where: str):
    """D-H CSV table -> standard DHModel (HayatiModel for convention hayati); InputError naming file and line.

    In a hayati table a row's step is its 'step' cell, or without that column
    'hayati' exactly when its beta cell is filled.  A hayati row with theta, a
    and no x, y is Hayati's polar form: rewritten as the same transforms, with a note.
    """
    meta = _metadata(text, where)
    if "schema" in meta and meta["schema"] != DH_SCHEMA:
        raise InputError(f"{where}: unknown schema {meta['schema']!r} (expected {DH_SCHEMA!r})")
    lines = list(_content_lines(text))
    if not lines:
        raise InputError(f"{where}: no table found")
    head_no, head_line = lines[0]
    cols, units = _columns(head_no, head_line, where)
    convention = _convention(meta, cols, head_no, where)
    au, lu = _table_units(meta, units, where)
    steps = _Steps(convention)
    f = steps.fields
    base = tool = None
    base_fields = f["base"]
    end_names, joints = {}, []
    for lineno, line in lines[1:]:
        lw = f"{where}:{lineno}"
        cell = _cells(line, cols, lw)
        label = cell.get("row", "").lower()
        if label in ("base", "tool"):
            fields = steps.of(cell, lw, label) if label == "base" else f[label]
            base_fields = fields if label == "base" else base_fields
            vec = _end_row(cell, lw, label, fields, convention)
            if cell.get("name"):
                end_names[label] = cell["name"]
            if label == "base":
                if base is not None or joints:
                    raise InputError(f"{lw}: the base row must come once, before the joints")
                base = vec
            else:
                if tool is not None:
                    raise InputError(f"{lw}: a second tool row")
                tool = vec
            continue
        if tool is not None:
            raise InputError(f"{lw}: a joint row after the tool row")
        i = len(joints) + 1
        if label and label != str(i):
            raise InputError(f"{lw}: row {label!r} where row {i} (or base/tool) was expected")
        joints.append(_joint_row(cell, lw, i, steps, au))
    return _assembled(joints, base, tool, base_fields, steps, meta, end_names, au, lu, where)


def _assembled(joints: list, base, tool, base_fields, steps: _Steps, meta: dict, end_names: dict, au: str, lu: str,
               where: str):
    """The rows read -> the model (:func:`~poe2dh.formats.table.build`): absent base and tool rows are the identity."""
    if not joints:
        raise InputError(f"{where}: the table has no joint rows")
    names = [j["name"] for j in joints]
    if len(set(names)) != len(names):
        dup = sorted({x for x in names if names.count(x) > 1})[0]
        raise InputError(f"{where}: duplicate joint name {dup!r}")

    def radians(vec, keys):
        return [rad_from_deg(v) if au == "deg" and k in ANGLES else v for k, v in zip(keys, vec)]

    f = steps.fields
    if steps.convention == "hayati":
        if base is None:  # no base row: the identity, a dh step of zeros
            steps.kinds.insert(0, "dh")
            steps.polar.insert(0, False)
            base_fields = FIELDS["standard"]["base"]
        f["base"] = base_fields
    base = radians(base, f["base"]) if base is not None else [0.0] * len(f["base"])
    tool = radians(tool, f["tool"]) if tool is not None else [0.0] * len(f["tool"])
    kw = dict(types=tuple(j["type"] for j in joints), pitch=np.array([j["pitch"] for j in joints]),
              scale=np.array([j["scale"] for j in joints]), names=tuple(names),
              robot=meta.get("robot", ""), base_link=meta.get("base_link") or end_names.get("base", "base"),
              tip_link=meta.get("tip_link") or end_names.get("tool", "tool"), length_unit=lu)
    kw["lower"], kw["upper"] = limits_from_fields([j["lower"] for j in joints], [j["upper"] for j in joints])
    return build(steps.convention, base, [j["values"] for j in joints], tool, kw, where, tuple(steps.kinds),
                 tuple(steps.polar))
