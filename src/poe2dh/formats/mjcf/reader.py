"""MuJoCo MJCF -> local POE -> base POE: the chain from a base body to a tip body; and D-H -> MJCF.

An MJCF body tree is a local POE form too: H_i is the body's pos/orientation
(bodies without joints folded in), eta_i comes from the joint's pos and axis
in its body.  The reader is our own XML pass (MuJoCo is not needed to read a
file); its conventions are MuJoCo's:

* orientation: ``quat`` (w x y z, normalised), ``axisangle``, ``euler``
  (sequence from ``<compiler eulerseq>``, default ``xyz``; a lowercase
  letter turns about the rotated axis, uppercase about the fixed one),
  ``xyaxes`` (y made orthogonal to x, z = x cross y), ``zaxis`` (the minimal
  rotation taking +z to it); at most one per element;
* angles (euler, axisangle, hinge range and ref) in ``<compiler angle>``,
  whose default is **degree**;
* ``<default>`` classes (nested, each inheriting its parent's), ``class``
  and ``childclass``; ``<frame>`` elements compose into their bodies;
* ``<include file>`` resolved relative to the top-level file's folder (as
  MuJoCo does, also for nested includes), never outside it;
* several joints in one body act in the order written, each about its own
  pos/axis in the body frame as moved by the joints before it;
* joint variable q = MuJoCo's qpos: the pose written in the XML is
  qpos = ref (MuJoCo's qpos0), so the model at q = 0 is the XML pose moved by
  -ref on each joint;
* range is the joint limit when the joint is limited (``limited="true"``,
  or ``"auto"`` with a range given while ``autolimits`` is on, its default).

Default base: the worldbody's only child body when it has no joint (a fixed
robot base) or a free joint (a floating base); otherwise ``world`` (the
worldbody).  Default tip: the end of the unique longest chain of hinge/slide
joints below the base (chains stop at ball and free joints), followed
through a unique run of joint-less child bodies.
"""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass

import numpy as np

from poe2dh.core import lie
from poe2dh.core.joints import PRISMATIC, REVOLUTE
from poe2dh.core.poe import LocalPOE, POEModel, from_local, length_scale
from poe2dh.errors import InputError
from poe2dh.formats._chain import Chain
from poe2dh.formats._io import _refuse_entities
from poe2dh.formats.urdf.reader import InputNote, _excerpt, _floats

__all__ = ['MJCFChain', 'load_chain', 'load_mjcf', 'read_mjcf', 'is_mjcf']


WORLD = "world"


#: Nested <include> depth and total number of included files a model may use.
MAX_INCLUDE_DEPTH = 16


MAX_INCLUDES = 256


MOVABLE = {"hinge": REVOLUTE, "slide": PRISMATIC}


JOINT_TYPES = ("hinge", "slide", "ball", "free")


@dataclass(frozen=True, eq=False)
class MJCFChain(Chain):
    """A serial chain read from an MJCF file (q = qpos), and the model's text for MuJoCo."""

    mjcf_text: str  # the model with every <include> inlined
    limited: tuple = ()  # per joint: True when the file gives it a range (else lower/upper are the samplers')


def is_mjcf(text: str) -> bool:
    """True when the XML's root element is <mujoco> (content sniffing for .xml files)."""
    head = text.lstrip()
    while head.startswith("<?") or head.startswith("<!--"):
        end = head.find("?>") + 2 if head.startswith("<?") else head.find("-->") + 3
        if end < 3:
            return False
        head = head[end:].lstrip()
    return head.startswith("<mujoco") and (len(head) == 7 or not (head[7].isalnum() or head[7] in "_-:."))


def _parse(text: str, where: str):
    from lxml import etree

    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False,
                             remove_comments=True, remove_pis=True)
    try:
        return etree.fromstring(text.encode("utf-8"), parser)
    except etree.XMLSyntaxError as e:
        raise InputError(f"{where}: not well-formed XML: {_excerpt(str(e), 120)}") from None


