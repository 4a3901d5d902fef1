"""URDF input: the chain from a base link to a tip link as a local POE model (Drake's screw joints included)."""

from __future__ import annotations

import io
import math
import os
import re
import warnings
from collections import Counter
from dataclasses import dataclass

import numpy as np

from poe2dh.core.joints import HELICAL, PRISMATIC, REVOLUTE
from poe2dh.core.poe import LocalPOE, POEModel, from_local
from poe2dh.errors import InputError, InputNote
from poe2dh.formats._chain import Chain
from poe2dh.formats._io import is_number
from poe2dh.formats.xacro import read_urdf_text

__all__ = ['URDFChain', 'load_chain', 'load_urdf', 'InputNote', 'DRAKE_NS']


#: Drake's URDF extension namespace (screw joints: type="screw", <drake:screw_thread_pitch value="m/rev"/>).
DRAKE_NS = "http://drake.mit.edu"


MOVABLE = {"revolute": REVOLUTE, "continuous": REVOLUTE, "prismatic": PRISMATIC, "screw": HELICAL}


KNOWN = set(MOVABLE) | {"fixed", "floating", "planar"}


@dataclass(frozen=True, eq=False)
class URDFChain(Chain):
    """A serial chain read from a URDF (URDF units and sign), and the text Pinocchio is given for it."""

    urdf_text: str


def _excerpt(s: str, limit: int = 60) -> str:
    return repr(s if len(s) <= limit else s[:limit] + "...")


def _floats(s: str | None, n: int, where: str) -> np.ndarray | None:
    if s is None:
        return None
    toks = s.split()
    if not all(map(is_number, toks)):
        raise InputError(f"{where}: not numbers: {_excerpt(s)}")
    vals = [float(x) for x in toks]
    if len(vals) != n:
        raise InputError(f"{where}: expected {n} numbers, got {len(vals)}: {_excerpt(s)}")
    if not all(math.isfinite(v) for v in vals):
        raise InputError(f"{where}: NaN or inf in {_excerpt(s)}")
    return np.array(vals)


def _origin(xyz, rpy) -> np.ndarray:
    """URDF <origin>: translation xyz, rotation Rz(yaw) Ry(pitch) Rx(roll) (fixed-axis roll-pitch-yaw)."""
    T = np.eye(4)
    if rpy is not None:
        r, p, y = (float(x) for x in rpy)
        sr, sp, sy, cr, cp, cy = math.sin(r), math.sin(p), math.sin(y), math.cos(r), math.cos(p), math.cos(y)
        # Products grouped as the usual static-xyz Euler formula, so the matrix is the one other URDF
        # readers build from these angles to the last bit (they agree on every bundled and third-party file).
        cc, cs, sc, ss = cr * cy, cr * sy, sr * cy, sr * sy
        T[:3, :3] = [[cp * cy, sp * sc - cs, sp * cc + ss],
                     [cp * sy, sp * ss + cc, sp * cs - sc],
                     [-sp, cp * sr, cp * cr]]
    if xyz is not None:
        T[:3, 3] = xyz
    return T


def rpy_of(R: np.ndarray) -> tuple[float, float, float]:
    """URDF (roll, pitch, yaw) of R = Rz(yaw) Ry(pitch) Rx(roll), the inverse of _origin's rotation.

    At gimbal lock (pitch = +-pi/2) the yaw is put into roll (yaw = 0).
    """
    c = math.hypot(R[0, 0], R[1, 0])
    pitch = math.atan2(-R[2, 0], c)
    if c < 1e-12:
        return math.atan2(-R[1, 2], R[1, 1]), pitch, 0.0
    return math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])


_XML_DECL = re.compile(r"^(\ufeff?\s*<\?xml\b[^>]*?\bversion\s*=\s*)([\"'])([^\"']*)\2")


_ROBOT_TAG = re.compile(r"<robot\b")


_NS_DECL = re.compile(r"\bxmlns:drake\s*=")


_DRAKE_USE = re.compile(r"<\s*/?\s*drake:|\sdrake:[\w.-]+\s*=")


