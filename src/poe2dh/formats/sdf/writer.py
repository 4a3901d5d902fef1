"""D-H table as SDFormat 1.9 (a link per D-H frame, as the URDF export), and the table it carries for a read-back.

The frames, names, origins and limits are the URDF export's (:func:`poe2dh.formats.urdf.writer.urdf_text`,
whose every origin is one exact D-H step), written in SDFormat's terms: each joint's pose
``relative_to`` its parent link, each link's pose ``relative_to`` the joint it hangs from, axes along z
of the joint frame, limits inside ``<axis><limit>``.  A base named ``world`` is SDFormat's world frame:
the frames before the first movable joint are then ``<frame>`` elements and that joint's parent is
``world``.  A base or tip link of a nested model (``hand::palm``, as the SDF reader names it) is written
inside nested models of those names, so it reads back with its name.  Helical joints are SDFormat 1.10
screw joints (``<screw_thread_pitch>``, metres per revolution), and the file then says version 1.10.
"""

from __future__ import annotations

import math
import re
import sys
import warnings
import xml.etree.ElementTree as ET

from poe2dh.core.dh import DHModel
from poe2dh.core.joints import HELICAL, ROUNDING
from poe2dh.errors import InputError
from poe2dh.textio.escape import xml_attr, xml_comment, xml_text
from poe2dh.formats.table import CONVENTIONS, SCALE_WAYS, joint_limits, with_limits

__all__ = ['sdf_text']

#: SDFormat's reserved frame name of the world; a model's own frames may not start with '__' or hold '::'.
WORLD = "world"

_DRAKE = "{http://drake.mit.edu}"


def _sdf_name(name: str, what: str, scoped: bool = False) -> str:
    """name if SDFormat can hold it as a link, joint or frame name (scoped: 'model::link', each part such a name);
    InputError naming what otherwise."""
    parts = name.split("::") if scoped else [name]
    for part in parts:
        if re.search(r"[\t\n\r]| {2}", part):
            # a name in element text (<parent>, <child>) is read with XML whitespace collapsed to one space
            raise InputError(f"{what} {name!r}: SDFormat reads names with a tab or line break, or two spaces in a row, "
                             "as one space; rename it, or export to urdf or mjcf")
        if not part or part != part.strip() or "::" in part or part.startswith("__") or part == WORLD:
            raise InputError(f"{what} {name!r}: SDFormat names cannot be empty, start or end with a space, start "
                             f"with '__', hold '::' (but for a nested model's link) or be '{WORLD}' (a base may be "
                             f"{WORLD!r}, the world frame); rename it (--base/--tip pick other links), or export "
                             "to urdf or mjcf")
    return name


def _link(name: str, relative_to: str | None, what: str) -> list:
    """A link's lines: <link> posed relative_to a frame, or for 'a::b::link' the link inside nested models a and b
    (the outer one posed instead)."""
    *scopes, leaf = name.split("::")
    pose = "" if relative_to is None else f"<pose relative_to={xml_attr(relative_to, what)}/>"
    if not scopes:
        return [f"    <link name={xml_attr(leaf, what)}>{pose}</link>" if pose else
                f"    <link name={xml_attr(leaf, what)}/>"]
    lines = [f"    {'  ' * k}<model name={xml_attr(s, what)}>" + (pose if k == 0 else "") for k, s in enumerate(scopes)]
    lines.append(f"    {'  ' * len(scopes)}<link name={xml_attr(leaf, what)}/>")
    return lines + [f"    {'  ' * k}</model>" for k in reversed(range(len(scopes)))]


