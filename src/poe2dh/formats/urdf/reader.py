"""URDF input: yourdfpy reads the file; the chain from a base link to a tip link becomes a local POE model.

Before yourdfpy sees the text, a pre-pass makes well-formed what other URDF readers tolerate (repair),
an XML pass checks the structure (names, parents, cycles, number syntax) and selects the chain, and
off-chain joints urdfdom cannot read are made fixed (so Pinocchio, the oracle, parses the same text).
yourdfpy then reads every joint origin (xyz, rpy), axis and limit; Drake's screw joints
(``<drake:joint type="screw">``) are handed to it as plain joints, their pitch read from
``<drake:screw_thread_pitch>``.  yourdfpy is imported only here, when a URDF or xacro is read.
"""

from __future__ import annotations

import io
import math
import re
import warnings
from collections import Counter
from dataclasses import dataclass

import numpy as np

from poe2dh.core.joints import HELICAL, PRISMATIC, REVOLUTE
from poe2dh.core.poe import LocalPOE, POEModel, from_local
from poe2dh.errors import InputError, InputNote
from poe2dh.formats.chain import Chain
from poe2dh.textio.files import is_number
from poe2dh.formats.xacro import read_urdf_text

__all__ = ['URDFChain', 'load_chain', 'load_urdf', 'yourdfpy_urdf', 'InputNote', 'DRAKE_NS']


#: Drake's URDF extension namespace (screw joints: type="screw", <drake:screw_thread_pitch value="m/rev"/>).
DRAKE_NS = "http://drake.mit.edu"


MOVABLE = {"revolute": REVOLUTE, "continuous": REVOLUTE, "prismatic": PRISMATIC, "screw": HELICAL}


KNOWN = set(MOVABLE) | {"fixed", "floating", "planar"}


@dataclass(frozen=True, eq=False)
class URDFChain(Chain):
    """A serial chain read from a URDF (URDF units and sign), and the text Pinocchio is given for it.

    ``frames``: per joint on the chain base -> tip (fixed ones too), (name, origin 4x4 in the parent link,
    axis (3,) as written or None for a fixed joint), as yourdfpy read them.
    """

    urdf_text: str
    frames: tuple = ()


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
    """The guard pass over the XML: {joint: info} and link names, every structural error and malformed number named.

    It reads the tree (which link hangs from which, by which joint type) to select the chain; the
    joints' origins, axes and limits are left to yourdfpy.
    """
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
        # The number guard: yourdfpy reads these with Python's float(), which also takes '1_000', 'nan' or
        # a full-width digit; urdfdom (Pinocchio, ROS) does not, so neither do we.
        origin = el.find("origin")
        if origin is not None:
            _floats(origin.get("xyz"), 3, f"{jw}: origin xyz")
            _floats(origin.get("rpy"), 3, f"{jw}: origin rpy")
        axis = el.find("axis")
        if axis is not None:
            _floats(axis.get("xyz"), 3, f"{jw}: axis xyz")
        pitch = None
        if jtype == "screw":  # Drake's extension, which yourdfpy does not read
            el_p = el.find(f"{{{DRAKE_NS}}}screw_thread_pitch")
            if el_p is None:
                raise InputError(f"{jw}: screw joint needs <drake:screw_thread_pitch value=...> "
                                 f"(namespace {DRAKE_NS})")
            pitch = float(_floats(el_p.get("value"), 1, f"{jw}: drake:screw_thread_pitch")[0])
        lim = el.find("limit")
        if lim is not None:
            for key in ("lower", "upper"):
                _floats(lim.get(key), 1, f"{jw}: limit {key}")
        joints[name] = dict(type=jtype, parent=parent.get("link"), child=child.get("link"), element=el,
                            mimic=el.find("mimic") is not None, pitch=pitch)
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
               packages: dict | None = None, trust_xacro: bool = False, *, roots=(), args: dict | None = None,
               text: str | None = None, xacro: bool | None = None) -> URDFChain:
    """Read the serial chain base -> tip of a URDF (or xacro) file; yourdfpy reads its joints.

    ``text``: the file's content when already read (standard input, :func:`poe2dh.loads`; path is then
    its label); ``xacro``: expand it as xacro (default: a .xacro name); ``args``: xacro arguments
    (name -> value, as ``name:=value`` on xacro's command line); ``roots``: folders besides the model's
    own that xacro includes may come from.  With no ``base``, a chain below a planar or floating
    root joint (a mobile base) starts at that joint's child, with a note.
    """
    text = repair(read_urdf_text(path, packages, trust_xacro, roots=roots, args=args, text=text, xacro=xacro), path)
    robot_name, links, joints, parent_of, children, roots_, root = _structure(text, path)
    chosen = base is not None
    if base is None:
        if len(roots_) > 1:
            shown = ', '.join(roots_[:8]) + (f', ... ({len(roots_)} in all)' if len(roots_) > 8 else '')
            raise InputError(f"{path}: several root links ({shown}); pass --base LINK")
        base = roots_[0]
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
    mobile = [k for k, jn in enumerate(path_joints) if joints[jn]["type"] in ("floating", "planar")]
    if mobile and not chosen and not any(joints[jn]["type"] in MOVABLE for jn in path_joints[:mobile[-1]]):
        # A mobile base: the robot moves on a planar or floating joint no chain of ours holds; the chain
        # starts at the link above the first joint after it that one can.
        jn = path_joints[mobile[-1]]
        base = joints[jn]["child"]
        path_joints = path_joints[mobile[-1] + 1:]
        warnings.warn(f"{path}: joint {jn!r} is {joints[jn]['type']} (a mobile base): the chain starts at its "
                      f"child {base!r}; pass --base LINK to start elsewhere", InputNote, stacklevel=2)
    for jn in path_joints:
        j = joints[jn]
        if j["type"] not in KNOWN:
            raise InputError(f"{path}: joint {jn!r} on the chain {base} -> {tip} has unknown joint type "
                             f"{j['type']!r} (poe2dh converts revolute, continuous, prismatic, fixed and Drake's "
                             f"screw): pass --tip {j['parent']} to end the chain before it")
        if j["type"] in ("floating", "planar"):
            raise InputError(f"{path}: joint {jn!r} on the chain {base} -> {tip} is {j['type']}; only revolute, "
                             f"continuous, prismatic, screw and fixed joints convert: pass --base {j['child']} "
                             f"to start the chain after it, or --tip {j['parent']} to end it before")
        if j["mimic"] and j["type"] in MOVABLE:
            raise InputError(f"{path}: joint {jn!r} on the chain {base} -> {tip} is a mimic joint; poe2dh gives "
                             f"every joint its own variable and does not support mimic joints: pass --tip "
                             f"{j['parent']} to end the chain before it")
    movable = [jn for jn in path_joints if joints[jn]["type"] in MOVABLE]
    if not movable:
        raise InputError(f"{path}: no movable joint on the chain {base} -> {tip}")

    text = _fix_off_chain(text, root, joints, set(path_joints))
    read = _yourdfpy(root, path)
    H, eta, types, lower, upper, cont, frames = [], [], [], [], [], [], []
    acc = np.eye(4)
    for jn in path_joints:
        info, yj = joints[jn], read[jn]
        origin = np.eye(4) if yj.origin is None else np.asarray(yj.origin, dtype=float)
        acc = acc @ origin
        if info["type"] not in MOVABLE:
            frames.append((jn, origin, None))
            continue
        axis = _axis(info["element"], yj, f"{path}: joint {jn!r}")
        frames.append((jn, origin, axis))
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
        lo = up = None
        if yj.limit is not None:
            lo, up = yj.limit.lower, yj.limit.upper
        unlimited = info["type"] == "continuous" or lo is None or up is None
        lo, up = (-math.pi, math.pi) if unlimited or lo >= up else (float(lo), float(up))
        lower.append(lo)
        upper.append(up)
        cont.append(info["type"] == "continuous")
        acc = np.eye(4)
    H.append(acc)
    local = LocalPOE(np.array(H), np.array(eta), tuple(types), tuple(movable))
    model = from_local(local, robot=robot_name, base_link=base, tip_link=tip, length_unit="m")
    return URDFChain(path, robot_name, base, tip, local, model, np.array(lower), np.array(upper),
                     tuple(cont), text, tuple(frames))


