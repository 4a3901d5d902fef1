"""MuJoCo MJCF -> local POE -> base POE: MuJoCo's own parser and compiler read the file; the chain base -> tip.

MuJoCo (``mujoco.MjSpec``, the ``mjcf`` extra) parses and compiles the model, so includes, defaults,
classes, frames, ``<attach>``, ``<replicate>``, several worldbodies and the compiler's options (angle
unit, Euler sequence, autolimits) mean what MuJoCo says.  Meshes, height fields, textures and skins
are left out of the compile (mesh and height-field geoms become small spheres, masses are bounded
below, static bodies are never fused): kinematics does not depend on them.  The chain is read from
the compiled model at qpos0: each body's pos/quat in its parent, each joint's pos and axis in its
body, and joint variable q = qpos, so the model at q = 0 is the compiled pose moved by -qpos0 (the
joint's ``ref``) on each joint; several joints in one body act in order, each about its own axis in
the body frame as moved by the joints before it.  A joint's limits are its range when MuJoCo says it
is limited (radians for hinges, whatever ``<compiler angle>``).

Before MuJoCo sees anything, a guard pass reads the model and every file MuJoCo would open while
parsing (includes, and the models ``<attach>`` uses), each through the roots check (the model's
folder and the --root folders, after symlinks), the size bound and the entity guard; MuJoCo is then
handed those texts, never a path.  The model's size after includes, attach and replicate is bounded
before MuJoCo expands it.

Default base: the worldbody's only child body when it has no joint (a fixed robot base) or a free
joint (a floating base); otherwise ``world`` (the worldbody), and when the default chain then goes
through a free joint (a mobile robot among other bodies), the body of that joint, with a note.
Default tip: the end of the unique longest chain of hinge/slide joints below the base (chains stop
at ball joints), followed through a unique run of joint-less child bodies.
"""

from __future__ import annotations

import math
import os
import re
import warnings
from dataclasses import dataclass

import numpy as np

from poe2dh.core import lie
from poe2dh.core.joints import PRISMATIC, REVOLUTE
from poe2dh.core.poe import LocalPOE, POEModel, from_local, length_scale
from poe2dh.errors import InputError, InputNote
from poe2dh.formats.chain import Chain
from poe2dh.textio.files import refuse_entities

__all__ = ['MJCFChain', 'compile_model', 'load_chain', 'load_mjcf', 'is_mjcf', 'mujoco_model']


WORLD = "world"


#: Nested include depth and total number of files (includes and attached models) a model may pull in.
MAX_INCLUDE_DEPTH = 16


MAX_INCLUDES = 256


#: Elements the model may have once includes, attach and replicate are expanded (a robot has hundreds;
#: MuJoCo compiles 20 000 in about a second and runs out of memory near 150 000 bodies).
MAX_ELEMENTS = 20_000


#: Elements <replicate> may make: MuJoCo's replication time grows with the square of the count
#: (measured: 2000 copies 0.75 s, 10 000 copies 25 s).
MAX_REPLICATED = 2_000


HINGE, SLIDE, BALL, FREE = "hinge", "slide", "ball", "free"


MOVABLE = {HINGE: REVOLUTE, SLIDE: PRISMATIC}


@dataclass(frozen=True, eq=False)
class MJCFChain(Chain):
    """A serial chain read from an MJCF file (q = qpos), and what MuJoCo was given to read it."""

    mjcf_text: str  # the model text MuJoCo parsed (file references renamed to keys of files)
    limited: tuple = ()  # per joint: True when MuJoCo limits it (else lower/upper are the samplers')
    files: tuple = ()  # ((key, bytes), ...): the included and attached files, as the guards read them
    table: tuple | None = None  # <custom><numeric name="poe2dh_dh_table"> data, as MuJoCo read it


def is_mjcf(text: str) -> bool:
    """True when the XML's root element is <mujoco> (content sniffing for .xml files)."""
    head = text.lstrip()
    while head.startswith("<?") or head.startswith("<!--"):
        end = head.find("?>") + 2 if head.startswith("<?") else head.find("-->") + 3
        if end < 3:
            return False
        head = head[end:].lstrip()
    return head.startswith("<mujoco") and (len(head) == 7 or not (head[7].isalnum() or head[7] in "_-:."))


def _excerpt(s: str, limit: int = 120) -> str:
    return repr(s if len(s) <= limit else s[:limit] + "...")


def _parse(text: str, where: str):
    from lxml import etree

    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False)
    try:
        return etree.fromstring(text.encode("utf-8"), parser)
    except etree.XMLSyntaxError as e:
        raise InputError(f"{where}: not well-formed XML: {_excerpt(str(e))}") from None


