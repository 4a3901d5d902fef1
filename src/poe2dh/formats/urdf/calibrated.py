"""The user's URDF with its chain's joint origins moved to a calibrated POE model (``calibrate --urdf-output``).

Only the ``<origin>`` elements of the chain's joints change (and the last
movable joint's ``<axis>`` when the tip is its child); every link, visual,
collision, inertia, limit, off-chain joint and comment keeps its text.

Construction, all frames in the base link's frame at q = 0:

* joint k's new child frame is its nominal frame moved by the smallest
  rigid motion that carries the nominal axis onto the calibrated one: the
  rotation taking the nominal axis direction to the calibrated one (about
  their common perpendicular), and the translation to the point of the
  calibrated axis nearest the nominal frame origin.  The ``<axis>`` text,
  in the child frame, then stays as it was.  A prismatic axis has no
  position: its frame origin stays;
* a movable joint's origin is its new child frame relative to the frame
  before it, so the correction of the base (which the calibration fits too)
  lands in the first movable joint's origin, and fixed joints between
  movable ones keep their origins;
* the tool correction goes into the last fixed joint of the chain (the
  flange or tool joint): its origin becomes whatever makes the tip link's
  frame the calibrated tool pose.  If the tip is the child of the last
  movable joint, that joint's frame is the tip: its origin and axis are
  rewritten, which is possible only when the calibrated tool origin lies on
  the calibrated axis (otherwise an InputError asks for a fixed tool joint).

FK of the result is then exp(xi_1 q_1) ... exp(xi_n q_n) M, the calibrated model.
"""

from __future__ import annotations

import math
import re

import numpy as np

from poe2dh.core import lie
from poe2dh.core.joints import HELICAL, PRISMATIC
from poe2dh.core.poe import POEModel, length_scale, normalised
from poe2dh.errors import InputError

__all__ = ['check_urdf_output', 'calibrated_urdf', 'chain_origins']


#: The tip frame's origin may miss the last axis by this much (relative to the length scale) when
#: the tip is the last movable joint's child: URDF then has nowhere to put a tool offset.
ON_AXIS = 1e-12


def check_urdf_output(src, fix_scale: bool, helical: bool) -> None:
    """InputError unless a calibrated URDF can be written for this source with these options."""
    if not hasattr(getattr(src, "chain", None), "urdf_text"):
        raise InputError(f"--urdf-output needs a URDF (or xacro) nominal model, {src.path} is a {src.kind} file")
    if not fix_scale:
        raise InputError("--urdf-output needs --fix-scale: a URDF joint has no scale (it reads q, not s*q)")
    h = [n for n, t in zip(src.model.names, src.model.types) if t == HELICAL]
    if helical or h:
        which = f"joint {h[0]!r} is helical" if h else "--helical makes every revolute joint helical"
        raise InputError(f"--urdf-output: {which}; URDF has no helical joint")


def _rotation_between(u: np.ndarray, w: np.ndarray) -> np.ndarray:
    """The rotation about u x w taking unit u to unit w (angle atan2(|u x w|, u.w))."""
    c = np.cross(u, w)
    s = float(np.linalg.norm(c))
    if s == 0.0:
        if float(u @ w) > 0:
            return np.eye(3)
        raise InputError("calibrated joint axis reverses the nominal one; refusing to rewrite the URDF")
    return lie.exp3((math.atan2(s, float(u @ w)) / s) * c)


def _path(chain):
    """(joint names base -> tip, {name: {"origin", "axis"}}) of the chain, as its reader read them."""
    return [f[0] for f in chain.frames], {name: {"origin": origin, "axis": axis} for name, origin, axis in chain.frames}