def repair(text: str, where: str) -> str:
    """The text with what other URDF parsers tolerate made well-formed, so lxml, yourdfpy and Pinocchio agree.

    Pinocchio (urdfdom), yourdfpy and Drake read these files; none of the
    repairs can add content: trailing NUL bytes (a C string's terminator)
    are dropped; any XML declaration version (urdfdom ignores it) is read as
    1.0; a ``drake:`` prefix used without its namespace declaration gets
    Drake's; a joint whose parent is ``world`` with no such link (Drake's
    implicit world body) gets ``<link name="world"/>``.
    """
    text = text.rstrip("\0")
    if "\0" in text:
        raise InputError(f"{where}: binary data (a NUL byte before the end), expected a text file")
    m = _XML_DECL.match(text)
    if m and m.group(3) != "1.0":
        text = text[:m.start(3)] + "1.0" + text[m.end(3):]
    root = _ROBOT_TAG.search(text)
    if root is None:
        return text
    extra = ""
    if _DRAKE_USE.search(text) and not _NS_DECL.search(text):
        extra = f' xmlns:drake="{DRAKE_NS}"'
    text = text[:root.end()] + extra + text[root.end():]
    if (re.search(r"<parent\s+link\s*=\s*[\"']world[\"']", text)
            and not re.search(r"<link\s+name\s*=\s*[\"']world[\"']", text)):
        close = text.find(">", root.end())
        if close > 0:
            selfclosing = text[close - 1] == "/"
            if not selfclosing:
                text = text[:close + 1] + '\n  <link name="world"/>' + text[close + 1:]
    return text


#: Joint types urdfdom (Pinocchio's parser) and yourdfpy read; any other is only allowed off the chain.
URDFDOM = {"revolute", "continuous", "prismatic", "fixed", "floating", "planar"}