# -- the guard pass: every file MuJoCo would open while parsing, read by us ---------------------------------


def _gather(path: str, text: str, roots=()) -> tuple[str, dict, dict, str]:
    """(model text for MuJoCo, {key: bytes}, {key: the file as the model names it}, model name).

    Includes resolve against the top-level model's folder (nested ones too), an attached model's file
    against its including model's folder and its own includes against its own folder, as MuJoCo
    resolves them.  Each file MuJoCo would open is read here through the guards and renamed in the
    text to a key MuJoCo finds among the files it is given, so MuJoCo opens no file of its own.
    """
    from lxml import etree

    from poe2dh.textio.files import MAX_BYTES
    from poe2dh.textio.roots import folder_of, read_included, roots_of

    allowed = roots_of(path, roots)
    files, names, trees, keys = {}, {}, {}, {}
    budget = {"bytes": len(text)}

    def visit(text, where, folder, stack):
        root = _parse(text, where)
        changed = False
        for el in root.iter():
            _finite(el, where)
            if el.tag == "flexcomp" and el.get("file") is not None:
                raise InputError(f"{where}: <flexcomp file={el.get('file')!r}>: a deformable read from a mesh file "
                                 "is not read (it is no part of a serial chain); remove it to convert the model")
            what = "include" if el.tag == "include" else "model" if (
                el.tag == "model" and el.getparent() is not None and el.getparent().tag == "asset") else None
            if what is None:
                continue
            name = el.get("file")
            if not name:
                raise InputError(f"{where}: <{what}> without a file attribute")
            full = os.path.normpath(os.path.join(folder, name))
            real = os.path.realpath(full)
            if real in stack:
                raise InputError(f"{where}: <{what} file={name!r}> includes itself (loop)")
            if len(stack) > MAX_INCLUDE_DEPTH:
                raise InputError(f"{where}: includes nested deeper than {MAX_INCLUDE_DEPTH}")
            # An include's own includes resolve against the top-level folder; a model's against its own.
            sub_folder = folder if what == "include" else os.path.dirname(real)
            key = keys.get((real, sub_folder))
            if key is None:
                if len(keys) >= MAX_INCLUDES:
                    raise InputError(f"{path}: more than {MAX_INCLUDES} included files")
                sub = read_included(full, allowed, where, f"<{what} file={name!r}>")
                budget["bytes"] += len(sub)
                if budget["bytes"] > MAX_BYTES:
                    raise InputError(f"{path}: the model and its includes are over the {MAX_BYTES} byte limit")
                refuse_entities(sub, full)
                key = keys[(real, sub_folder)] = f"poe2dh{len(keys)}_{os.path.basename(real)}"
                sub_text, trees[key] = visit(sub, full, sub_folder, stack + [real])
                files[key], names[key] = sub_text.encode("utf-8"), name
            el.set("file", key)
            changed = True
        return (etree.tostring(root, encoding="unicode") if changed else text), root

    try:
        text, root = visit(text, path, folder_of(path), [os.path.realpath(path)])
    except InputError as e:  # an included file's error names the model it was included into, too
        if str(e).startswith(path):
            raise
        raise InputError(f"{path}: {e}") from None
    if root.tag != "mujoco":
        raise InputError(f"{path}: root element is <{root.tag}>, expected <mujoco>")
    _bound_size(path, root, trees)
    return text, files, names, root.get("model") or ""


#: Attributes that place bodies, frames and joints: a NaN or inf in one is refused before MuJoCo (which takes
#: 'nan', and then fails on something else, or compiles a model no pose of which is a number).
_KINEMATIC = ("pos", "quat", "axisangle", "euler", "xyaxes", "zaxis", "axis", "range", "ref", "offset")

_NONFINITE = re.compile(r"(?<![\w.])[+-]?(nan|inf)", re.I)


def _finite(el, where: str) -> None:
    for key in _KINEMATIC:
        v = el.get(key)
        if v is not None and _NONFINITE.search(v):
            named = f" {el.get('name')!r}" if el.get("name") else ""
            raise InputError(f"{where}: <{el.tag}>{named}: NaN or inf in {key}: {_excerpt(v, 60)}")


def _count(text: str | None) -> int:
    """A count attribute for the size bound: its integer, the product of several; 1 where MuJoCo will object."""
    n = 1
    for tok in (text or "1").split():
        if tok.isascii() and tok.lstrip("+").isdigit():
            n *= min(int(tok), 10**12)
    return n