def _axis(el, yj, where: str) -> np.ndarray:
    """A movable joint's axis as yourdfpy read it, after urdfdom's rule for an <axis> without xyz.

    No <axis> element is the x axis, to urdfdom and yourdfpy alike.  An <axis> without xyz is a zero
    axis to urdfdom (so Pinocchio's joint does not turn about any line) but (1, 0, 0) to yourdfpy:
    refused, since no reading of it is the robot both agree on.
    """
    ax = el.find("axis")
    if ax is not None and ax.get("xyz") is None:
        raise InputError(f"{where}: <axis> has no xyz attribute (urdfdom, and so Pinocchio and ROS, read a zero "
                         "axis there, yourdfpy the x axis); write the axis, e.g. <axis xyz=\"1 0 0\"/>")
    axis = np.asarray(yj.axis, dtype=float)
    na = float(np.linalg.norm(axis))
    # Normalising a subnormal or overflowing axis is not a direction.
    if not (1e-9 < na < 1e9):
        raise InputError(f"{where}: axis {_excerpt(ax.get('xyz'))} is zero or degenerate (norm {na:.3g})")
    return axis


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


def _yourdfpy(root, path: str) -> dict:
    """{joint name: yourdfpy's Joint} of the (checked) tree, meshes never loaded; Drake's joints handed in as plain ones."""
    return yourdfpy_urdf(root, path).joint_map


def yourdfpy_urdf(root, path: str):
    """yourdfpy's URDF of a checked tree (an lxml element or the URDF's text), meshes never loaded.

    Drake's joints are handed in as plain ones; an unnamed robot gets the empty name yourdfpy needs.
    """
    from copy import deepcopy

    import yourdfpy
    from lxml import etree

    doc = etree.fromstring(root.encode("utf-8")) if isinstance(root, str) else deepcopy(root)
    for el in doc.iter(f"{{{DRAKE_NS}}}joint"):
        el.tag = "joint"
    if doc.get("name") is None:  # yourdfpy needs one; urdfdom's name check is not ours to make
        doc.set("name", "")
    try:
        urdf = yourdfpy.URDF.load(io.BytesIO(etree.tostring(doc)), build_scene_graph=False,
                                  build_collision_scene_graph=False, load_meshes=False, load_collision_meshes=False)
    except Exception as e:  # yourdfpy raises assorted types on what it cannot read (a mass of "heavy")
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise InputError(f"{path}: yourdfpy could not read the URDF: {msg}") from None
    return urdf


def load_urdf(path: str, base: str | None = None, tip: str | None = None,
              packages: dict | None = None) -> POEModel:
    """Base-form POE model of the chain base -> tip (lengths in m, URDF joint names and signs)."""
    return load_chain(path, base, tip, packages).model