def _structure(text: str, where: str):
    """Raw XML pass: {joint: info} and link names, with every structural error named."""
    from lxml import etree

    # The same parser yourdfpy uses, strict: if this pass accepts the file,
    # yourdfpy never falls back to its silent recover mode.
    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False)
    try:
        root = etree.fromstring(text.encode("utf-8"), parser)
    except etree.XMLSyntaxError as e:
        raise InputError(f"{where}: not well-formed XML: {_excerpt(str(e), 120)}") from None
    if root.tag != "robot":
        raise InputError(f"{where}: root element is <{root.tag}>, expected <robot>")
    links = []
    for el in root.findall("link"):
        name = el.get("name")
        if not name:
            raise InputError(f"{where}: a <link> has no name")
        links.append(name)
    dup = {x for x, k in Counter(links).items() if k > 1}  # Counter: list.count per link is quadratic
    if dup:
        raise InputError(f"{where}: duplicate link name {sorted(dup)[0]!r}")
    joints = {}
    # Drake writes its screw joint as <drake:joint type="screw">, which URDF parsers skip.
    for el in root.findall("joint") + root.findall(f"{{{DRAKE_NS}}}joint"):
        name = el.get("name")
        if not name:
            raise InputError(f"{where}: a <joint> has no name")
        jw = f"{where}: joint {name!r}"
        if name in joints:
            raise InputError(f"{where}: duplicate joint name {name!r}")
        jtype = el.get("type")
        if not jtype:
            raise InputError(f"{jw}: unknown joint type {jtype!r} (no type attribute)")
        parent, child = el.find("parent"), el.find("child")
        if parent is None or not parent.get("link") or child is None or not child.get("link"):
            raise InputError(f"{jw}: needs <parent link=...> and <child link=...>")
        for role, ln in (("parent", parent.get("link")), ("child", child.get("link"))):
            if ln not in links:
                raise InputError(f"{jw}: {role} link {ln!r} is not defined")
        origin = el.find("origin")
        xyz = rpy = a = None
        if origin is not None:
            xyz = _floats(origin.get("xyz"), 3, f"{jw}: origin xyz")
            rpy = _floats(origin.get("rpy"), 3, f"{jw}: origin rpy")
        axis = el.find("axis")
        if axis is not None:
            a = _floats(axis.get("xyz"), 3, f"{jw}: axis xyz")
            if a is not None and jtype in MOVABLE:
                na = float(np.linalg.norm(a))
                # Normalising a subnormal or overflowing axis is not a direction.
                if not (1e-9 < na < 1e9):
                    raise InputError(f"{jw}: axis {_excerpt(axis.get('xyz'))} is zero or degenerate (norm {na:.3g})")
        pitch = None
        if jtype == "screw":
            el_p = el.find(f"{{{DRAKE_NS}}}screw_thread_pitch")
            if el_p is None:
                raise InputError(f"{jw}: screw joint needs <drake:screw_thread_pitch value=...> "
                                 f"(namespace {DRAKE_NS})")
            pitch = float(_floats(el_p.get("value"), 1, f"{jw}: drake:screw_thread_pitch")[0])
        lim = el.find("limit")
        lower = upper = None
        if lim is not None:
            lo = lim.get("lower")
            up = lim.get("upper")
            lower = float(_floats(lo, 1, f"{jw}: limit lower")[0]) if lo is not None else None
            upper = float(_floats(up, 1, f"{jw}: limit upper")[0]) if up is not None else None
        joints[name] = dict(type=jtype, parent=parent.get("link"), child=child.get("link"), element=el,
                            mimic=el.find("mimic") is not None, pitch=pitch, lower=lower, upper=upper,
                            origin=_origin(xyz, rpy), axis=a)
    parent_of = {}
    for name, j in joints.items():
        if j["child"] in parent_of:
            raise InputError(f"{where}: link {j['child']!r} has two parents "
                             f"(joints {parent_of[j['child']]!r} and {name!r})")
        parent_of[j["child"]] = name
    roots = [ln for ln in links if ln not in parent_of]
    if not links:
        raise InputError(f"{where}: no <link> elements (an empty <robot>)")
    if not roots:
        raise InputError(f"{where}: the joints form a cycle (no root link)")
    # A cycle not through the root: some link never reached from the roots.
    children = {}
    for name, j in joints.items():
        children.setdefault(j["parent"], []).append(name)
    seen, stack = set(), list(roots)
    while stack:
        ln = stack.pop()
        seen.add(ln)
        stack += [joints[jn]["child"] for jn in children.get(ln, [])]
    cyc = [ln for ln in links if ln not in seen]
    if cyc:
        raise InputError(f"{where}: the joints form a cycle through link {cyc[0]!r}")
    return root.get("name") or "", links, joints, parent_of, children, roots, root


def _default_tip(base, joints, children, where):
    """End of the unique longest chain of movable joints below base: the child of its last movable joint.

    Chains stop before a mimic joint (it has no variable of its own, so no chain through it converts).
    """
    best, ends, mimics = -1, [], []
    stack = [(base, 0, None)]
    while stack:
        link, count, last_end = stack.pop()
        kids = children.get(link, [])
        if last_end is not None:
            if count > best:
                best, ends = count, [last_end]
            elif count == best and last_end not in ends:
                ends.append(last_end)
        for jn in kids:
            j = joints[jn]
            if j["type"] in MOVABLE and j["mimic"]:
                mimics.append(jn)
                continue
            if j["type"] not in KNOWN:  # ball, universal: no chain through it converts
                continue
            if j["type"] in MOVABLE:
                stack.append((j["child"], count + 1, j["child"]))
            else:
                stack.append((j["child"], count, last_end))
    if best <= 0:
        hint = (f" (only behind mimic joints, e.g. {sorted(mimics)[0]!r}; poe2dh gives every joint its own "
                "variable and does not support mimic joints)") if mimics else ""
        raise InputError(f"{where}: no movable joint below link {base!r}{hint}")
    if len(ends) > 1:
        raise InputError(f"{where}: several chains of {best} movable joints below {base!r}, ending at "
                         f"{', '.join(sorted(ends))}; pass --tip LINK")
    # Follow a unique run of fixed joints (flange, tool0): that is still the same chain.
    end = ends[0]
    while len(children.get(end, [])) == 1 and joints[children[end][0]]["type"] == "fixed":
        end = joints[children[end][0]]["child"]
    unknown = [jn for jn in children.get(end, []) if joints[jn]["type"] not in KNOWN]
    if unknown:
        # The longest convertible chain stops right where a joint of unknown type goes on: that
        # joint is most likely the arm's, so stopping silently would convert a different robot.
        jn = sorted(unknown)[0]
        raise InputError(f"{where}: joint {jn!r} below {end!r} has unknown joint type {joints[jn]['type']!r} "
                         "(poe2dh converts revolute, continuous, prismatic, fixed and Drake's screw); "
                         f"pass --tip {end} to convert the chain up to it")
    fixed_kids = [joints[jn]["child"] for jn in children.get(end, []) if joints[jn]["type"] == "fixed"]
    if len(fixed_kids) > 1:
        warnings.warn(f"{where}: tip {end!r} (the default) has several fixed children "
                      f"({', '.join(sorted(fixed_kids))}); pass --tip LINK to end the chain at one of them",
                      InputNote, stacklevel=3)
    return end