def _bound_size(path: str, root, trees: dict) -> None:
    """Refuse a model that would expand (includes, attach, replicate, composite counts) beyond the bounds."""
    models = {}
    for tree in (root, *trees.values()):
        for el in tree.iter("model"):
            if el.get("file") in trees:
                models[el.get("name") or os.path.splitext(os.path.basename(el.get("file")))[0]] = el.get("file")
    memo = {}

    def size(el) -> tuple[int, int]:
        """(elements el expands to, elements made by <replicate> in it)."""
        if not isinstance(el.tag, str):
            return 0, 0
        kids = [size(c) for c in el]
        inner, rep = sum(k[0] for k in kids), sum(k[1] for k in kids)
        if el.tag == "include":
            return tree(el.get("file"))
        if el.tag == "attach":
            s, r = tree(models.get(el.get("model")))
            return 1 + s, r
        if el.tag == "replicate":
            n = _count(el.get("count"))
            return n * inner, n * (inner + rep)
        if el.tag in ("composite", "flexcomp"):
            return 1 + _count(el.get("count")) * (1 + inner), rep
        return 1 + inner, rep

    def tree(key) -> tuple[int, int]:
        if key not in trees:
            return 0, 0
        if key not in memo:
            memo[key] = (0, 0)  # a model attached inside itself: MuJoCo refuses it; count it once
            memo[key] = size(trees[key])
        return memo[key]

    total, replicated = size(root)
    if replicated > MAX_REPLICATED:
        raise InputError(f"{path}: <replicate> would make {replicated} elements (at most {MAX_REPLICATED}: MuJoCo's "
                         "replication time grows with the square of the count)")
    if total > MAX_ELEMENTS:
        raise InputError(f"{path}: the model expands to {total} elements with its includes, attached models and "
                         f"replicas (at most {MAX_ELEMENTS})")


# -- MuJoCo's parse and compile ----------------------------------------------------------------------------


def _mujoco(where: str):
    try:
        import mujoco
    except ImportError:
        from poe2dh.errors import missing_dependency

        raise missing_dependency("mujoco", f"{where}: MJCF input") from None
    return mujoco


def _mj_message(e: Exception, names: dict) -> str:
    """MuJoCo's (multi-line) error as one line, our file keys shown as the model names them."""
    msg = "; ".join(line.strip() for line in str(e).splitlines() if line.strip()) or type(e).__name__
    for key, name in names.items():
        msg = msg.replace(key, name)
    return msg.replace("XML Error: ", "").replace("Error: ", "")


def _kinematics_only(mujoco, spec) -> None:
    """Leave what kinematics never reads out of the compile: mesh, height-field, texture and skin files (their
    geoms made small spheres), masses below MuJoCo's minimum; static bodies stay bodies of their own."""
    c = spec.compiler
    c.boundmass, c.boundinertia = max(c.boundmass, 1e-6), max(c.boundinertia, 1e-9)
    c.fusestatic = False  # a fused body would vanish from the tree (and --tip could not name it)
    c.alignfree = False  # the frame of a free body would follow its inertia, which the spheres changed
    shaped = (mujoco.mjtGeom.mjGEOM_MESH, mujoco.mjtGeom.mjGEOM_HFIELD, mujoco.mjtGeom.mjGEOM_SDF)
    for g in spec.geoms:
        if g.type in shaped or g.meshname or g.hfieldname:
            g.type, g.meshname, g.hfieldname = mujoco.mjtGeom.mjGEOM_SPHERE, "", ""
            g.size = [0.01, 0.0, 0.0]
    for mat in spec.materials:
        mat.textures = [""] * len(mat.textures)
    for group in (spec.meshes, spec.hfields, spec.textures, spec.skins):
        for el in list(group):
            # MuJoCo 3.3 deletes an element by its own method, later versions through the spec
            spec.delete(el) if hasattr(spec, "delete") else el.delete()


def compile_model(where: str, text: str, files: dict, names: dict | None = None):
    """MuJoCo's MjModel of the model text, its includes and attached models given as files (no file opened).

    MuJoCo's warnings become notes; its errors an InputError naming where.
    """
    mujoco = _mujoco(where)
    notes, previous = [], mujoco.get_mju_user_warning()
    # MuJoCo's default warning handler appends to MUJOCO_LOG.TXT in the working directory: take its
    # warnings (e.g. deprecated attributes) as our one-line notes instead, and leave no file behind.
    mujoco.set_mju_user_warning(notes.append)
    try:
        try:
            spec = mujoco.MjSpec.from_string(text, include=files)
        except Exception as e:  # MuJoCo raises ValueError, sometimes other types
            raise InputError(f"{where}: MuJoCo cannot read this model: {_mj_message(e, names or {})}") from None
        _kinematics_only(mujoco, spec)
        try:
            return spec.compile()
        except Exception as e:
            raise InputError(f"{where}: MuJoCo cannot compile this model: {_mj_message(e, names or {})}") from None
    finally:
        mujoco.set_mju_user_warning(previous)
        for note in dict.fromkeys(notes):
            warnings.warn(f"{where}: MuJoCo: {' '.join(note.split())}", InputNote, stacklevel=3)