def chain_origins(chain, actual: POEModel) -> tuple[dict, dict]:
    """({joint: new origin 4x4}, {joint: new axis (3,)}) that make the chain's FK the calibrated model's."""
    if any(t == HELICAL for t in actual.types):
        raise InputError("--urdf-output: the calibrated model has a helical joint; URDF has none")
    path, joints = _path(chain)
    movable = [jn for jn in path if jn in actual.names]
    if tuple(movable) != tuple(actual.names):
        raise InputError(f"{chain.path}: the chain's movable joints {movable} are not the model's {list(actual.names)}")
    xb, scale, _ = normalised(actual)
    L = length_scale(actual)
    k_of = {jn: k for k, jn in enumerate(actual.names)}
    fixed_after = [jn for jn in path[path.index(movable[-1]) + 1:]]
    nominal = np.eye(4)  # nominal child frame of the current joint
    new_frames = {}
    for jn in path:
        info = joints[jn]
        nominal = nominal @ info["origin"]
        if jn not in k_of:
            continue
        k = k_of[jn]
        a = np.array([1.0, 0.0, 0.0]) if info["axis"] is None else info["axis"] / np.linalg.norm(info["axis"])
        u = nominal[:3, :3] @ a
        C = np.eye(4)
        if actual.types[k] == PRISMATIC:
            w = xb[k, 3:]
            C[:3, 3] = nominal[:3, 3]
        else:
            w = xb[k, :3]
            r = np.cross(w, xb[k, 3:])  # foot of the calibrated axis
            o = nominal[:3, 3]
            C[:3, 3] = r + float((o - r) @ w) * w
        C[:3, :3] = _rotation_between(u, w) @ nominal[:3, :3]
        new_frames[jn] = C
    origins, axes = {}, {}
    A = np.eye(4)
    last = fixed_after[-1] if fixed_after else None
    for jn in path:
        if jn in new_frames:
            C = new_frames[jn]
            if jn == movable[-1] and last is None:
                # The tip is this joint's child: its frame must be the tool pose M itself.
                M = actual.M
                w = new_frames[jn][:3, :3] @ _axis(joints[jn])
                off = M[:3, 3] - C[:3, 3]
                miss = float(np.linalg.norm(off - float(off @ w) * w)) if actual.types[-1] != PRISMATIC else 0.0
                if miss > ON_AXIS * L:
                    raise InputError(f"{chain.path}: the tip link {chain.tip_link!r} is the child of movable joint "
                                     f"{jn!r}, and the calibrated tool origin is {miss:.3g} off its axis; add a fixed "
                                     "tool joint after it (or pass --tip to such a link) to hold the tool offset")
                axes[jn] = M[:3, :3].T @ w
                C = M
            origins[jn] = lie.inv(A) @ C
            A = C
        elif jn == last:
            origins[jn] = lie.inv(A) @ actual.M
            A = actual.M
        else:
            A = A @ joints[jn]["origin"]
    return origins, axes


def _axis(info) -> np.ndarray:
    a = np.array([1.0, 0.0, 0.0]) if info["axis"] is None else np.asarray(info["axis"], dtype=float)
    return a / np.linalg.norm(a)


def _num(x: float) -> str:
    return repr(float(x) + 0.0)


def _origin_tag(T: np.ndarray) -> str:
    from poe2dh.formats.urdf.reader import rpy_of

    xyz = " ".join(_num(v) for v in T[:3, 3])
    rpy = " ".join(_num(v) for v in rpy_of(T[:3, :3]))
    return f'<origin xyz="{xyz}" rpy="{rpy}"/>'


_COMMENT = re.compile(r"<!--.*?-->", re.S)


_JOINT = re.compile(r"<joint\b[^>]*>")


_NAME = re.compile(r"""\bname\s*=\s*(["'])(.*?)\1""")


_ORIGIN = re.compile(r"<origin\b[^>]*?(?:/>|>\s*</origin\s*>)")


_AXIS = re.compile(r"<axis\b[^>]*?(?:/>|>\s*</axis\s*>)")


def _outside_comments(text: str, pattern, start: int = 0, end: int | None = None):
    """Matches of pattern in text[start:end] that do not begin inside an XML comment."""
    end = len(text) if end is None else end
    spans = [m.span() for m in _COMMENT.finditer(text)]
    return [m for m in pattern.finditer(text, start, end) if not any(a <= m.start() < b for a, b in spans)]


def calibrated_urdf(chain, actual: POEModel) -> str:
    """The chain's URDF text with the origins (and, if needed, the last axis) of :func:`chain_origins` substituted."""
    origins, axes = chain_origins(chain, actual)
    text = chain.urdf_text
    edits, seen = [], set()  # (start, end, replacement); joints found
    for m in _outside_comments(text, _JOINT):
        nm = _NAME.search(m.group(0))
        if not nm or nm.group(2) not in origins:
            continue
        jn = nm.group(2)
        seen.add(jn)
        if m.group(0).endswith("/>"):
            raise InputError(f"{chain.path}: joint {jn!r} is an empty element; cannot rewrite its origin")
        close = text.find("</joint", m.end())
        found = _outside_comments(text, _ORIGIN, m.end(), close)
        tag = _origin_tag(origins[jn])
        if found:
            edits.append((found[0].start(), found[0].end(), tag))
        else:
            edits.append((m.end(), m.end(), tag))
        if jn in axes:
            ax = _outside_comments(text, _AXIS, m.end(), close)
            new = '<axis xyz="' + " ".join(_num(v) for v in axes[jn]) + '"/>'
            edits.append((ax[0].start(), ax[0].end(), new) if ax else (m.end(), m.end(), new))
    missing = sorted(set(origins) - seen)
    if missing:
        raise InputError(f"{chain.path}: could not find the <joint> element of {missing[0]!r}")
    for s, e, r in sorted(edits, reverse=True):
        text = text[:s] + r + text[e:]
    return text