def load_chain(path: str, base: str | None = None, tip: str | None = None,
               packages: dict | None = None, trust_xacro: bool = False, strict: bool = False) -> URDFChain:
    """Read the serial chain base -> tip of a URDF (or xacro) file.

    The chain comes from this module's own XML pass.  ``strict`` also has
    yourdfpy read the whole file, refusing what it
    cannot parse (e.g. malformed numbers in inertial, geometry or dynamics
    elements, which do not change the kinematics) and any joint origin or
    axis it reads differently.
    """
    text = repair(read_urdf_text(path, packages, trust_xacro), path)
    robot_name, links, joints, parent_of, children, roots, root = _structure(text, path)
    if base is None:
        if len(roots) > 1:
            shown = ', '.join(roots[:8]) + (f', ... ({len(roots)} in all)' if len(roots) > 8 else '')
            raise InputError(f"{path}: several root links ({shown}); pass --base LINK")
        base = roots[0]
    elif base not in links:
        raise InputError(f"{path}: --base {base!r} is not a link of this URDF")
    if tip is None:
        tip = _default_tip(base, joints, children, path)
    elif tip not in links:
        raise InputError(f"{path}: --tip {tip!r} is not a link of this URDF")
    path_joints = []
    link = tip
    while link != base:
        if link not in parent_of:
            raise InputError(f"{path}: tip link {tip!r} is not below base link {base!r}")
        jn = parent_of[link]
        path_joints.append(jn)
        link = joints[jn]["parent"]
    path_joints.reverse()
    for jn in path_joints:
        j = joints[jn]
        if j["type"] not in KNOWN:
            raise InputError(f"{path}: joint {jn!r} on the chain {base} -> {tip} has unknown joint type "
                             f"{j['type']!r} (poe2dh converts revolute, continuous, prismatic, fixed and Drake's "
                             f"screw): pass --tip {j['parent']} to end the chain before it")
        if j["type"] in ("floating", "planar"):
            raise InputError(f"{path}: joint {jn!r} on the chain {base} -> {tip} is {j['type']}; "
                             "only revolute, continuous, prismatic, screw and fixed joints convert")
        if j["mimic"] and j["type"] in MOVABLE:
            raise InputError(f"{path}: joint {jn!r} on the chain {base} -> {tip} is a mimic joint; poe2dh gives "
                             f"every joint its own variable and does not support mimic joints: pass --tip "
                             f"{j['parent']} to end the chain before it")
    movable = [jn for jn in path_joints if joints[jn]["type"] in MOVABLE]
    if not movable:
        raise InputError(f"{path}: no movable joint on the chain {base} -> {tip}")

    text = _fix_off_chain(text, root, joints, set(path_joints))
    if strict:
        _strict_check(text, path, joints, path_joints)
    H, eta, types, lower, upper, cont = [], [], [], [], [], []
    acc = np.eye(4)
    for jn in path_joints:
        info = joints[jn]
        origin, axis = info["origin"], info["axis"]
        acc = acc @ origin
        if info["type"] not in MOVABLE:
            continue
        axis = np.array([1.0, 0.0, 0.0]) if axis is None else np.asarray(axis, dtype=float)
        na = float(np.linalg.norm(axis))
        if abs(na - 1.0) > 1e-12:
            warnings.warn(f"{path}: joint {jn!r}: axis {axis.tolist()} is not a unit vector; normalised",
                          InputNote, stacklevel=2)
        axis = axis / na
        jtype = MOVABLE[info["type"]]
        if jtype == PRISMATIC:
            twist = np.concatenate([np.zeros(3), axis])
        elif jtype == HELICAL:
            # Drake's screw_thread_pitch is metres per revolution; ours is per radian.
            twist = np.concatenate([axis, info["pitch"] / (2 * math.pi) * axis])
        else:
            twist = np.concatenate([axis, np.zeros(3)])
        H.append(acc)
        eta.append(twist)
        types.append(jtype)
        unlimited = info["type"] == "continuous" or info["lower"] is None or info["upper"] is None
        lo, up = (-math.pi, math.pi) if unlimited or info["lower"] >= info["upper"] else (info["lower"], info["upper"])
        lower.append(lo)
        upper.append(up)
        cont.append(info["type"] == "continuous")
        acc = np.eye(4)
    H.append(acc)
    local = LocalPOE(np.array(H), np.array(eta), tuple(types), tuple(movable))
    model = from_local(local, robot=robot_name, base_link=base, tip_link=tip, length_unit="m")
    return URDFChain(path, robot_name, base, tip, local, model, np.array(lower), np.array(upper),
                     tuple(cont), text)