def mujoco_model(source, roots=()):
    """MuJoCo's compiled model of an MJCF chain (what its reader was given) or file path (read through the guards);
    a compiled MjModel is returned as it is."""
    if isinstance(source, MJCFChain):
        return compile_model(source.path, source.mjcf_text, dict(source.files))
    if not isinstance(source, (str, os.PathLike)):
        return source
    from poe2dh.textio.files import read_text

    text = read_text(source)
    refuse_entities(text, source)
    main, files, names, _ = _gather(source, text, roots)
    return compile_model(source, main, files, names)


# -- the chain ---------------------------------------------------------------------------------------------


@dataclass
class _Body:
    name: str
    parent: int
    pose: np.ndarray  # in the parent body's frame, at qpos0
    joints: list  # dicts, in MuJoCo's order


def _bodies(m, mujoco, where: str) -> list:
    """The compiled body tree: names (unnamed bodies 'body#ID'), parents, poses, joints (unnamed: 'BODY:jointK')."""
    kind = {int(mujoco.mjtJoint.mjJNT_HINGE): HINGE, int(mujoco.mjtJoint.mjJNT_SLIDE): SLIDE,
            int(mujoco.mjtJoint.mjJNT_BALL): BALL, int(mujoco.mjtJoint.mjJNT_FREE): FREE}
    bodies = []
    for b in range(m.nbody):
        name = WORLD if b == 0 else (mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) or f"body#{b}")
        T = np.eye(4)
        R = np.empty(9)
        mujoco.mju_quat2Mat(R, m.body_quat[b])
        T[:3, :3], T[:3, 3] = R.reshape(3, 3), m.body_pos[b]
        if not np.all(np.isfinite(T)):
            raise InputError(f"{where}: body {name!r}: NaN or inf in its pos or orientation")
        joints = []
        for k, j in enumerate(range(m.body_jntadr[b], m.body_jntadr[b] + m.body_jntnum[b])):
            jname = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) or f"{name}:joint{k}"
            info = dict(name=jname, type=kind[int(m.jnt_type[j])])
            if info["type"] in MOVABLE:
                pos, axis, ref = m.jnt_pos[j].copy(), m.jnt_axis[j].copy(), float(m.qpos0[m.jnt_qposadr[j]])
                rng = m.jnt_range[j].copy() if m.jnt_limited[j] else None
                if not all(np.all(np.isfinite(v)) for v in (pos, axis, ref, 0.0 if rng is None else rng)):
                    raise InputError(f"{where}: joint {jname!r} (body {name!r}): NaN or inf in its pos, axis, ref "
                                     "or range")
                info.update(pos=pos, axis=axis, ref=ref, range=rng)
            joints.append(info)
        bodies.append(_Body(name, int(m.body_parentid[b]) if b else -1, T, joints))
    return bodies


def _default_base(bodies) -> int:
    top = [i for i, b in enumerate(bodies) if b.parent == 0]
    if len(top) == 1:
        js = bodies[top[0]].joints
        if not js or any(j["type"] == FREE for j in js):
            return top[0]
    return 0


def _default_tip(base, bodies, children, where) -> int:
    """End of the unique longest hinge/slide chain below base, then a unique run of joint-less bodies.

    A ball joint ends every chain through it; a free joint (a floating top-level body) is passed through
    uncounted, the chain then starting at its body (see load_chain).
    """
    best, ends = 0, []
    stack = [(base, 0)]
    while stack:
        b, count = stack.pop()
        for c in children.get(b, []):
            js = [j for j in bodies[c].joints if j["type"] != FREE]
            if any(j["type"] not in MOVABLE for j in js):
                continue
            n = count if len(js) < len(bodies[c].joints) else count + len(js)
            if js and n > best:
                best, ends = n, [c]
            elif js and n == best:
                ends.append(c)
            stack.append((c, n))
    if best == 0:
        raise InputError(f"{where}: no hinge or slide joint below body {bodies[base].name!r} (pass --base BODY "
                         "to start elsewhere)")
    if len(ends) > 1:
        raise InputError(f"{where}: several chains of {best} hinge/slide joints below {bodies[base].name!r}, "
                         f"ending at {', '.join(sorted(bodies[e].name for e in ends))}; pass --tip BODY")
    end = ends[0]
    while len(children.get(end, [])) == 1 and not bodies[children[end][0]].joints:
        end = children[end][0]
    return end


