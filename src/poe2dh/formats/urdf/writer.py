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


def _metres_per_unit(unit: str) -> float:
    """The factor that writes the table's lengths in metres (URDF's unit); 1, with a note, for no unit."""
    if unit in METRES_PER:
        return METRES_PER[unit]
    if not unit:
        warnings.warn("the model's length unit is not known: lengths are written to the URDF unchanged, "
                      "and URDF reads them as metres", ExportNote, stacklevel=3)
        return 1.0
    raise InputError(f"cannot convert length unit {unit!r} to metres for a URDF "
                     f"(known: {', '.join(sorted(METRES_PER))})")


class _Chain:
    """The URDF's links and joints as they are written, base to tip: each origin one exact step, lengths in metres."""

    def __init__(self, model, k: float, precision, limits: dict, reach_m: float):
        self.model, self.k, self.precision, self.limits, self.reach_m = model, k, precision, limits, reach_m
        self.links, self.joint_names = {model.base_link, model.tip_link}, set(model.names)
        self.body, self.link_names = [], [model.base_link]

    def n(self, x) -> str:
        return num_text(x, self.precision)

    def origin(self, xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)) -> str:
        return f'<origin xyz="{" ".join(self.n(v) for v in xyz)}" rpy="{" ".join(self.n(v) for v in rpy)}"/>'

    def rz_tz(self, theta, d) -> str:
        return self.origin((0.0, 0.0, self.k * d), (0.0, 0.0, theta))

    def rx_tx(self, alpha, a) -> str:
        return self.origin((self.k * a, 0.0, 0.0), (alpha, 0.0, 0.0))

    def step_origin(self, r) -> str:
        """Rz(theta) Tz(d) Rx(alpha) Tx(a): rpy (alpha, 0, theta); a hayati step's Tx(x) Ty(y) Rx(alpha): rpy (alpha, 0, 0)."""
        k = self.k
        if "x" in r:
            return self.origin((k * r["x"], k * r["y"], 0.0), (r["alpha"], 0.0, 0.0))
        c, s = math.cos(r["theta"]), math.sin(r["theta"])
        return self.origin((k * r["a"] * c, k * r["a"] * s, k * r["d"]), (r["alpha"], 0.0, r["theta"]))

    def link(self, stem: str) -> str:
        name = unique_name(stem, self.links)
        self.link_names.append(name)
        return name

    def fixed(self, stem, parent, child, org, comment) -> None:
        jn = unique_name(stem, self.joint_names)
        self.body.append(f"  <!-- {comment} -->")
        self.body.append(f"  <joint name={_xattr(jn, 'joint')} type=\"fixed\">")
        self.body.append(f"    <parent link={_xattr(parent, 'link')}/>\n    <child link={_xattr(child, 'link')}/>\n    {org}")
        self.body.append("  </joint>")

    def movable(self, i, parent, child, org) -> None:
        model, n, body = self.model, self.n, self.body
        name, t = model.names[i], model.types[i]
        effort, vel = self.limits.get(name, (None, None, None, None))[2:]
        lo, up = joint_limits(model, i, self.k)
        effort = 0.0 if effort is None else effort
        vel = 0.0 if vel is None else vel
        tag = "joint"
        extra = ""
        if t == HELICAL:
            tag, jtype = "drake:joint", "screw"
            # Drake's pitch is length per revolution; ours per radian.
            extra = f'\n    <drake:screw_thread_pitch value="{n(2 * math.pi * self.k * model.pitch[i])}"/>'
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
                lo, up = -self.reach_m, self.reach_m
                body.append("    <!-- limits unknown to poe2dh: placeholder of +-(largest table length) -->")
            body.append(f'    <limit lower="{n(lo)}" upper="{n(up)}" effort="{n(effort)}" velocity="{n(vel)}"/>')
        elif jtype == "continuous" and name in self.limits:
            body.append(f'    <limit effort="{n(effort)}" velocity="{n(vel)}"/>')
        body.append(f"  </{tag}>")


def _hayati_chain(w: _Chain, doc: dict) -> str:
    """A hayati table's links: a step's Ry(beta) is the next joint's origin.  Returns the frames' note."""
    model, b, t = w.model, doc["base"], doc["tool"]
    f0 = w.link("dh_frame_0")
    w.fixed("dh_base", model.base_link, f0, w.step_origin(b),
            f"base ({model.kinds[0]} step) up to its Ry(beta_b), which is joint 1's origin")
    prev, beta = f0, b.get("beta", 0.0)
    for i, j in enumerate(doc["joints"]):
        mid = w.link(f"dh_joint_{i + 1}")
        w.movable(i, prev, mid, w.origin(rpy=(0.0, beta, 0.0)))
        fi = w.link(f"dh_frame_{i + 1}")
        w.fixed(f"dh_frame_{i + 1}_fixed", mid, fi, w.step_origin(j),
                f"row {i + 1} ({model.kinds[i + 1]} step) up to its Ry(beta_{i + 1})")
        prev, beta = fi, j.get("beta", 0.0)
    if beta != 0:
        mid = w.link("dh_tool_beta")
        w.fixed("dh_tool_beta", prev, mid, w.origin(rpy=(0.0, beta, 0.0)), f"Ry(beta_{model.n}) of the last row")
        prev = mid
    w.fixed("dh_tool", prev, model.tip_link, w.rz_tz(t["theta"], t["d"]), "tool Ht = Rz(theta_t) Tz(d_t)")
    return ("parallel-safe table: dh_joint_i is on joint i's axis (its z), dh_frame_i follows row i "
            "up to a hayati step's Ry(beta_i), which is the origin of joint i+1")