def _fix_off_chain(text: str, root, joints: dict, on_chain: set) -> str:
    """The text with every off-chain joint urdfdom cannot read (ball, universal, drake:joint) made fixed.

    Off the chain such a joint changes nothing we compute, but urdfdom refuses
    an unknown type, and skips a drake:joint (leaving its child a second root):
    Pinocchio, which must parse the file to check us, would then refuse it.
    """
    from lxml import etree

    changed = False
    for name, j in joints.items():
        el = j["element"]
        if name in on_chain or (j["type"] in URDFDOM and el.tag == "joint"):
            continue
        new = etree.Element("joint", name=name, type="fixed")
        for tag in ("origin", "parent", "child"):
            sub = el.find(tag)
            if sub is not None:
                new.append(etree.fromstring(etree.tostring(sub)))
        new.tail = el.tail
        el.getparent().replace(el, new)
        changed = True
    if not changed:
        return text
    return etree.tostring(root, encoding="unicode")


def _yourdfpy(text: str, path: str):
    import logging

    import yourdfpy

    logging.getLogger("yourdfpy").setLevel(logging.ERROR)
    try:
        return yourdfpy.URDF.load(io.BytesIO(text.encode("utf-8")), build_scene_graph=False,
                                  build_collision_scene_graph=False, load_meshes=False,
                                  load_collision_meshes=False,
                                  mesh_dir=os.path.dirname(os.path.abspath(path)))
    except Exception as e:  # yourdfpy raises assorted types on malformed files
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise InputError(f"{path}: yourdfpy could not read the URDF: {msg}") from None


def _strict_check(text: str, path: str, joints: dict, path_joints) -> None:
    """yourdfpy reads the file, and reads each chain joint's origin and axis as our pass did (bit for bit)."""
    yj = {j.name: j for j in _yourdfpy(text, path).robot.joints}
    for jn in path_joints:
        if jn not in yj:  # a drake:joint, which yourdfpy does not see
            continue
        j, info = yj[jn], joints[jn]
        origin = np.eye(4) if j.origin is None else np.asarray(j.origin, dtype=float)
        axis = np.array([1.0, 0.0, 0.0]) if info["axis"] is None else info["axis"]
        if not (np.array_equal(origin, info["origin"]) and np.array_equal(np.asarray(j.axis, dtype=float), axis)):
            raise InputError(f"{path}: joint {jn!r}: yourdfpy reads its origin or axis differently")


def load_urdf(path: str, base: str | None = None, tip: str | None = None,
              packages: dict | None = None) -> POEModel:
    """Base-form POE model of the chain base -> tip (lengths in m, URDF joint names and signs)."""
    return load_chain(path, base, tip, packages).model
