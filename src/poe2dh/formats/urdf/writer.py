"""D-H table as a URDF (one link per frame, exact single-step origins): the writer."""

from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET

from poe2dh.core.dh import DHModel
from poe2dh.core.joints import HELICAL, REVOLUTE, TYPE_NAMES
from poe2dh.core.units import METRES_PER
from poe2dh.errors import InputError
from poe2dh.textio import escape
from poe2dh.textio.escape import xml_attr as _xattr
from poe2dh.formats.table import (
    ExportNote,
    header_line,
    joint_limits,
    no_scale,
    num_text,
    to_dict,
    unique_name,
    with_limits,
)

__all__ = ['urdf_text', 'urdf_limits']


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
    Helical joints are written in Drake's screw extension.  Convention
    "hayati" takes a HayatiModel: a dh step Rz(theta) Tz(d) Rx(alpha) Tx(a) and
    a hayati step's Tx(x) Ty(y) Rx(alpha) are each one exact origin (rpy
    (alpha, 0, theta) or (alpha, 0, 0)), and a hayati step's Ry(beta) the origin
    (rpy (0, beta, 0)) of the next joint.
    """
    if angle_unit != "rad":
        raise InputError("--format urdf is always in radians (URDF has no angle unit); drop --angles deg")
    no_scale(model, "URDF")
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
    model = with_limits(model, limits)  # positions from the table; effort and velocity from the dictionary
    limits = limits or {}
    doc = to_dict(model, convention, "rad")
    lengths = [abs(float(x)) for j in doc["joints"] for key, x in j.items() if key in ("d", "a", "x", "y")]
    reach_m = k * max([1.0] + lengths)

    def n(x):
        return num_text(x, precision)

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
        name = unique_name(stem, links)
        link_names.append(name)
        return name

    def fixed(stem, parent, child, org, comment):
        jn = unique_name(stem, joint_names)
        body.append(f"  <!-- {comment} -->")
        body.append(f"  <joint name={_xattr(jn, 'joint')} type=\"fixed\">")
        body.append(f"    <parent link={_xattr(parent, 'link')}/>\n    <child link={_xattr(child, 'link')}/>\n    {org}")
        body.append("  </joint>")

    def movable(i, parent, child, org):
        name, t = model.names[i], model.types[i]
        effort, vel = limits.get(name, (None, None, None, None))[2:]
        lo, up = joint_limits(model, i, k)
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

    def step_origin(r):
        """Rz(theta) Tz(d) Rx(alpha) Tx(a): rpy (alpha, 0, theta); a hayati step's Tx(x) Ty(y) Rx(alpha): rpy (alpha, 0, 0)."""
        if "x" in r:
            return origin((k * r["x"], k * r["y"], 0.0), (r["alpha"], 0.0, 0.0))
        c, s = math.cos(r["theta"]), math.sin(r["theta"])
        return origin((k * r["a"] * c, k * r["a"] * s, k * r["d"]), (r["alpha"], 0.0, r["theta"]))

    if convention == "hayati":
        f0 = link("dh_frame_0")
        fixed("dh_base", model.base_link, f0, step_origin(b),
              f"base ({model.kinds[0]} step) up to its Ry(beta_b), which is joint 1's origin")
        prev, beta = f0, b.get("beta", 0.0)
        for i, j in enumerate(doc["joints"]):
            mid = link(f"dh_joint_{i + 1}")
            movable(i, prev, mid, origin(rpy=(0.0, beta, 0.0)))
            fi = link(f"dh_frame_{i + 1}")
            fixed(f"dh_frame_{i + 1}_fixed", mid, fi, step_origin(j),
                  f"row {i + 1} ({model.kinds[i + 1]} step) up to its Ry(beta_{i + 1})")
            prev, beta = fi, j.get("beta", 0.0)
        if beta != 0:
            mid = link("dh_tool_beta")
            fixed("dh_tool_beta", prev, mid, origin(rpy=(0.0, beta, 0.0)), f"Ry(beta_{model.n}) of the last row")
            prev = mid
        fixed("dh_tool", prev, model.tip_link, rz_tz(t["theta"], t["d"]), "tool Ht = Rz(theta_t) Tz(d_t)")
        frames_note = ("parallel-safe table: dh_joint_i is on joint i's axis (its z), dh_frame_i follows row i "
                       "up to a hayati step's Ry(beta_i), which is the origin of joint i+1")
    elif convention == "standard":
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
        f"  {escape.xml_comment(header_line(model, convention, 'rad'))}.",
        "  Generated by poe2dh: every link frame is a D-H frame and every movable joint turns or slides",
        f"  along z of its child link; {frames_note}.  {unit_note}.",
        "  Kinematics only (no inertials, no geometry); joint names and signs as in the source.",
        "-->",
        f"<robot name={_xattr(model.robot or 'robot', 'robot')}{ns}>",
    ]
    head += [f"  <link name={_xattr(ln, 'link')}/>" for ln in link_names + [model.tip_link]]
    return "\n".join(head + body + ["</robot>"]) + "\n"