def sdf_text(model: DHModel, convention: str = "standard", angle_unit: str = "rad",
             precision: int | None = None, limits: dict | None = None) -> str:
    """SDFormat whose link frames are the D-H frames (the URDF export's); movable joints keep their names, axes along z.

    At full precision the standard table (metres, radians) goes into a comment
    ``<!-- poe2dh_dh_table: n, base, rows, tool -->`` inside the model: reading the file back gives this table
    digit for digit, as long as it still describes the links (checked by FK).
    """
    from poe2dh.core.units import METRES_PER
    from poe2dh.formats.sdf.reader import TABLE_COMMENT
    from poe2dh.formats.urdf.writer import urdf_text

    if convention not in CONVENTIONS:
        raise InputError(f"unknown convention {convention!r} (expected standard or modified)")
    if angle_unit != "rad":
        raise InputError("--format sdf is always in radians (poses and limits); drop --angles deg")
    for i in range(model.n):
        if abs(model.scale[i] - 1.0) > ROUNDING:
            raise InputError(f"joint {i + 1} ({model.names[i]!r}) has scale {float(model.scale[i])!r}; "
                             f"SDFormat has no joint scale (the joint variable would read s*q); {SCALE_WAYS}")
    unit = model.length_unit
    if unit and unit not in METRES_PER:
        raise InputError(f"cannot convert length unit {unit!r} to metres for SDFormat "
                         f"(known: {', '.join(sorted(METRES_PER))})")
    if not unit:
        from poe2dh.formats.table import ExportNote

        warnings.warn("the model's length unit is not known: lengths are written to the SDFormat file unchanged, "
                      "and SDFormat reads them as metres", ExportNote, stacklevel=2)
    if model.base_link == model.tip_link:
        raise InputError(f"base link and tip link are both {model.base_link!r}; an SDFormat chain needs two links")
    k = METRES_PER.get(unit, 1.0)
    model = with_limits(model, limits)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # its one note, the unknown unit, is said above in SDFormat's terms
        urdf = urdf_text(model, convention, "rad", precision, limits)
    root = ET.fromstring(urdf, ET.XMLParser(target=ET.TreeBuilder(insert_comments=True)))
    world = model.base_link == WORLD
    helical = HELICAL in model.types
    limits = limits or {}
    index = {nm: i for i, nm in enumerate(model.names)}
    taken = {}

    def name(s, what, scoped=False):
        _sdf_name(s, what, scoped)
        if "::" in s:  # a nested model's name is its parent model's too
            s, what = s.split("::")[0], f"nested model (of the {what} {s!r})"
        if s in taken and taken[s] != what:
            raise InputError(f"{what} {s!r} is also the name of a {taken[s]}: SDFormat gives the links, joints and "
                             "frames of a model one namespace; rename one of them, or export to urdf or mjcf")
        taken[s] = what
        return s

    body = []
    if not world:
        body += _link(name(model.base_link, "base link", True) and model.base_link, None, "base link")
    frames = world  # before the first movable joint of a chain hung from the world: <frame> elements
    comment = ""
    for el in root:
        if el.tag is ET.Comment:
            comment = el.text.strip()
            continue
        if el.tag not in ("joint", f"{_DRAKE}joint"):
            continue
        jname, parent, child = el.get("name"), el.find("parent").get("link"), el.find("child").get("link")
        xyz, rpy = el.find("origin").get("xyz"), el.find("origin").get("rpy")
        pose = _normal(f"{xyz} {rpy}")
        movable = el.get("type") != "fixed"
        rel = "__model__" if parent == WORLD else parent
        if comment and not comment.startswith("limits unknown"):
            body.append(f"    <!-- {comment} -->")
        comment = ""
        if frames and not movable:
            body.append(f"    <frame name={xml_attr(name(child, 'link'), 'link')} attached_to=\"__model__\">")
            body.append(f"      <pose relative_to={xml_attr(rel, 'link')}>{pose}</pose>")
            body.append("    </frame>")
            continue
        kind = "fixed"
        if movable:
            i = index[jname]
            kind = {"revolute": "revolute", "continuous": "continuous", "prismatic": "prismatic",
                    "screw": "screw"}[el.get("type")]
        parent_name = WORLD if frames else parent
        frames = False
        body.append(f"    <joint name={xml_attr(name(jname, 'joint'), 'joint')} type=\"{kind}\">")
        body.append(f"      <pose relative_to={xml_attr(rel, 'link')}>{pose}</pose>")
        body.append(f"      <parent>{xml_text(parent_name, 'link')}</parent>")
        body.append(f"      <child>{xml_text(child, 'link')}</child>")
        if movable:
            body += _axis(el, model, i, k, limits)
        if kind == "screw":
            body.append(f"      <screw_thread_pitch>{el.find(f'{_DRAKE}screw_thread_pitch').get('value')}"
                        "</screw_thread_pitch>")
        body.append("    </joint>")
        body += _link(name(child, "link", child == model.tip_link) and child, jname, "link")
    robot = _sdf_name(model.robot, "robot name") if model.robot else "robot"
    from poe2dh.formats.table import ROW_FORM

    unit_note = (f"lengths converted from {unit} to metres" if unit and unit != "m" else
                 "lengths in metres" if unit == "m" else "lengths copied unchanged (the source's unit was not given)")
    head = [
        '<?xml version="1.0"?>',
        "<!--",
        f"  {xml_comment(_header(model, convention, ROW_FORM[convention]))}.",
        "  Generated by poe2dh: every link frame is a D-H frame and every movable joint turns or slides",
        "  along z of its child link (the frames of the URDF export); " + unit_note + ".",
        "  Kinematics only (no inertials, no geometry); joint names and signs as in the source.",
        "-->",
        f'<sdf version="{"1.10" if helical else "1.9"}">',
        f"  <model name={xml_attr(robot, 'robot')}>",
    ]
    if precision is None:
        data = [float(model.n), *_std_row(model.base, k), *(v for r in model.joints for v in _std_row(r, k)),
                float(model.tool[0]), k * float(model.tool[1])]
        if helical:  # the pitches too (metres per radian), which the rows do not hold
            data += [k * float(h) for h in model.pitch]
        head.append(f"    <!-- {TABLE_COMMENT} {' '.join(repr(v + 0.0) for v in data)} -->")
    return "\n".join(head + body + ["  </model>", "</sdf>"]) + "\n"