def read_mjcf(path: str):
    """(root element with every <include> inlined, its text): size, entity and include guards applied."""
    from lxml import etree

    from poe2dh.formats._io import MAX_BYTES, read_text

    text = read_text(path)
    _refuse_entities(text, path)
    root = _parse(text, path)
    if root.tag != "mujoco":
        raise InputError(f"{path}: root element is <{root.tag}>, expected <mujoco>")
    folder = os.path.dirname(os.path.abspath(path))
    budget = {"files": 0, "bytes": len(text)}

    def expand(el, stack):
        for inc in list(el.iter("include")):
            where = stack[-1]
            name = inc.get("file")
            if not name:
                raise InputError(f"{where}: <include> without a file attribute")
            # MuJoCo resolves every include, nested ones too, against the top-level file's folder.
            full = os.path.normpath(os.path.join(folder, name))
            if os.path.isabs(name) or os.path.commonpath([folder, full]) != folder:
                raise InputError(f"{where}: <include file={name!r}> leaves the model's folder {folder}")
            if full in stack:
                raise InputError(f"{where}: <include file={name!r}> includes itself (loop)")
            if len(stack) > MAX_INCLUDE_DEPTH:
                raise InputError(f"{where}: includes nested deeper than {MAX_INCLUDE_DEPTH}")
            budget["files"] += 1
            if budget["files"] > MAX_INCLUDES:
                raise InputError(f"{path}: more than {MAX_INCLUDES} included files")
            sub = read_text(full)
            budget["bytes"] += len(sub)
            if budget["bytes"] > MAX_BYTES:
                raise InputError(f"{path}: the model and its includes are over the {MAX_BYTES} byte limit")
            _refuse_entities(sub, full)
            sroot = _parse(sub, full)
            expand(sroot, stack + [full])
            parent = inc.getparent()
            if parent is None:
                raise InputError(f"{where}: <include> cannot be the root element")
            pos = parent.index(inc)
            parent.remove(inc)
            for k, child in enumerate(list(sroot)):
                parent.insert(pos + k, child)

    try:
        expand(root, [os.path.abspath(path)])
    except InputError as e:  # an included file's error names the model it was included into, too
        if str(e).startswith(path):
            raise
        raise InputError(f"{path}: {e}") from None
    return root, etree.tostring(root, encoding="unicode")


def _quat_matrix(q) -> np.ndarray:
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def _elementary(axis, c, s) -> np.ndarray:
    """Rotation about a coordinate axis (+-e_k) with exact zeros, from (cos, sin) of the angle."""
    k = int(np.argmax(np.abs(axis)))
    s = s * float(np.sign(axis[k]))
    R = np.eye(3)
    i, j = (k + 1) % 3, (k + 2) % 3
    R[i, i] = R[j, j] = c
    R[j, i], R[i, j] = s, -s
    return R


def _orientation(el, compiler, where: str) -> np.ndarray:
    """3x3 rotation of an element's orientation attribute (identity if none); MuJoCo's conventions."""
    given = [k for k in ("quat", "axisangle", "euler", "xyaxes", "zaxis") if el.get(k) is not None]
    if len(given) > 1:
        raise InputError(f"{where}: several orientations given ({', '.join(given)}); MJCF allows one")
    if not given:
        return np.eye(3)
    key = given[0]
    unit = compiler["angle_unit"]
    if key == "quat":
        q = _floats(el.get(key), 4, f"{where}: quat")
        nq = float(np.linalg.norm(q))
        if not 1e-9 < nq < 1e9:
            raise InputError(f"{where}: quat {_excerpt(el.get(key))} is zero or degenerate")
        return _quat_matrix(q / nq)
    if key == "axisangle":
        v = _floats(el.get(key), 4, f"{where}: axisangle")
        axis = _unit(v[:3], f"{where}: axisangle axis", el.get(key))
        return _rotation_about(axis, v[3] * unit)
    if key == "euler":
        a = _floats(el.get(key), 3, f"{where}: euler") * unit
        R = np.eye(3)
        for letter, angle in zip(compiler["eulerseq"], a):
            Rk = _rotation_about(np.eye(3)["xyz".index(letter.lower())], angle)
            # Lowercase: about the rotated (body) axis, post-multiplied; uppercase: the fixed axis.
            R = R @ Rk if letter.islower() else Rk @ R
        return R
    if key == "xyaxes":
        v = _floats(el.get(key), 6, f"{where}: xyaxes")
        x = _unit(v[:3], f"{where}: xyaxes x", el.get(key))
        y = v[3:] - (v[3:] @ x) * x
        y = _unit(y, f"{where}: xyaxes y (parallel to x)", el.get(key))
        return np.column_stack([x, y, np.cross(x, y)])
    z = _unit(_floats(el.get(key), 3, f"{where}: zaxis"), f"{where}: zaxis", el.get(key))
    # The minimal rotation taking +z to z: about z0 x z by the angle between them.
    c = float(z[2])
    axis = np.array([-z[1], z[0], 0.0])
    s = float(np.linalg.norm(axis))
    if s < 1e-15:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    return _rotation_about(axis / s, math.atan2(s, c))