def _standard_chain(w: _Chain, doc: dict) -> str:
    """A standard table's links: row i is the joint's Rz Tz, then a fixed Rx Tx.  Returns the frames' note."""
    model, b, t, k = w.model, doc["base"], doc["tool"], w.k
    f0 = w.link("dh_frame_0")
    cb, sb = math.cos(b["theta"]), math.sin(b["theta"])
    # Rz(theta) Tz(d) Rx(alpha) Tx(a): rotation Rz(theta) Rx(alpha) is rpy (alpha, 0, theta) exactly.
    w.fixed("dh_base", model.base_link, f0,
            w.origin((k * b["a"] * cb, k * b["a"] * sb, k * b["d"]), (b["alpha"], 0.0, b["theta"])),
            "base Hb = Rz(theta_b) Tz(d_b) Rx(alpha_b) Tx(a_b): dh_frame_0 has z on joint 1's axis")
    prev = f0
    for i, j in enumerate(doc["joints"]):
        mid = w.link(f"dh_joint_{i + 1}")
        w.movable(i, prev, mid, w.rz_tz(j["theta"], j["d"]))
        fi = w.link(f"dh_frame_{i + 1}")
        w.fixed(f"dh_frame_{i + 1}_fixed", mid, fi, w.rx_tx(j["alpha"], j["a"]),
                f"Rx(alpha_{i + 1}) Tx(a_{i + 1}) along the common normal: dh_frame_{i + 1} has z on "
                f"{'joint ' + str(i + 2) + chr(39) + 's axis' if i + 1 < model.n else 'the tool z-axis'}")
        prev = fi
    w.fixed("dh_tool", prev, model.tip_link, w.rz_tz(t["theta"], t["d"]), "tool Ht = Rz(theta_t) Tz(d_t)")
    return ("standard D-H: dh_frame_i is frame i (after row i; dh_frame_0 after the base), "
            "dh_joint_i the frame of joint i's variable (on axis i, before Rx(alpha_i) Tx(a_i))")


def _modified_chain(w: _Chain, doc: dict) -> str:
    """A modified table's links: row i is a fixed Rx Tx, then the joint's Rz Tz.  Returns the frames' note."""
    model, b, t = w.model, doc["base"], doc["tool"]
    f0 = w.link("dh_frame_0")
    w.fixed("dh_base", model.base_link, f0, w.rz_tz(b["theta"], b["d"]), "base Rz(theta_b) Tz(d_b)")
    prev = f0
    for i, j in enumerate(doc["joints"]):
        mid = w.link(f"dh_normal_{i + 1}")
        w.fixed(f"dh_normal_{i + 1}_fixed", prev, mid, w.rx_tx(j["alpha"], j["a"]),
                f"Rx(alpha_{i + 1}) Tx(a_{i + 1}) of row {i + 1}: dh_normal_{i + 1} has z on joint {i + 1}'s axis")
        fi = w.link(f"dh_frame_{i + 1}")
        w.movable(i, mid, fi, w.rz_tz(j["theta"], j["d"]))
        prev = fi
    mid = w.link("dh_normal_tool")
    w.fixed("dh_normal_tool_fixed", prev, mid, w.rx_tx(t["alpha"], t["a"]),
            "Rx(alpha_t) Tx(a_t) of the tool row: dh_normal_tool has z on the tool z-axis")
    w.fixed("dh_tool", mid, model.tip_link, w.rz_tz(t["theta"], t["d"]), "tool Rz(theta_t) Tz(d_t)")
    return ("modified D-H: dh_frame_i is frame i (on joint i's axis; dh_frame_0 after the base "
            "Rz Tz), dh_normal_i the frame before Rz(theta_i) Tz(d_i) of row i")


_CHAINS = {"hayati": _hayati_chain, "standard": _standard_chain, "modified": _modified_chain}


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
    k = _metres_per_unit(unit)
    if model.base_link == model.tip_link:
        raise InputError(f"base link and tip link are both {model.base_link!r}; a URDF needs two links")
    model = with_limits(model, limits)  # positions from the table; effort and velocity from the dictionary
    doc = to_dict(model, convention, "rad")
    lengths = [abs(float(x)) for j in doc["joints"] for key, x in j.items() if key in ("d", "a", "x", "y")]
    w = _Chain(model, k, precision, limits or {}, k * max([1.0] + lengths))
    frames_note = _CHAINS[convention](w, doc)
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
    head += [f"  <link name={_xattr(ln, 'link')}/>" for ln in w.link_names + [model.tip_link]]
    return "\n".join(head + w.body + ["</robot>"]) + "\n"