def _axis(el, model: DHModel, i: int, k: float, limits: dict) -> list:
    """<axis>: z, and the limits the URDF export wrote (its placeholders for unknown limits left out)."""
    lines = ["      <axis>", "        <xyz>0 0 1</xyz>"]
    lim = el.find("limit")
    fields = []
    if lim is not None:
        lo, up = joint_limits(model, i, k)
        if lo is not None and up is not None and lo < up and el.get("type") != "continuous":
            fields += [("lower", lim.get("lower")), ("upper", lim.get("upper"))]
        effort, velocity = limits.get(model.names[i], (None, None, None, None))[2:]
        # 0 is the URDF export's placeholder for an unknown effort or velocity (and Drake's "no actuator")
        fields += [(key, lim.get(key)) for key, v in (("effort", effort), ("velocity", velocity))
                   if v is not None and math.isfinite(v) and v > 0]
    if fields:
        lines.append("        <limit>" + "".join(f"<{key}>{_normal(v)}</{key}>" for key, v in fields) + "</limit>")
    lines.append("      </axis>")
    return lines


def _normal(numbers: str) -> str:
    """The numbers with every subnormal one (below 2.2e-308 in magnitude) written as 0: SDFormat refuses those as out
    of range (C's strtod says so), and none is a length or angle apart from 0 to any rounding of the table."""
    return " ".join("0.0" if 0 < abs(float(x)) < sys.float_info.min else x for x in numbers.split())


def _std_row(r, k) -> list:
    """A standard row theta, d, alpha, a with its lengths in metres."""
    return [float(r[0]), k * float(r[1]), float(r[2]), k * float(r[3])]


def _header(model: DHModel, convention: str, row: str) -> str:
    """One line naming robot, links, convention and units (names flattened: it goes into a comment)."""
    from poe2dh.textio.escape import visible

    def flat(s):
        return " ".join(visible(s).split())

    return (f"{flat(model.robot) or 'robot'}: {flat(model.base_link)} -> {flat(model.tip_link)}, {model.n} joints, "
            f"{convention} D-H (row = {row}), lengths in m, angles in rad")
