"""SDFormat input: Drake's parser (the SDFormat library itself) reads the model; the chain base -> tip from its plant.

Drake (``pydrake``, the ``sdf`` extra) parses the file into a MultibodyPlant, so every frame rule means
what SDFormat says: poses ``relative_to`` any frame, ``<frame>`` elements attached to links or frames,
joint axes ``expressed_in`` any frame, nested models, ``<include>``, the default pose frames of
SDFormat 1.6 (converted by the library) and 1.7+, world files.  The plant has no SceneGraph, so
Drake skips visual and collision geometry: no mesh is ever opened, and a missing one never matters.

The chain is read from the plant at the zero configuration (q = Drake's joint positions; every other
joint at its default): each movable joint's frame on its parent and its axis in that frame, placed in
the base frame by Drake's ``CalcRelativeTransform`` (base-form twists, one relative transform each,
so no rounding accumulates along the chain), and the tip frame in the base frame.  Joint limits are
Drake's (an SDFormat joint without a limit is unbounded); names are the SDFormat names relative to
the model (``nested::link`` for a nested model's link).

Before Drake sees anything, the guard pass (:mod:`poe2dh.formats.sdf.guard`) reads the model and every
file it includes through the roots check, the size bounds, the entity and number guards; Drake
(:mod:`poe2dh.formats.sdf.plant`) is then handed copies of the checked files only, in a private temporary
folder, with every include renamed to its copy, so it opens no file of its own.

Default model: the only top-level model of the file (a world's, too), or --model NAME.  Default base:
the model's root link (the link its other links hang from, fixed to the world or free), or ``world``
when that link moves on a joint to the world.  Default tip: the end of the unique longest chain of
revolute, prismatic and screw joints below the base, followed through a unique run of fixed joints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from poe2dh.core import lie
from poe2dh.core.joints import HELICAL, PRISMATIC, REVOLUTE
from poe2dh.core.poe import LocalPOE, POEModel, length_scale
from poe2dh.errors import InputError
from poe2dh.formats.chain import Chain
from poe2dh.formats.sdf.guard import TABLE_COMMENT, gather, is_sdf
from poe2dh.formats.sdf.plant import drake_plant

__all__ = ['SDFChain', 'TABLE_COMMENT', 'WORLD', 'drake_plant', 'is_sdf', 'kept_table', 'load_chain', 'load_sdf']


WORLD = "world"

#: Drake's joint types a chain holds, as ours.
MOVABLE = {"revolute": REVOLUTE, "prismatic": PRISMATIC, "screw": HELICAL}
FIXED = "weld"


@dataclass(frozen=True, eq=False)
class SDFChain(Chain):
    """A serial chain read from an SDFormat file by Drake (q = Drake's joint positions), and what Drake was given.

    ``joints``: per chain joint, (model instance, Drake's joint name); ``frames``: (model instance, frame name)
    of the base and the tip, as Drake names them (the oracle finds them again in its own parse).
    """

    sdf_text: str  # the model text Drake parsed (include URIs renamed to keys of files)
    files: tuple = ()  # ((key, bytes), ...): the included files, as the guards read them
    names: tuple = ()  # ((key, the URI as the model wrote it), ...), for messages
    model_name: str = ""  # the top-level model the chain is in
    joints: tuple = ()
    frames: tuple = ()
    limited: tuple = ()  # per joint: True when Drake bounds it (else lower/upper are the samplers')
    joint_limits: tuple = ()  # ((joint, (lower, upper, effort, velocity)), ...): Drake's, None where unbounded
    table: tuple | None = None  # the numbers of the D-H table an sdf export carries (TABLE_COMMENT)
    kept: object = None  # that table (a DHModel with the joint limits) when it describes the chain read


# -- the chain -----------------------------------------------------------------------------------------------


def _relative(full: str, model: str) -> str:
    """A Drake scoped name relative to the top-level model: 'arm::hand::palm' -> 'hand::palm'."""
    return full[len(model) + 2:] if full.startswith(model + "::") else full


def _choose_model(plant, instances, model: str | None, where: str) -> str:
    """The top-level model the chain is read from: --model, else the file's only one."""
    tops = list(dict.fromkeys(plant.GetModelInstanceName(i).split("::")[0] for i in instances))
    if model is not None:
        if model not in tops:
            raise InputError(f"{where}: --model {model!r} is not a model of this file "
                             f"(its models: {', '.join(tops) or 'none'})")
        return model
    if not tops:
        raise InputError(f"{where}: no <model> in this file")
    if len(tops) > 1:
        shown = ", ".join(tops[:8]) + (f", ... ({len(tops)} in all)" if len(tops) > 8 else "")
        raise InputError(f"{where}: several models ({shown}); pass --model NAME")
    return tops[0]


def _frame(plant, model: str, name: str, where: str, option: str):
    """The Drake frame a --base/--tip name means: 'world', or a link or frame of the model ('nested::name' inside a
    nested model)."""
    if name == WORLD:
        return plant.world_frame()
    scope, _, local = name.rpartition("::")
    instance_name = f"{model}::{scope}" if scope else model
    if plant.HasModelInstanceNamed(instance_name):
        instance = plant.GetModelInstanceByName(instance_name)
        if plant.HasFrameNamed(local, instance):
            return plant.GetFrameByName(local, instance)
    raise InputError(f"{where}: {option} {name!r} is not a link or frame of model {model!r}")


def _in_model(plant, body, model: str) -> bool:
    name = plant.GetModelInstanceName(body.model_instance())
    return name == model or name.startswith(model + "::")


def _default_base(plant, inboard, model: str, where: str):
    """The model's root link (fixed to the world or free), or the world when that link moves on a joint to the
    world, or when several root links are all held by joints to the world (a world-fixed gripper's fingers)."""
    roots = [j for _, j in sorted(inboard.items())
             if _in_model(plant, j.child_body(), model) and not _in_model(plant, j.parent_body(), model)]
    if not roots:
        raise InputError(f"{where}: model {model!r} has no link")
    # SDFormat has no floating joint: one is Drake's, for a link free in the world
    if len(roots) > 1 and any("floating" in j.type_name() for j in roots):
        shown = ", ".join(sorted(_relative(j.child_body().scoped_name().get_full(), model) for j in roots)[:8])
        raise InputError(f"{where}: model {model!r} has several root links ({shown}); pass --base LINK")
    joint = roots[0]
    if len(roots) > 1 or joint.type_name() in MOVABLE:
        return plant.world_frame()
    return joint.child_body().body_frame()


def _default_tip(plant, base_body, children, model: str, where: str, mimics=frozenset()):
    """End of the unique longest chain of movable joints below the base body, then a unique run of fixed joints;
    chains stop before a mimic joint (it has no variable of its own)."""
    best, ends = 0, []
    stack = [(base_body, 0)]
    while stack:
        body, count = stack.pop()
        for joint in children.get(int(body.index()), []):
            child, kind = joint.child_body(), joint.type_name()
            if (kind not in MOVABLE and kind != FIXED) or not _in_model(plant, child, model) or joint.name() in mimics:
                continue
            n = count + (kind in MOVABLE)
            if kind in MOVABLE and n > best:
                best, ends = n, [child]
            elif kind in MOVABLE and n == best:
                ends.append(child)
            stack.append((child, n))
    name = _relative(base_body.scoped_name().get_full(), model) if int(base_body.index()) else WORLD
    if best == 0:
        raise InputError(f"{where}: no revolute, prismatic or screw joint below {name!r} (pass --base LINK to start "
                         "elsewhere)")
    if len(ends) > 1:
        shown = ", ".join(sorted(_relative(e.scoped_name().get_full(), model) for e in ends))
        raise InputError(f"{where}: several chains of {best} movable joints below {name!r}, ending at {shown}; "
                         "pass --tip LINK")
    end = ends[0]
    while len(children.get(int(end.index()), [])) == 1 and children[int(end.index())][0].type_name() == FIXED:
        end = children[int(end.index())][0].child_body()
    return end.body_frame()


def _frame_name(plant, frame, model: str) -> str:
    if frame.body().index() == plant.world_body().index() and frame.name() == WORLD:
        return WORLD
    return _relative(frame.scoped_name().get_full(), model)


def load_chain(path: str, base: str | None = None, tip: str | None = None, *, model: str | None = None,
               packages: dict | None = None, roots=(), text: str | None = None) -> SDFChain:
    """Read the serial chain base -> tip (links or frames; 'world' is the world frame) of an SDFormat file, by Drake.

    ``model``: the top-level model (default: the file's only one); ``text``: the file's content when already
    read (path is then its label); ``roots``: folders besides the model's own that includes may come from;
    ``packages``: {name: folder} for model:// and package:// URIs.
    """
    from poe2dh.textio.files import read_text

    if text is None:
        text = read_text(path)
    main, files, names, table, mimics = gather(path, text, roots, packages)
    plant, instances = drake_plant(path, main, files, names)
    robot = _choose_model(plant, instances, model, path)
    inboard, children = {}, {}  # by body index: the joint a body hangs from, the joints hanging from it
    for j in plant.GetJointIndices():
        joint = plant.get_joint(j)
        inboard[int(joint.child_body().index())] = joint
        children.setdefault(int(joint.parent_body().index()), []).append(joint)
    fb = _frame(plant, robot, base, path, "--base") if base is not None else _default_base(plant, inboard, robot, path)
    if tip is not None:
        ft = _frame(plant, robot, tip, path, "--tip")
    else:
        ft = _default_tip(plant, fb.body(), children, robot, path, mimics)
    base_name, tip_name = _frame_name(plant, fb, robot), _frame_name(plant, ft, robot)
    chain = []
    body = int(ft.body().index())
    while body != int(fb.body().index()):
        if body not in inboard:
            raise InputError(f"{path}: tip {tip_name!r} is not below base {base_name!r}")
        chain.append(inboard[body])
        body = int(inboard[body].parent_body().index())
    chain.reverse()
    movable = []
    for joint in chain:
        kind = joint.type_name()
        if kind in MOVABLE and joint.name() in mimics:
            raise InputError(f"{path}: joint {joint.name()!r} on the chain {base_name} -> {tip_name} mimics another; "
                             "poe2dh gives every joint its own variable and does not support mimic joints: pass --tip "
                             f"{_frame_name(plant, joint.parent_body().body_frame(), robot)} to end the chain before "
                             "it")
        if kind in MOVABLE:
            movable.append(joint)
        elif kind != FIXED:
            parent = _frame_name(plant, joint.parent_body().body_frame(), robot)
            child = _frame_name(plant, joint.child_body().body_frame(), robot)
            free = " (Drake's joint of a link free in the world)" if "floating" in kind else ""
            before = "" if parent == WORLD else f", or --tip {parent} to end it before"
            raise InputError(f"{path}: joint {joint.name()!r} on the chain {base_name} -> {tip_name} is {kind}{free}; "
                             "only revolute, continuous, prismatic, screw and fixed joints convert: pass --base "
                             f"{child} to start the chain after it{before}")
    if not movable:
        raise InputError(f"{path}: no revolute, prismatic or screw joint on the chain {base_name} -> {tip_name}")
    context = plant.CreateDefaultContext()
    q = plant.GetPositions(context)
    for joint in movable:
        q[joint.position_start()] = 0.0
    plant.SetPositions(context, q)
    twists, frames_at_zero = [], []
    for joint in movable:
        X = plant.CalcRelativeTransform(context, fb, joint.frame_on_parent()).GetAsMatrix4()
        twists.append(lie.adjoint_apply(X, _joint_twist(plant, joint, path)))
        frames_at_zero.append(X)
    M = plant.CalcRelativeTransform(context, fb, ft).GetAsMatrix4()
    jnames = _joint_names(plant, movable, robot)
    types = tuple(MOVABLE[j.type_name()] for j in movable)
    for T, what in [*zip(frames_at_zero, (f"joint {n!r}" for n in jnames)), (M, f"tip {tip_name!r}")]:
        if not np.all(np.isfinite(T)):
            raise InputError(f"{path}: {what}: its pose at q = 0 is not finite")
    if not np.all(np.isfinite(twists)):
        raise InputError(f"{path}: a joint's axis or screw pitch is not finite")
    poe = POEModel(np.array(twists), M, types, jnames, robot=robot, base_link=base_name, tip_link=tip_name,
                   length_unit="m")
    local = _local_form(poe, frames_at_zero)
    lower, upper, limited, limits = _limits(plant, movable, poe)
    chain = SDFChain(path, robot, base_name, tip_name, local, poe, lower, upper,
                     tuple(not on and t == REVOLUTE for on, t in zip(limited, types)), main, tuple(files.items()),
                     tuple(names.items()), robot,
                     tuple((plant.GetModelInstanceName(j.model_instance()), j.name()) for j in movable),
                     tuple((plant.GetModelInstanceName(f.model_instance()), f.name()) for f in (fb, ft)),
                     limited, limits, table)
    return replace(chain, kept=kept_table(chain))


def _joint_twist(plant, joint, where: str) -> np.ndarray:
    """The joint's unit twist in its frame on the parent (w, v): Drake's axis, and its screw pitch per radian."""
    kind = joint.type_name()
    if kind == "revolute":
        return np.concatenate([np.asarray(joint.revolute_axis(), dtype=float), np.zeros(3)])
    if kind == "prismatic":
        return np.concatenate([np.zeros(3), np.asarray(joint.translation_axis(), dtype=float)])
    # A screw joint's axis is not exposed to Python: it is the rotation axis of Drake's own joint transform at
    # q = 1 rad (X_FM = exp of the screw twist), and the translation per radian Drake's pitch / 2 pi.
    moved = plant.CreateDefaultContext()
    q = plant.GetPositions(moved)
    q[joint.position_start()] = 1.0
    plant.SetPositions(moved, q)
    X = plant.CalcRelativeTransform(moved, joint.frame_on_parent(), joint.frame_on_child()).GetAsMatrix4()
    axis = lie.log3(X[:3, :3])
    norm = float(np.linalg.norm(axis))
    if not 0.5 < norm < 1.5:
        raise InputError(f"{where}: screw joint {joint.name()!r}: Drake's joint does not turn by 1 rad at q = 1")
    axis = axis / norm
    return np.concatenate([axis, float(joint.screw_pitch()) / (2 * math.pi) * axis])


def _joint_names(plant, joints, model: str) -> tuple:
    """Drake's joint names; relative to the model ('nested::joint') only where two on the chain share one."""
    local = [j.name() for j in joints]
    scoped = [_relative(f"{plant.GetModelInstanceName(j.model_instance())}::{j.name()}", model) for j in joints]
    names = tuple(s if local.count(n) > 1 else n for n, s in zip(local, scoped))
    dup = {x for x in names if names.count(x) > 1}
    if dup:
        raise InputError(f"duplicate joint name {sorted(dup)[0]!r} on the chain")
    return names


def _local_form(poe: POEModel, frames):
    """The local form in the joints' own frames on their parents (Drake's), H_i between consecutive ones."""
    H, prev = [], np.eye(4)
    eta = []
    for X, xi in zip(frames, poe.twists):
        H.append(lie.inv(prev) @ X)
        eta.append(lie.adjoint_apply(lie.inv(X), xi))
        prev = X
    H.append(lie.inv(prev) @ poe.M)
    return LocalPOE(np.array(H), np.array(eta), poe.types, poe.names)


def _limits(plant, joints, model: POEModel):
    """(lower, upper, limited, ((joint, (lower, upper, effort, velocity)), ...)): Drake's position limits (unbounded
    sides at the samplers' ranges, a full turn or the length scale), and by name the limits the writers keep: both
    positions where both are bounded, the effort (its actuator's) and velocity where positive, else None."""
    L = length_scale(model)
    effort = {}
    for a in plant.GetJointActuatorIndices():
        act = plant.get_joint_actuator(a)
        effort[int(act.joint().index())] = float(act.effort_limit())
    lower, upper, limited, kept = [], [], [], []
    for joint, t, name in zip(joints, model.types, model.names):
        lo, up = float(joint.position_lower_limits()[0]), float(joint.position_upper_limits()[0])
        default = L if t == PRISMATIC else math.pi
        lower.append(lo if math.isfinite(lo) else -default)
        upper.append(up if math.isfinite(up) else default)
        on = math.isfinite(lo) and math.isfinite(up)
        limited.append(on)
        e, v = effort.get(int(joint.index()), math.inf), float(joint.velocity_upper_limits()[0])
        e, v = (x if math.isfinite(x) and x > 0 else None for x in (e, v))
        if on or e is not None or v is not None:
            kept.append((name, (lo if on else None, up if on else None, e, v)))
    return np.array(lower), np.array(upper), tuple(limited), tuple(kept)


def kept_table(chain: SDFChain):
    """The D-H table a poe2dh-written SDF carries (with the chain's joint limits), when it still describes the
    chain Drake read; else None."""
    from poe2dh.formats.chain import chain_limits
    from poe2dh.formats.table import with_limits
    from poe2dh.formats.mjcf.writer import kept_table as kept

    table = kept(chain, stored_in=f"<!-- {TABLE_COMMENT} -->")
    return None if table is None else with_limits(table, chain_limits(chain))


def load_sdf(path: str, base: str | None = None, tip: str | None = None, model: str | None = None) -> POEModel:
    """Base-form POE model of the chain base -> tip of an SDFormat file (metres, q = Drake's joint positions)."""
    return load_chain(path, base, tip, model=model).model
