"""Writers of a standard D-H model in the formats people paste into (``poe2dh convert --format``).

Every writer takes the standard model and renders it in either convention
(SPEC section 2) through :func:`poe2dh.tables.to_dict`, so the regrouping into
the modified form and the angle conversion live in one place.  Machine
formats (csv, yaml, matlab, rtb, urdf) are written with full float64
precision unless ``precision`` is given; readable tables (markdown, latex)
with 6 significant digits.  text and json are :mod:`poe2dh.tables`'s own.

Joint variables: ``q_i`` is joint i's variable in the source's units and sign;
row i of either convention is moved by it (``theta_i + s_i q_i`` for R/H,
``d_i + s_i q_i`` for P, and ``d_i + s_i h_i q_i`` besides for H).
"""

from __future__ import annotations

import csv
import io
import json
import math
import warnings
import xml.etree.ElementTree as ET
from xml.sax.saxutils import quoteattr

from .dh import DHModel
from . import escape
from .errors import InputError
from .joints import HELICAL, PRISMATIC, REVOLUTE, TYPE_NAMES
from .tables import CONVENTIONS, DH_SCHEMA, FIELDS, dumps_table, text_table, to_dict

__all__ = ["FORMATS", "export", "json_text", "csv_text", "yaml_text", "markdown_text", "latex_text",
           "matlab_script", "rtb_script", "urdf_text", "urdf_limits", "ExportNote", "METRES_PER"]

FORMATS = ("text", "json", "csv", "yaml", "markdown", "latex", "matlab", "rtb", "urdf")
#: Formats read by people: 6 significant digits unless --precision says otherwise.
READABLE = ("text", "markdown", "latex")
#: Length units the URDF writer can convert to metres.
METRES_PER = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "dm": 1e-1, "km": 1e3, "um": 1e-6, "µm": 1e-6,
              "in": 0.0254, "ft": 0.3048}
#: The row expression of each convention, for headers.
ROW_FORM = {"standard": "Rz(theta) Tz(d) Rx(alpha) Tx(a)", "modified": "Rx(alpha) Tx(a) Rz(theta) Tz(d)"}


class ExportNote(UserWarning):
    """Something about an export the user should know (e.g. lengths of unknown unit written to a URDF as metres)."""


def export(model: DHModel, fmt: str, convention: str = "standard", angle_unit: str = "rad",
           precision: int | None = None, limits: dict | None = None) -> str:
    """Standard D-H model -> text of the given format (FORMATS) in the given convention and angle unit."""
    if fmt not in FORMATS:
        raise InputError(f"unknown format {fmt!r} (expected one of {', '.join(FORMATS)})")
    if convention not in CONVENTIONS:
        raise InputError(f"unknown convention {convention!r} (expected standard or modified)")
    if precision is not None and not 1 <= precision <= 17:
        raise InputError(f"--precision must be between 1 and 17 significant digits, got {precision}")
    if fmt == "text":
        return text_table(model, convention, angle_unit, 6 if precision is None else precision)
    if fmt == "json":
        return json_text(model, convention, angle_unit, precision)
    writer = {"csv": csv_text, "yaml": yaml_text, "markdown": markdown_text, "latex": latex_text,
              "matlab": matlab_script, "rtb": rtb_script}.get(fmt)
    if writer is not None:
        if fmt in READABLE and precision is None:
            precision = 6
        return writer(model, convention, angle_unit, precision)
    return urdf_text(model, convention, angle_unit, precision, limits)


# ---------------------------------------------------------------------------- numbers and rows

def _num(x: float, precision: int | None) -> str:
    """Full precision (repr round-trips) or ``precision`` significant digits; never -0."""
    x = float(x) + 0.0
    if precision is None:
        return repr(x)
    s = f"{x:.{precision}g}"
    return "0" if float(s) == 0 else s


def _round(x: float, precision: int | None) -> float:
    return float(x) + 0.0 if precision is None else float(_num(x, precision)) + 0.0