def load_chain(path: str, base: str | None = None, tip: str | None = None, *, roots=(),
               text: str | None = None) -> MJCFChain:
    """Read the serial chain base -> tip (body names; 'world' is the worldbody) of an MJCF file, by MuJoCo.

    ``text``: the file's content when already read (path is then its label); ``roots``: folders besides
    the model's own that includes and attached models may come from.
    """
    from poe2dh.textio.files import read_text
    from poe2dh.formats.mjcf.writer import TABLE_NUMERIC

    if text is None:
        text = read_text(path)
    refuse_entities(text, path)
    main, files, names, robot = _gather(path, text, roots)
    m = compile_model(path, main, files, names)
    mujoco = _mujoco(path)
    bodies = _bodies(m, mujoco, path)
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
            raise InputError(f"{path}: tip body {bodies[it].name!r} is not below base body {bodies[ib].name!r}")
        chain.append(b)
        b = bodies[b].parent
    chain.reverse()
    free = [k for k, b in enumerate(chain) if any(j["type"] == FREE for j in bodies[b].joints)]
    if free and base is None and len(bodies[chain[free[-1]]].joints) == 1:
        ib, chain = chain[free[-1]], chain[free[-1] + 1:]
        warnings.warn(f"{path}: body {bodies[ib].name!r} moves on a free joint (a floating base): the chain starts "
                      "at it; pass --base BODY to start elsewhere", InputNote, stacklevel=2)
    H, eta, types, jnames, lower, upper, cont = [], [], [], [], [], [], []
    acc = np.eye(4)
    for b in chain:
        body = bodies[b]
        acc = acc @ body.pose
        for j in body.joints:
            if j["type"] not in MOVABLE:
                raise InputError(f"{path}: body {body.name!r} on the chain {bodies[ib].name} -> "
                                 f"{bodies[it].name} has a {j['type']} joint ({j['name']!r}); only hinge and slide "
                                 f"joints convert: pass --base {body.name} to start the chain at it, or --tip to end "
                                 "it before")
            a, p = j["axis"], j["pos"]
            tw = np.concatenate([a, np.cross(p, a)]) if j["type"] == HINGE else np.concatenate([np.zeros(3), a])
            # The compiled pose is qpos = qpos0 (the joint's ref): the joint's frame at q = 0 is it moved by -ref.
            H.append(acc @ lie.exp(tw * -j["ref"]) if j["ref"] else acc)
            eta.append(tw)
            types.append(MOVABLE[j["type"]])
            jnames.append(j["name"])
            lower.append(None if j["range"] is None else float(j["range"][0]))
            upper.append(None if j["range"] is None else float(j["range"][1]))
            cont.append(j["range"] is None and j["type"] == HINGE)
            acc = np.eye(4)
    if not eta:
        raise InputError(f"{path}: no hinge or slide joint on the chain {bodies[ib].name} -> {bodies[it].name}")
    dup = {x for x in jnames if jnames.count(x) > 1}
    if dup:
        raise InputError(f"{path}: duplicate joint name {sorted(dup)[0]!r} on the chain")
    H.append(acc)
    local = LocalPOE(np.array(H), np.array(eta), tuple(types), tuple(jnames))
    model = from_local(local, robot=robot, base_link=bodies[ib].name, tip_link=bodies[it].name, length_unit="m")
    L = length_scale(model)
    # Unlimited joints: a full turn for hinges, the model's length scale for slides (the samplers' ranges).
    lo = [(-math.pi if t == REVOLUTE else -L) if x is None else x for x, t in zip(lower, types)]
    up = [(math.pi if t == REVOLUTE else L) if x is None else x for x, t in zip(upper, types)]
    nid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_NUMERIC, TABLE_NUMERIC)
    table = None if nid < 0 else tuple(float(x) for x in m.numeric_data[m.numeric_adr[nid]:
                                                                       m.numeric_adr[nid] + m.numeric_size[nid]])
    return MJCFChain(path, robot, bodies[ib].name, bodies[it].name, local, model, np.array(lo), np.array(up),
                     tuple(cont), main, tuple(x is not None for x in lower), tuple(files.items()), table)


def load_mjcf(path: str, base: str | None = None, tip: str | None = None) -> POEModel:
    """Base-form POE model of the chain base -> tip of an MJCF file (metres, q = MuJoCo's qpos)."""
    return load_chain(path, base, tip).model