def _rotation_about(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues rotation about a unit axis; exact zeros for coordinate axes at right angles."""
    c, s = math.cos(angle), math.sin(angle)
    if abs(angle) == math.pi / 2:
        c = 0.0
    elif abs(angle) == math.pi:
        s = 0.0
    if np.count_nonzero(axis) == 1:
        return _elementary(axis, c, s)
    K = lie.hat3(axis)
    return np.eye(3) + s * K + (1 - c) * (K @ K)


def _unit(v, where, raw) -> np.ndarray:
    n = float(np.linalg.norm(v))
    if not 1e-9 < n < 1e9:
        raise InputError(f"{where}: {_excerpt(raw)} is zero or degenerate (norm {n:.3g})")
    return v / n


def _pose(el, compiler, where) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = _orientation(el, compiler, where)
    p = _floats(el.get("pos"), 3, f"{where}: pos")
    if p is not None:
        T[:3, 3] = p
    return T


def _compiler(root, where) -> dict:
    attrs = {}
    for el in root.iter("compiler"):
        attrs.update(el.attrib)
    angle = attrs.get("angle", "degree")
    if angle not in ("degree", "radian"):
        raise InputError(f"{where}: <compiler angle={angle!r}>: expected degree or radian")
    seq = attrs.get("eulerseq", "xyz")
    if len(seq) != 3 or any(c not in "xyzXYZ" for c in seq):
        raise InputError(f"{where}: <compiler eulerseq={seq!r}>: expected three letters of xyzXYZ")
    if attrs.get("coordinate", "local") != "local":
        raise InputError(f"{where}: <compiler coordinate={attrs['coordinate']!r}> is not supported "
                         "(MuJoCo itself reads only local coordinates)")
    auto = attrs.get("autolimits", "true")
    if auto not in ("true", "false"):
        raise InputError(f"{where}: <compiler autolimits={auto!r}>: expected true or false")
    return dict(angle_unit=math.pi / 180 if angle == "degree" else 1.0, eulerseq=seq, autolimits=auto == "true")


def _defaults(root, where) -> dict:
    """{class: {tag: attrs}}: each <default> class has its parent's attributes, overridden by its own."""
    classes = {}

    def visit(el, inherited, top):
        name = el.get("class") or ("main" if top else None)
        if name is None:
            raise InputError(f"{where}: a nested <default> has no class name")
        if name in classes:
            raise InputError(f"{where}: <default class={name!r}> is defined twice")
        own = {tag: dict(attrs) for tag, attrs in inherited.items()}
        for child in el:
            if child.tag != "default" and isinstance(child.tag, str):
                own.setdefault(child.tag, {}).update(child.attrib)
        classes[name] = own
        for child in el:
            if child.tag == "default":
                visit(child, own, False)

    for el in root.findall("default"):
        visit(el, {}, True)
    classes.setdefault("main", {})
    return classes


@dataclass
class _Body:
    name: str
    parent: int
    pose: np.ndarray  # in the parent body's frame
    joints: list  # dicts, in MuJoCo's order


def _bodies(root, compiler, classes, where) -> list:
    world = root.find("worldbody")
    bodies = [_Body(WORLD, -1, np.eye(4), [])]
    if world is None:
        return bodies
    names = {WORLD}

    def joint_info(el, cls, bname, k):
        c = el.get("class") or cls
        if c not in classes:
            raise InputError(f"{where}: body {bname!r}: joint class {c!r} is not defined")
        if el.tag == "freejoint":
            return dict(name=el.get("name") or f"{bname}:joint{k}", type="free")
        attrs = dict(classes[c].get("joint", {}))
        attrs.update(el.attrib)
        jname = el.get("name") or f"{bname}:joint{k}"
        jw = f"{where}: joint {jname!r} (body {bname!r})"
        jtype = attrs.get("type", "hinge")
        if jtype not in JOINT_TYPES:
            raise InputError(f"{jw}: unknown joint type {jtype!r}")
        info = dict(name=jname, type=jtype, named=el.get("name") is not None)
        if jtype in MOVABLE:
            pos = _floats(attrs.get("pos", "0 0 0"), 3, f"{jw}: pos")
            raw = attrs.get("axis", "0 0 1")
            axis = _floats(raw, 3, f"{jw}: axis")
            na = float(np.linalg.norm(axis))
            if not 1e-9 < na < 1e9:
                raise InputError(f"{jw}: axis {_excerpt(raw)} is zero or degenerate (norm {na:.3g})")
            if abs(na - 1.0) > 1e-12:
                warnings.warn(f"{jw}: axis {axis.tolist()} is not a unit vector; normalised", InputNote,
                              stacklevel=4)
            unit = compiler["angle_unit"] if jtype == "hinge" else 1.0
            ref = float(_floats(attrs.get("ref", "0"), 1, f"{jw}: ref")[0]) * unit
            limited = attrs.get("limited", "auto")
            if limited not in ("true", "false", "auto"):
                raise InputError(f"{jw}: limited={limited!r}: expected true, false or auto")
            rng = None
            if "range" in attrs:
                rng = _floats(attrs["range"], 2, f"{jw}: range") * unit
            if limited == "auto":
                limited = "true" if (compiler["autolimits"] and rng is not None) else "false"
            if limited == "true" and (rng is None or not rng[0] < rng[1]):
                raise InputError(f"{jw}: limited, but its range is missing or empty")
            info.update(pos=pos, axis=axis / na, ref=ref, range=rng if limited == "true" else None)
        return info

    def visit(el, parent, frame, cls):
        """Walk the children of a body (or frame, whose pose `frame` composes into its children)."""
        for child in el:
            if child.tag == "frame":
                fc = child.get("childclass") or cls
                visit(child, parent, frame @ _pose(child, compiler, f"{where}: <frame> in body "
                                                                     f"{bodies[parent].name!r}"), fc)
            elif child.tag == "body":
                name = child.get("name") or f"body#{len(bodies)}"  # MuJoCo's body id
                if name in names:
                    raise InputError(f"{where}: duplicate body name {name!r}")
                names.add(name)
                bw = f"{where}: body {name!r}"
                if child.get("childclass") and child.get("childclass") not in classes:
                    raise InputError(f"{bw}: childclass {child.get('childclass')!r} is not defined")
                bcls = child.get("childclass") or cls
                body = _Body(name, parent, frame @ _pose(child, compiler, bw), [])
                bodies.append(body)
                idx = len(bodies) - 1
                for k, jel in enumerate(j for j in child if j.tag in ("joint", "freejoint")):
                    body.joints.append(joint_info(jel, bcls, name, k))
                for f in child.iter("frame"):
                    if f.find("joint") is not None:
                        raise InputError(f"{bw}: a <joint> inside a <frame> is not supported")
                visit(child, idx, np.eye(4), bcls)
            elif child.tag in ("joint", "freejoint") and parent == 0:
                raise InputError(f"{where}: a joint directly in <worldbody> (MJCF puts joints in bodies)")

    visit(world, 0, np.eye(4), "main")
    return bodies


def _default_base(bodies) -> int:
    top = [i for i, b in enumerate(bodies) if b.parent == 0]
    if len(top) == 1:
        js = bodies[top[0]].joints
        if not js or any(j["type"] == "free" for j in js):
            return top[0]
    return 0


def _default_tip(base, bodies, children, where) -> int:
    """End of the unique longest hinge/slide chain below base, then a unique run of joint-less bodies."""
    best, ends = 0, []
    stack = [(base, 0)]
    while stack:
        b, count = stack.pop()
        for c in children.get(b, []):
            js = bodies[c].joints
            if any(j["type"] not in MOVABLE for j in js):
                continue  # a ball or free joint ends every chain through it
            n = count + len(js)
            if js and n > best:
                best, ends = n, [c]
            elif js and n == best:
                ends.append(c)
            stack.append((c, n))
    if best == 0:
        raise InputError(f"{where}: no hinge or slide joint below body {bodies[base].name!r}")
    if len(ends) > 1:
        raise InputError(f"{where}: several chains of {best} hinge/slide joints below {bodies[base].name!r}, "
                         f"ending at {', '.join(sorted(bodies[e].name for e in ends))}; pass --tip BODY")
    end = ends[0]
    while len(children.get(end, [])) == 1 and not bodies[children[end][0]].joints:
        end = children[end][0]
    return end


def _screw(eta: np.ndarray, x: float) -> np.ndarray:
    return lie.exp(eta * x)


def load_chain(path: str, base: str | None = None, tip: str | None = None) -> MJCFChain:
    """Read the serial chain base -> tip (body names; 'world' is the worldbody) of an MJCF file."""
    root, text = read_mjcf(path)
    compiler = _compiler(root, path)
    classes = _defaults(root, path)
    bodies = _bodies(root, compiler, classes, path)
    index = {b.name: i for i, b in enumerate(bodies)}
    children = {}
    for i, b in enumerate(bodies[1:], 1):
        children.setdefault(b.parent, []).append(i)
    if base is None:
        ib = _default_base(bodies)
    elif base in index:
        ib = index[base]
    else:
        raise InputError(f"{path}: --base {base!r} is not a body of this model")
    if tip is None:
        it = _default_tip(ib, bodies, children, path)
    elif tip in index:
        it = index[tip]
    else:
        raise InputError(f"{path}: --tip {tip!r} is not a body of this model")
    chain = []
    b = it
    while b != ib:
        if b <= 0:
            raise InputError(f"{path}: tip body {tip!r} is not below base body {bodies[ib].name!r}")
        chain.append(b)
        b = bodies[b].parent
    chain.reverse()
    H, eta, types, names, lower, upper, cont = [], [], [], [], [], [], []
    acc = np.eye(4)
    for b in chain:
        body = bodies[b]
        acc = acc @ body.pose
        for j in body.joints:
            if j["type"] not in MOVABLE:
                raise InputError(f"{path}: body {body.name!r} on the chain {bodies[ib].name} -> "
                                 f"{bodies[it].name} has a {j['type']} joint ({j['name']!r}); only hinge "
                                 "and slide joints convert")
            a, p = j["axis"], j["pos"]
            tw = np.concatenate([a, np.cross(p, a)]) if j["type"] == "hinge" else np.concatenate([np.zeros(3), a])
            # The XML pose is qpos = ref: the joint's frame at q = 0 is that pose moved by -ref.
            H.append(acc @ _screw(tw, -j["ref"]) if j["ref"] else acc)
            eta.append(tw)
            types.append(MOVABLE[j["type"]])
            names.append(j["name"])
            lower.append(None if j["range"] is None else float(j["range"][0]))
            upper.append(None if j["range"] is None else float(j["range"][1]))
            cont.append(j["range"] is None and j["type"] == "hinge")
            acc = np.eye(4)
    if not eta:
        raise InputError(f"{path}: no hinge or slide joint on the chain {bodies[ib].name} -> {bodies[it].name}")
    dup = {x for x in names if names.count(x) > 1}
    if dup:
        raise InputError(f"{path}: duplicate joint name {sorted(dup)[0]!r} on the chain")
    H.append(acc)
    local = LocalPOE(np.array(H), np.array(eta), tuple(types), tuple(names))
    robot = root.get("model") or ""
    model = from_local(local, robot=robot, base_link=bodies[ib].name, tip_link=bodies[it].name,
                       length_unit="m")
    L = length_scale(model)
    # Unlimited joints: a full turn for hinges, the model's length scale for slides (the samplers' ranges).
    lo = [(-math.pi if t == REVOLUTE else -L) if x is None else x for x, t in zip(lower, types)]
    up = [(math.pi if t == REVOLUTE else L) if x is None else x for x, t in zip(upper, types)]
    return MJCFChain(path, robot, bodies[ib].name, bodies[it].name, local, model, np.array(lo), np.array(up),
                     tuple(cont), text, tuple(x is not None for x in lower))


def load_mjcf(path: str, base: str | None = None, tip: str | None = None) -> POEModel:
    """Base-form POE model of the chain base -> tip of an MJCF file (metres, q = MuJoCo's qpos)."""
    return load_chain(path, base, tip).model