def _rows(model: DHModel, convention: str, angle_unit: str) -> list[dict]:
    """Base, joint and tool rows in the convention's joint field order; absent fields are None.

    Each row: label ('base', '1'..'n', 'tool'), name, type ('' for base/tool),
    values {field: number or None}, and for joints the index, one-letter type,
    pitch and scale.
    """
    doc = to_dict(model, convention, angle_unit)
    fields = FIELDS[convention]["joint"]
    rows = [dict(label="base", name=model.base_link, type="", kind=None,
                 values={k: doc["base"].get(k) for k in fields})]
    for i, j in enumerate(doc["joints"]):
        rows.append(dict(label=str(i + 1), name=j["name"], type=j["type"], kind=model.types[i], index=i + 1,
                         pitch=j["pitch"], scale=j["scale"], values={k: j[k] for k in fields}))
    rows.append(dict(label="tool", name=model.tip_link, type="", kind=None,
                     values={k: doc["tool"].get(k) for k in fields}))
    return rows


def _units(model: DHModel, angle_unit: str) -> dict:
    lu = model.length_unit or "length"
    return {"theta": angle_unit, "alpha": angle_unit, "d": lu, "a": lu}


def _variable(kind: str) -> str:
    """Which column joint i's variable adds to."""
    return {REVOLUTE: "theta", PRISMATIC: "d", HELICAL: "theta+d"}[kind]


def _q_terms(row: dict, angle_unit: str, precision: int | None) -> dict:
    """{field: coefficient text} of q_i in the row's variable cells ('' for a coefficient of 1)."""
    s, kind = row["scale"], row["kind"]

    def coef(c):
        return "" if c == 1.0 else _num(c, precision) + " "

    if kind == REVOLUTE:
        return {"theta": coef(s)}
    if kind == PRISMATIC:
        return {"d": coef(s)}
    # Helical: d grows by s h q_rad; with the table in degrees q is in degrees too.
    per = math.pi / 180 if angle_unit == "deg" else 1.0
    return {"theta": coef(s), "d": coef(s * row["pitch"] * per)}


def _expression(value: float, coef: str, q: str, precision: int | None) -> str:
    """'q1', '2 q1 + 0.5', 'q1 - 1.5708': the cell of a joint variable with its zero offset."""
    off = _num(value, precision)
    term = f"{coef}{q}"
    if float(off) == 0:
        return term
    return f"{term} - {off[1:]}" if off.startswith("-") else f"{term} + {off}"


def _one_line(s) -> str:
    return " ".join(escape.visible(s).split())


def _header_line(model: DHModel, convention: str, angle_unit: str) -> str:
    """One line naming robot, links, convention and units (names flattened: it goes into comments)."""
    lu = _one_line(model.length_unit) or "unspecified units"
    return (f"{_one_line(model.robot) or 'robot'}: {_one_line(model.base_link)} -> {_one_line(model.tip_link)}, "
            f"{model.n} joints, "
            f"{convention} D-H (row = {ROW_FORM[convention]}), lengths in {lu}, angles in {angle_unit}")


# ---------------------------------------------------------------------------- json / csv / yaml

def json_text(model: DHModel, convention: str = "standard", angle_unit: str = "rad",
              precision: int | None = None) -> str:
    """SPEC section 6 JSON; full precision by default, else every number rounded to ``precision`` digits."""
    if precision is None:
        return dumps_table(model, convention, angle_unit)
    doc = to_dict(model, convention, angle_unit)

    def rnd(x):
        if isinstance(x, dict):
            return {k: rnd(v) for k, v in x.items()}
        if isinstance(x, list):
            return [rnd(v) for v in x]
        return _round(x, precision) if isinstance(x, float) else x

    return json.dumps(rnd(doc), indent=2) + "\n"


def _meta_lines(model: DHModel, convention: str, angle_unit: str) -> list[tuple[str, str]]:
    """(key, value) metadata of the table; values on one line (a name cannot break a header)."""
    return [("schema", DH_SCHEMA), ("robot", _one_line(model.robot)), ("base_link", _one_line(model.base_link)),
            ("tip_link", _one_line(model.tip_link)), ("convention", convention),
            ("length_unit", _one_line(model.length_unit)), ("angle_unit", angle_unit)]


def csv_text(model: DHModel, convention: str = "standard", angle_unit: str = "rad",
             precision: int | None = None) -> str:
    """D-H CSV: '# key: value' metadata lines, a header with units, rows base, 1..n, tool.

    Columns: row, name, type, variable (the column the joint variable adds
    to), the convention's four fields in its order, pitch, scale.  Fields a
    base or tool row does not have are empty.
    """
    fields = FIELDS[convention]["joint"]
    unit = _units(model, angle_unit)
    lu = model.length_unit or "length"
    out = io.StringIO()
    for k, v in _meta_lines(model, convention, angle_unit):
        if k == "convention":
            v = f"{v}  (row = {ROW_FORM[convention]}; the joint variable adds to the column named in 'variable')"
        out.write(f"# {k}: {v}\n")
    w = csv.writer(out, lineterminator="\n")
    w.writerow(["row", "name", "type", "variable"] + [f"{k} [{unit[k]}]" for k in fields] +
               [f"pitch [{lu}/rad]", "scale"])
    for r in _rows(model, convention, angle_unit):
        cells = [r["label"], escape.visible(r["name"]), r["type"], _variable(r["kind"]) if r["kind"] else ""]
        cells += ["" if r["values"][k] is None else _num(r["values"][k], precision) for k in fields]
        if r["kind"]:
            cells += [_num(r["pitch"], precision), _num(r["scale"], precision)]
        else:
            cells += ["", ""]
        w.writerow(cells)
    return out.getvalue()


def _yaml_num(x: float, precision: int | None) -> str:
    """A float PyYAML (YAML 1.1) reads back as a float: the mantissa needs a '.' ('1e-05' is a string there)."""
    s = _num(x, precision)
    mant, e, exp = s.partition("e")
    if "." not in mant:
        mant += ".0"
    return mant + (e + exp if e else "")


def _yaml_str(s: str) -> str:
    # Quoting keeps 'yes', 'null', '1e3' strings.
    return escape.yaml_str(s)


def yaml_text(model: DHModel, convention: str = "standard", angle_unit: str = "rad",
              precision: int | None = None) -> str:
    """The SPEC section 6 document as YAML (same keys), one flow mapping per row; readable by any YAML parser."""
    doc = to_dict(model, convention, angle_unit)
    f = FIELDS[convention]

    def flow(d, keys):
        parts = []
        for k in keys:
            v = d[k]
            parts.append(f"{k}: {_yaml_num(v, precision) if isinstance(v, float) else _yaml_str(v)}")
        return "{" + ", ".join(parts) + "}"

    lines = [f"# {_header_line(model, convention, angle_unit)}",
             "# the joint variable q_i adds s_i q_i to theta (revolute, helical) or d (prismatic; helical: s_i h_i q_i)"]
    for k in ("schema", "robot", "base_link", "tip_link", "convention", "length_unit", "angle_unit"):
        lines.append(f"{k}: {_yaml_str(doc[k])}")
    lines.append(f"base: {flow(doc['base'], f['base'])}")
    lines.append("joints:")
    for j in doc["joints"]:
        lines.append(f"  - {flow(j, ('name', 'type', 'pitch', 'scale') + f['joint'])}")
    lines.append(f"tool: {flow(doc['tool'], f['tool'])}")
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------- markdown / latex

def _cells(model: DHModel, convention: str, angle_unit: str, precision: int | None, q_fmt, dash: str):
    """Per row: (label, name, type, [cell per field]); joint variable cells read 'q_i + offset'."""
    fields = FIELDS[convention]["joint"]
    out = []
    for r in _rows(model, convention, angle_unit):
        cells = []
        terms = _q_terms(r, angle_unit, precision) if r["kind"] else {}
        for k in fields:
            v = r["values"][k]
            if v is None:
                cells.append(dash)
            elif k in terms:
                cells.append(_expression(v, terms[k], q_fmt(r["index"]), precision))
            else:
                cells.append(_num(v, precision))
        out.append((r["label"], r["name"], r["type"] or "fixed", cells))
    return out


def _q_units(model: DHModel, angle_unit: str) -> str:
    kinds = set(model.types)
    parts = []
    if kinds & {REVOLUTE, HELICAL}:
        parts.append(f"{angle_unit} for revolute{' and helical' if HELICAL in kinds else ''} joints")
    if PRISMATIC in kinds:
        parts.append(f"{model.length_unit or 'length'} for prismatic joints")
    return " and ".join(parts)


def markdown_text(model: DHModel, convention: str = "standard", angle_unit: str = "rad",
                  precision: int | None = 6) -> str:
    """GitHub-flavoured Markdown: a caption line (convention, units) and a table; variable cells read 'q1 + offset'."""
    sym = {"theta": "θ", "d": "d", "alpha": "α", "a": "a"}
    fields = FIELDS[convention]["joint"]
    unit = _units(model, angle_unit)
    form = ROW_FORM[convention].replace("theta", "θ").replace("alpha", "α")

    def esc(s, code=True):
        return escape.markdown(s, code)

    lines = [f"**{esc(model.robot or 'robot', False)}** (`{esc(model.base_link)}` → `{esc(model.tip_link)}`), "
             f"{convention} D-H: row i = {form}; lengths in {model.length_unit or 'unspecified units'}, "
             f"angles in {angle_unit}; qi is joint i's variable ({_q_units(model, angle_unit)}).", ""]
    lines.append("| row | name | type | " + " | ".join(f"{sym[k]} [{unit[k]}]" for k in fields) + " |")
    lines.append("|---|---|---|" + "---:|" * len(fields))
    for label, name, typ, cells in _cells(model, convention, angle_unit, precision, lambda i: f"q{i}", "–"):
        lines.append(f"| {label} | `{esc(name)}` | {typ} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _tex(s: str) -> str:
    return escape.latex(s)


def latex_text(model: DHModel, convention: str = "standard", angle_unit: str = "rad",
               precision: int | None = 6) -> str:
    """A plain LaTeX tabular (no packages needed): a caption row (convention, units), then the table."""
    sym = {"theta": r"\theta_i", "d": "d_i", "alpha": r"\alpha_i", "a": "a_i"}
    fields = FIELDS[convention]["joint"]
    unit = _units(model, angle_unit)
    tex_form = {"standard": r"R_z(\theta_i)\,T_z(d_i)\,R_x(\alpha_i)\,T_x(a_i)",
                "modified": r"R_x(\alpha_i)\,T_x(a_i)\,R_z(\theta_i)\,T_z(d_i)"}[convention]
    ncol = 3 + len(fields)
    # TeX reads ^^M as a line end even inside a comment: break every ^^ in the names.
    lines = [f"% {_header_line(model, convention, angle_unit).replace('^^', '^ ^')}",
             "% generated by poe2dh; q_i is joint i's variable",
             r"\begin{tabular}{lll" + "r" * len(fields) + "}", r"\hline",
             rf"\multicolumn{{{ncol}}}{{l}}{{{_tex(model.robot or 'robot')}: {convention} D-H, row $i$ = "
             rf"${tex_form}$; lengths in {_tex(model.length_unit or 'unspecified units')}, "
             rf"angles in {angle_unit}}} \\",
             rf"\multicolumn{{{ncol}}}{{l}}{{$q_i$: joint $i$'s variable ({_tex(_q_units(model, angle_unit))})}} \\",
             r"\hline",
             "row & name & type & " + " & ".join(f"${sym[k]}$ [{_tex(unit[k])}]" for k in fields) + r" \\",
             r"\hline"]

    def tex_cell(c):
        return "--" if c == "--" else f"${c}$".replace(" ", r"\,") if "q_" in c else f"${c}$"

    for label, name, typ, cells in _cells(model, convention, angle_unit, precision, lambda i: f"q_{{{i}}}", "--"):
        lines.append(rf"{label} & \texttt{{{_tex(name)}}} & {typ} & " + " & ".join(tex_cell(c) for c in cells) + r" \\")
    lines += [r"\hline", r"\end{tabular}"]
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------- code: MATLAB and Python

def _no_scale(model: DHModel, fmt: str) -> None:
    for i in range(model.n):
        if model.scale[i] != 1.0:
            raise InputError(f"joint {i + 1} ({model.names[i]!r}) has scale {float(model.scale[i])!r}; "
                             f"{fmt} has no joint scale (the joint variable would read s*q)")


def _unique(base: str, taken: set) -> str:
    name = base
    while name in taken:
        name += "_"
    taken.add(name)
    return name


def _m_str(s: str) -> str:
    """A MATLAB char vector literal equal to s."""
    return escape.matlab_str(s)


def _no_helical(model: DHModel, why: str) -> None:
    """InputError naming the first helical joint, for formats that cannot express one."""
    for i, t in enumerate(model.types):
        if t == HELICAL:
            raise InputError(f"joint {i + 1} ({model.names[i]!r}) is helical; {why}")


def matlab_script(model: DHModel, convention: str = "standard", angle_unit: str = "rad",
                  precision: int | None = None) -> str:
    """MATLAB Robotics System Toolbox script building a rigidBodyTree with setFixedTransform "dh" / "mdh".

    The toolbox takes rows as [a alpha d theta] and ignores theta of a
    revolute joint and d of a prismatic joint (they are the joint variable),
    so a nonzero zero offset goes on a fixed body just before the joint.
    """
    _no_helical(model, "MATLAB's rigidBodyJoint has no helical (screw) joint type")
    _no_scale(model, "a rigidBodyTree")
    doc = to_dict(model, convention, angle_unit)
    mode = "dh" if convention == "standard" else "mdh"
    deg = angle_unit == "deg"

    def ang(x):
        return f"deg2rad({_num(x, precision)})" if deg and x != 0 else _num(x, precision)

    def row(a=0.0, alpha=0.0, d=0.0, theta=0.0):
        return f"[{_num(a, precision)} {ang(alpha)} {_num(d, precision)} {ang(theta)}]"

    taken = {model.base_link, model.tip_link}
    lu = model.length_unit or "the source's length unit"
    lines = [
        f"% {_header_line(model, convention, angle_unit)}",
        "% MATLAB Robotics System Toolbox rigidBodyTree, generated by poe2dh.",
        f"% setFixedTransform(joint, [a alpha d theta], \"{mode}\"): the toolbox's parameter order.  It ignores",
        "% theta of a revolute joint and d of a prismatic joint (the joint variable), so every nonzero zero",
        "% offset sits on a fixed body '<joint>_offset' just before its joint.  Lengths in " + lu + ".",
        "% Configuration order = joint order below; getTransform(robot, q, "
        f"{_m_str(model.tip_link)}) is the table's FK at q.",
        "robot = rigidBodyTree('DataFormat', 'row');",
        f"robot.BaseName = {_m_str(model.base_link)};",
        f"parent = {_m_str(model.base_link)};",
        "",
    ]

    def body(name, jname, jtype, params, comment, exact=False):
        b = name if exact else _unique(name, taken)
        lines.extend([
            f"% {escape.visible(comment)}",
            f"body = rigidBody({_m_str(b)});",
            f"joint = rigidBodyJoint({_m_str(jname)}, '{jtype}');",
            f"setFixedTransform(joint, {params}, '{mode}');",
            "body.Joint = joint;",
            "addBody(robot, body, parent);",
            f"parent = {_m_str(b)};",
            "",
        ])

    joint_names = set(model.names)

    def fixed_name(stem):
        return _unique(stem, joint_names)

    if convention == "standard":
        b = doc["base"]
        body("dh_frame_0", fixed_name("dh_base"), "fixed", row(b["a"], b["alpha"], b["d"], b["theta"]),
             "base: Rz(theta_b) Tz(d_b) Rx(alpha_b) Tx(a_b), to the frame whose z is joint 1's axis")
        for i, j in enumerate(doc["joints"]):
            rev = model.types[i] == REVOLUTE
            off = j["theta"] if rev else j["d"]
            if off != 0:
                body(f"{j['name']}_offset", fixed_name(f"{j['name']}_offset"), "fixed",
                     row(theta=off) if rev else row(d=off),
                     f"zero offset of {j['name']}: {'theta' if rev else 'd'} = {_num(off, precision)}")
            params = row(j["a"], j["alpha"], j["d"], 0.0) if rev else row(j["a"], j["alpha"], 0.0, j["theta"])
            body(f"dh_frame_{i + 1}", j["name"], "revolute" if rev else "prismatic", params,
                 f"joint {i + 1}: {j['name']} ({j['type']})")
        t = doc["tool"]
        body(model.tip_link, fixed_name("dh_tool"), "fixed", row(d=t["d"], theta=t["theta"]),
             "tool: Rz(theta_t) Tz(d_t)", exact=True)
    else:
        b = doc["base"]
        body("dh_frame_0", fixed_name("dh_base"), "fixed", row(d=b["d"], theta=b["theta"]),
             "base: Rz(theta_b) Tz(d_b)")
        for i, j in enumerate(doc["joints"]):
            rev = model.types[i] == REVOLUTE
            off = j["theta"] if rev else j["d"]
            if off != 0:
                # Rx(alpha) Tx(a) Rz(theta) on the fixed body (and Tz(d) for a prismatic joint): the offset
                # must come before the joint's own motion and after the row's Rx Tx.
                body(f"{j['name']}_offset", fixed_name(f"{j['name']}_offset"), "fixed",
                     row(j["a"], j["alpha"], 0.0 if rev else j["d"], j["theta"]),
                     f"row {i + 1} up to the joint variable (zero offset of {j['name']})")
                params = row(d=j["d"]) if rev else row()
            else:
                params = row(j["a"], j["alpha"], j["d"], 0.0) if rev else row(j["a"], j["alpha"], 0.0, j["theta"])
            body(f"dh_frame_{i + 1}", j["name"], "revolute" if rev else "prismatic", params,
                 f"joint {i + 1}: {j['name']} ({j['type']})")
        t = doc["tool"]
        body(model.tip_link, fixed_name("dh_tool"), "fixed", row(t["a"], t["alpha"], t["d"], t["theta"]),
             "tool: Rx(alpha_t) Tx(a_t) Rz(theta_t) Tz(d_t)", exact=True)
    lines += [
        "% Example:",
        f"% q = zeros(1, {model.n});",
        f"% T = getTransform(robot, q, {_m_str(model.tip_link)});",
    ]
    return "\n".join(lines) + "\n"


def rtb_script(model: DHModel, convention: str = "standard", angle_unit: str = "rad",
               precision: int | None = None) -> str:
    """Python for Robotics Toolbox for Python: a DHRobot of RevoluteDH/PrismaticDH (or ...MDH) with offsets, base, tool."""
    _no_helical(model, "Robotics Toolbox for Python's DHRobot has no helical (screw) link")
    _no_scale(model, "Robotics Toolbox's DHRobot")
    doc = to_dict(model, convention, angle_unit)
    deg = angle_unit == "deg"
    sfx = "DH" if convention == "standard" else "MDH"

    def ang(x):
        return f"{_num(x, precision)} * deg" if deg and x != 0 else _num(x, precision)

    def se3(factors):
        """SE3 product of (op, value) factors, skipping exact zeros."""
        parts = [f"SE3.{op}({ang(v) if op[0] == 'R' else _num(v, precision)})" for op, v in factors if v != 0]
        return " * ".join(parts) if parts else "SE3()"

    lines = [
        f"# {_header_line(model, convention, angle_unit)}.",
        "# Robotics Toolbox for Python DHRobot, generated by poe2dh.  Each link's 'offset' is the joint's",
        "# zero offset (theta for revolute, d for prismatic); robot.fkine(q) is the table's FK at q, q in the",
        f"# source's units and joint order.  Lengths in {_one_line(model.length_unit) or 'the source length unit'}.",
        "",
        "import math" if deg else None,
        "import roboticstoolbox as rtb",
        "from spatialmath import SE3",
        "",
        "deg = math.pi / 180" if deg else None,
        "robot = rtb.DHRobot(",
        "    [",
    ]
    lines = [x for x in lines if x is not None]
    for i, j in enumerate(doc["joints"]):
        if model.types[i] == REVOLUTE:
            link = (f"rtb.Revolute{sfx}(d={_num(j['d'], precision)}, a={_num(j['a'], precision)}, "
                    f"alpha={ang(j['alpha'])}, offset={ang(j['theta'])})")
        else:
            link = (f"rtb.Prismatic{sfx}(theta={ang(j['theta'])}, a={_num(j['a'], precision)}, "
                    f"alpha={ang(j['alpha'])}, offset={_num(j['d'], precision)})")
        lines.append(f"        {link},  # {i + 1}: {_one_line(j['name'])}")
    b, t = doc["base"], doc["tool"]
    if convention == "standard":
        base = se3([("Rz", b["theta"]), ("Tz", b["d"]), ("Rx", b["alpha"]), ("Tx", b["a"])])
        tool = se3([("Rz", t["theta"]), ("Tz", t["d"])])
    else:
        base = se3([("Rz", b["theta"]), ("Tz", b["d"])])
        tool = se3([("Rx", t["alpha"]), ("Tx", t["a"]), ("Rz", t["theta"]), ("Tz", t["d"])])
    lines += [
        "    ],",
        f"    base={base},",
        f"    tool={tool},",
        f"    name={escape.py_str(model.robot or 'robot')},",
        ")",
    ]
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------- URDF
def _xattr(s: str, what: str) -> str:
    # Non-printables (U+0085, U+2028, bidi overrides) as character references: the same name to a parser.
    return "".join(c if c.isprintable() else f"&#{ord(c)};" for c in quoteattr(escape.xml_attr_text(s, what)))



def urdf_limits(urdf_text: str) -> dict:
    """{joint name: (lower, upper, effort, velocity)} from a URDF's <limit> elements (None where absent).

    A continuous joint has no position limits whatever its <limit> says: lower and upper are None.
    """
    out = {}
    try:
        root = ET.fromstring(urdf_text)
    except ET.ParseError:
        return out
    for el in list(root.iter("joint")) + list(root.iter("{http://drake.mit.edu}joint")):
        lim = el.find("limit")
        if el.get("name") is None or lim is None:
            continue

        def num(key):
            try:
                v = float(lim.get(key))
                return v if math.isfinite(v) else None
            except (TypeError, ValueError):
                return None

        bounded = el.get("type") != "continuous"
        out[el.get("name")] = (num("lower") if bounded else None, num("upper") if bounded else None,
                               num("effort"), num("velocity"))
    return out


def urdf_text(model: DHModel, convention: str = "standard", angle_unit: str = "rad",
              precision: int | None = None, limits: dict | None = None) -> str:
    """A URDF whose link frames are the D-H frames; movable joints keep their names, axes along z.

    Every <origin> is one of Rz(theta) Tz(d), Rx(alpha) Tx(a) or (the
    standard base) Rz Tz Rx Tx, whose rpy is exact (no Euler extraction);
    so a modified row, Rx Tx Rz Tz, is split at an intermediate link.
    Helical joints are written in Drake's screw extension.
    """
    if angle_unit != "rad":
        raise InputError("--format urdf is always in radians (URDF has no angle unit); drop --angles deg")
    _no_scale(model, "URDF")
    unit = model.length_unit
    if unit in METRES_PER:
        k = METRES_PER[unit]
    elif not unit:
        k = 1.0
        warnings.warn("the model's length unit is not known: lengths are written to the URDF unchanged, "
                      "and URDF reads them as metres", ExportNote, stacklevel=2)
    else:
        raise InputError(f"cannot convert length unit {unit!r} to metres for a URDF "
                         f"(known: {', '.join(sorted(METRES_PER))})")
    if model.base_link == model.tip_link:
        raise InputError(f"base link and tip link are both {model.base_link!r}; a URDF needs two links")
    limits = limits or {}
    doc = to_dict(model, convention, "rad")
    reach_m = k * max([1.0] + [abs(x) for x in model.joints[:, [1, 3]].ravel()])

    def n(x):
        return _num(x, precision)

    def origin(xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)):
        return f'<origin xyz="{" ".join(n(v) for v in xyz)}" rpy="{" ".join(n(v) for v in rpy)}"/>'

    def rz_tz(theta, d):
        return origin((0.0, 0.0, k * d), (0.0, 0.0, theta))

    def rx_tx(alpha, a):
        return origin((k * a, 0.0, 0.0), (alpha, 0.0, 0.0))

    links = {model.base_link, model.tip_link}
    joint_names = set(model.names)
    body = []
    link_names = [model.base_link]

    def link(stem):
        name = _unique(stem, links)
        link_names.append(name)
        return name

    def fixed(stem, parent, child, org, comment):
        jn = _unique(stem, joint_names)
        body.append(f"  <!-- {comment} -->")
        body.append(f"  <joint name={_xattr(jn, 'joint')} type=\"fixed\">")
        body.append(f"    <parent link={_xattr(parent, 'link')}/>\n    <child link={_xattr(child, 'link')}/>\n    {org}")
        body.append("  </joint>")

    def movable(i, parent, child, org):
        name, t = model.names[i], model.types[i]
        lo, up, effort, vel = limits.get(name, (None, None, None, None))
        effort = 0.0 if effort is None else effort
        vel = 0.0 if vel is None else vel
        tag = "joint"
        extra = ""
        if t == HELICAL:
            tag, jtype = "drake:joint", "screw"
            # Drake's pitch is length per revolution; ours per radian.
            extra = f'\n    <drake:screw_thread_pitch value="{n(2 * math.pi * k * model.pitch[i])}"/>'
        elif t == REVOLUTE:
            jtype = "revolute" if lo is not None and up is not None and lo < up else "continuous"
        else:
            jtype = "prismatic"
        body.append(f"  <!-- joint {i + 1}: {TYPE_NAMES[t]}, the variable moves along/about z of {child} -->")
        body.append(f"  <{tag} name={_xattr(name, 'joint')} type=\"{jtype}\">")
        body.append(f"    <parent link={_xattr(parent, 'link')}/>\n    <child link={_xattr(child, 'link')}/>\n    {org}")
        body.append('    <axis xyz="0 0 1"/>' + extra)
        if jtype in ("revolute", "prismatic"):
            if lo is None or up is None or not lo < up:
                # urdfdom requires finite limits on a prismatic joint; the source gave none.
                lo, up = -reach_m, reach_m
                body.append("    <!-- limits unknown to poe2dh: placeholder of +-(largest table length) -->")
            body.append(f'    <limit lower="{n(lo)}" upper="{n(up)}" effort="{n(effort)}" velocity="{n(vel)}"/>')
        elif jtype == "continuous" and name in limits:
            body.append(f'    <limit effort="{n(effort)}" velocity="{n(vel)}"/>')
        body.append(f"  </{tag}>")

    b, t = doc["base"], doc["tool"]
    if convention == "standard":
        f0 = link("dh_frame_0")
        cb, sb = math.cos(b["theta"]), math.sin(b["theta"])
        # Rz(theta) Tz(d) Rx(alpha) Tx(a): rotation Rz(theta) Rx(alpha) is rpy (alpha, 0, theta) exactly.
        fixed("dh_base", model.base_link, f0,
              origin((k * b["a"] * cb, k * b["a"] * sb, k * b["d"]), (b["alpha"], 0.0, b["theta"])),
              "base Hb = Rz(theta_b) Tz(d_b) Rx(alpha_b) Tx(a_b): dh_frame_0 has z on joint 1's axis")
        prev = f0
        for i, j in enumerate(doc["joints"]):
            mid = link(f"dh_joint_{i + 1}")
            movable(i, prev, mid, rz_tz(j["theta"], j["d"]))
            fi = link(f"dh_frame_{i + 1}")
            fixed(f"dh_frame_{i + 1}_fixed", mid, fi, rx_tx(j["alpha"], j["a"]),
                  f"Rx(alpha_{i + 1}) Tx(a_{i + 1}) along the common normal: dh_frame_{i + 1} has z on "
                  f"{'joint ' + str(i + 2) + chr(39) + 's axis' if i + 1 < model.n else 'the tool z-axis'}")
            prev = fi
        fixed("dh_tool", prev, model.tip_link, rz_tz(t["theta"], t["d"]), "tool Ht = Rz(theta_t) Tz(d_t)")
        frames_note = ("standard D-H: dh_frame_i is frame i (after row i; dh_frame_0 after the base), "
                       "dh_joint_i the frame of joint i's variable (on axis i, before Rx(alpha_i) Tx(a_i))")
    else:
        f0 = link("dh_frame_0")
        fixed("dh_base", model.base_link, f0, rz_tz(b["theta"], b["d"]), "base Rz(theta_b) Tz(d_b)")
        prev = f0
        for i, j in enumerate(doc["joints"]):
            mid = link(f"dh_normal_{i + 1}")
            fixed(f"dh_normal_{i + 1}_fixed", prev, mid, rx_tx(j["alpha"], j["a"]),
                  f"Rx(alpha_{i + 1}) Tx(a_{i + 1}) of row {i + 1}: dh_normal_{i + 1} has z on joint {i + 1}'s axis")
            fi = link(f"dh_frame_{i + 1}")
            movable(i, mid, fi, rz_tz(j["theta"], j["d"]))
            prev = fi
        mid = link("dh_normal_tool")
        fixed("dh_normal_tool_fixed", prev, mid, rx_tx(t["alpha"], t["a"]),
              "Rx(alpha_t) Tx(a_t) of the tool row: dh_normal_tool has z on the tool z-axis")
        fixed("dh_tool", mid, model.tip_link, rz_tz(t["theta"], t["d"]), "tool Rz(theta_t) Tz(d_t)")
        frames_note = ("modified D-H: dh_frame_i is frame i (on joint i's axis; dh_frame_0 after the base "
                       "Rz Tz), dh_normal_i the frame before Rz(theta_i) Tz(d_i) of row i")
    ns = ' xmlns:drake="http://drake.mit.edu"' if HELICAL in model.types else ""
    unit_note = (f"lengths converted from {unit} to metres" if unit and unit != "m" else
                 "lengths in metres" if unit == "m" else "lengths copied unchanged (the source's unit was not given)")
    head = [
        '<?xml version="1.0"?>',
        "<!--",
        f"  {escape.xml_comment(_header_line(model, convention, 'rad'))}.",
        "  Generated by poe2dh: every link frame is a D-H frame and every movable joint turns or slides",
        f"  along z of its child link; {frames_note}.  {unit_note}.",
        "  Kinematics only (no inertials, no geometry); joint names and signs as in the source.",
        "-->",
        f"<robot name={_xattr(model.robot or 'robot', 'robot')}{ns}>",
    ]
    head += [f"  <link name={_xattr(ln, 'link')}/>" for ln in link_names + [model.tip_link]]
    return "\n".join(head + body + ["</robot>"]) + "\n"
