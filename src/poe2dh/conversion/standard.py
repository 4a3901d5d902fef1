"""POE <-> general D-H conversion (the paper's Lemmas 1-4, with the canonical rules of docs/conventions.md).

POE -> D-H walks the chain with a running frame F: joint i's normalised twist
is expressed in F, the D-H step L = Rz(theta) Tz(d) Rx(alpha) Tx(a) that puts
F's z-axis on that joint's axis is solved (Lemmas 1-3), F <- F L; the tool is
split by Lemma 4.  Every decision is made in floating point with atan2 forms
and with tolerances relative to the model's length scale L:

* "parallel" is decided on the sine of the angle between the z-axis and the
  next axis (delta = |w_xy|), never on acos(w_z);
* a near-parallel pair has |d| ~ offset / delta, and FK through the table then
  loses about eps |d|.  Snapping to exactly parallel instead moves the axis by
  about delta (L + |F origin|).  We take whichever costs less, so the total
  FK error is minimised pair by pair (the crossover is near delta ~ sqrt(eps));
  and a pair costing more than ``target * L`` raises a ConditioningWarning.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import NamedTuple
import warnings

import numpy as np

from poe2dh.core.render import Shown
from poe2dh.core.floats import IDENTITY, cross3, dot3, inv_apply, inv_rows, mul_dh, mul_rows, norm3
from poe2dh.core.trig import cos_sin_float
from poe2dh.core.dh import DHModel
from poe2dh.core.joints import EPS, HELICAL, PRISMATIC
from poe2dh.core.poe import POEModel, length_scale, normalised_rows
from poe2dh.errors import ConditioningWarning, InputError, expect

__all__ = ['Step', 'Conversion', 'poe_conversion', 'poe_to_dh', 'dh_to_poe', 'joint_frames', 'error_bound', 'rotation_bound', 'limiting_steps', 'DEFAULT_TARGET']


#: The accuracy target, relative to the model's length scale: a pair whose
#: conditioning is estimated to cost more FK error than this warns.  FK of a
#: well-conditioned 6-7 joint table is exact to ~1e-15 of the length scale
#: (measured on every bundled and example-robot-data arm), so 1e-14 flags
#: whatever degrades it tenfold: near-parallel pairs offset by ~L from about
#: 1e-3 rad down to the snapping range.
DEFAULT_TARGET = 1e-14


#: Angles within this of 0 or pi are set exactly (16 eps = 3.6e-15 rad): the
#: noise of a unit vector carried through a few float64 rotations.  A larger
#: deviation is geometry (e.g. a URDF rpy of 3.14159265359 is pi - 2.07e-13)
#: and is snapped only when the cost rule below says snapping is cheaper.
ANGLE_SNAP = 16 * EPS


#: Lengths within this times L are set to 0 (64 eps = 1.4e-14 of the length
#: scale): the rounding of a point carried through the chain's transforms.
LENGTH_SNAP = 64 * EPS


#: A kept near-parallel step costs about KEEP_COST eps |d|: FK adds a
#: translation of length |d|, rotates it, and the next step takes it back,
#: each rounding at eps |d| (measured 2-5 eps |d| at 1e-2 ... 1e-7 rad).
KEEP_COST = 4.0


class Step(NamedTuple):
    """One D-H step of the walk: from the z-axis of F (the previous joint's axis, or the base z) to the next axis.

    index 0 is the base step Hb (to joint 1), i the step L_i from joint i to
    joint i+1, n the step L_n to the tool z-axis.  ``sine`` is the sine of the
    angle between the two axes, ``d_unsnapped`` |d| the un-snapped solution
    would have, ``cost`` the FK error (length) the chosen solution is
    estimated to cost.  (A named tuple: one per joint is built in every conversion.)
    """

    index: int
    sine: float
    d_unsnapped: float
    snapped: bool
    cost: float
    origin_distance: float


@dataclass(frozen=True, eq=False, repr=False)
class Conversion(Shown):
    """What :func:`poe_conversion` (and ``poe2dh.convert``) returns: the D-H table and each step's diagnostics.

    Parameters
    ----------
    dh : DHModel
        The standard general D-H table (n joints).
    steps : tuple of Step, length n + 1
        The base step, one per joint, and the tool step: each step's sine of the angle between its two
        axes, whether it was snapped to parallel, and its estimated FK cost (length unit).
    length_scale : float
        The model's length scale L (length unit): every tolerance is relative to it.
    target : float
        The warning threshold, relative to L.
    """

    dh: DHModel
    steps: tuple
    length_scale: float
    target: float

    def warnings(self) -> list[str]:
        """One message per step whose estimated cost exceeds ``target * length_scale``."""
        return [_describe(self, s) for s in self.steps if s.cost > self.target * self.length_scale]


def _step_label(dh: DHModel, i: int) -> str:
    first = "the base z-axis" if i == 0 else f"joint {i} ({dh.names[i - 1]!r})"
    second = "the tool z-axis" if i == dh.n else f"joint {i + 1} ({dh.names[i]!r})"
    return f"{first} and {second}"


def _describe(conv: Conversion, s: Step) -> str:
    u = f" {conv.dh.length_unit}" if conv.dh.length_unit else ""
    rel = f"({s.cost / conv.length_scale:.2g} of the length scale {conv.length_scale:.6g}{u})"
    pair = _step_label(conv.dh, s.index)
    if s.sine >= 0.5:
        # Not near-parallel itself: the frame is far out because an earlier pair was.
        return (f"{pair}: the common normal is |d| = {s.d_unsnapped:.6g}{u} along the axis, the frame "
                f"origin being {s.origin_distance:.6g}{u} out after an ill-conditioned step; FK loses "
                f"~eps*|d| = {s.cost:.2g}{u} {rel}")
    angle = math.asin(s.sine)
    what = (f"snapped to parallel (kept, |d| would be {s.d_unsnapped:.6g}{u}), moving the axis by ~{s.cost:.2g}{u}"
            if s.snapped
            else f"kept, |d| = {s.d_unsnapped:.6g}{u}, FK loses ~4 eps |d| = {s.cost:.2g}{u}")
    return f"{pair} are near-parallel (angle {angle:.3g} rad): {what} {rel}"


def clean_angle(x: float) -> float:
    """Wrap to (-pi, pi]; exact 0 or pi within ANGLE_SNAP; never -0.0."""
    x = math.remainder(x, 2 * math.pi)
    if abs(x) <= ANGLE_SNAP:
        return 0.0
    if math.pi - abs(x) <= ANGLE_SNAP:
        return math.pi
    return x + 0.0


def clean_length(x: float, tol: float) -> float:
    return 0.0 if abs(x) <= tol else x + 0.0


def screw_step(w, v, L: float, origin: float, tol_len: float):
    """Lemmas 1-2: (theta, d, alpha, a) putting F's z on the line of unit w with twist (w, v); plus a Step."""
    nw = norm3(*w)
    wx, wy, wz = w[0] / nw, w[1] / nw, w[2] / nw
    vx, vy, vz = v
    delta = math.hypot(wx, wy)
    h = dot3(wx, wy, wz, vx, vy, vz)
    # v carries h w for a helical joint: its rounding, ~eps |h|, is noise in every length below.
    tol_len = tol_len + LENGTH_SNAP * abs(h)
    r0x, r0y, r0z = cross3(wx, wy, wz, vx, vy, vz)  # the axis point nearest F's origin
    d_keep = abs(r0z) / delta / delta if delta > 0 else math.inf  # two divisions: delta^2 may underflow
    cost_snap = delta * (L + origin)
    cost_keep = KEEP_COST * EPS * d_keep
    if delta <= ANGLE_SNAP or cost_snap <= cost_keep:
        # Parallel (alpha = 0) or anti-parallel (pi): the common normal through F's
        # origin meets the axis where it crosses F's xy-plane.
        alpha = 0.0 if wz > 0 else math.pi
        c = r0z / wz
        px, py = r0x - c * wx, r0y - c * wy
        a = math.hypot(px, py)
        theta = math.atan2(py, px) if a > tol_len else 0.0
        params = (theta, 0.0, alpha, a)
        return params, (delta, d_keep, True, cost_snap)
    s = wz * h - vz
    alpha0 = math.atan2(delta, wz)
    a = s / delta
    if abs(a) <= tol_len:
        a, sign = 0.0, 1.0
    else:
        sign = 1.0 if s > 0 else -1.0
        a = abs(a)
    theta = math.atan2(sign * wx, -sign * wy)
    d = r0z / delta / delta
    return (theta, d, sign * alpha0, a), (delta, d_keep, False, cost_keep)


def prismatic_step(v):
    """Lemma 3: the axis has no position, so it goes through F's origin (a = d = 0)."""
    nv = norm3(*v)
    vx, vy, vz = v[0] / nv, v[1] / nv, v[2] / nv
    delta = math.hypot(vx, vy)
    if delta <= ANGLE_SNAP:  # keeping a tiny alpha costs nothing here (no d), so snap only noise
        return (0.0, 0.0, 0.0 if vz > 0 else math.pi, 0.0), (delta, 0.0, True, 0.0)
    return (math.atan2(vx, -vy), 0.0, math.atan2(delta, vz), 0.0), (delta, 0.0, False, 0.0)


def tool_step(G, L: float, origin: float, tol_len: float):
    """Lemma 4: G = Rz(t1) Tz(d1) Rx(a1) Tx(l1) . Rz(tt) Tz(dt); returns ((t1, d1, a1, l1), (tt, dt), info).

    G is the 3x4 top of the transform, as rows of floats.  t1 and a1 put z on the tool z-axis; tt is
    what is left of G's rotation after Rz(t1) Rx(a1), and l1, dt the tool origin in that frame.  So
    the step is exact whatever t1's conditioning: near-parallel axes (small a1) leave t1 and tt each
    ill-determined (~eps / a1), but their sum, which is what FK sees, is right to rounding.
    """
    g13, g23, g33 = G[0][2], G[1][2], G[2][2]
    delta = math.hypot(g13, g23)
    bx, by, bz = G[0][3], G[1][3], G[2][3]
    if delta > 0:
        # Lemma 4's offset along the tool axis, |dt| = |r0 x z| / delta: what a kept tilt costs.
        t1 = math.atan2(g13, -g23)
        d_keep = abs(math.cos(t1) * by - math.sin(t1) * bx) / delta
    else:
        d_keep = math.inf
    cost_snap = delta * (L + origin)
    cost_keep = KEEP_COST * EPS * d_keep
    if delta <= ANGLE_SNAP or cost_snap <= cost_keep:
        alpha = 0.0 if g33 > 0 else math.pi
        l1 = math.hypot(bx, by)
        t1 = clean_angle(math.atan2(by, bx)) if l1 > tol_len else 0.0
        rest = math.atan2(G[1][0], G[0][0])
        tt = rest - t1 if alpha == 0.0 else t1 - rest
        return (t1, bz, alpha, l1), (tt, 0.0), (delta, d_keep, True, cost_snap)
    # The angles as the table will hold them (snapped as convert snaps them), then the rest from those.
    t1, alpha = clean_angle(t1), clean_angle(math.atan2(delta, g33))  # alpha in [0, pi]
    c1, s1 = cos_sin_float(t1)
    ca, sa = cos_sin_float(alpha)
    # (Rz(t1) Rx(alpha))^T G: its first column gives tt; its translation l1, dt and d1.
    tt = math.atan2((-s1 * ca * G[0][0] + c1 * ca * G[1][0]) + sa * G[2][0], c1 * G[0][0] + s1 * G[1][0])
    l1 = c1 * bx + s1 * by
    dt = (s1 * bx - c1 * by) / sa
    d1 = bz - dt * ca
    return (t1, d1, alpha, l1), (tt, dt), (delta, d_keep, False, cost_keep)


def poe_conversion(model: POEModel, target: float = DEFAULT_TARGET, warn: bool = True) -> Conversion:
    """The standard general D-H table of a base-form POE model (Lemmas 1-4 with the canonical rules), with
    each step's diagnostics: what ``poe2dh.convert`` does for a POE model.

    Parameters
    ----------
    model : POEModel
    target : float, default DEFAULT_TARGET (1e-14)
        Relative to the length scale: a step whose estimated FK cost exceeds ``target * L`` warns.
    warn : bool, default True
        Emit a :class:`~poe2dh.errors.ConditioningWarning` per such step.

    Returns
    -------
    Conversion
    """
    expect(model, POEModel, "convert")
    if not (isinstance(target, (int, float)) and target > 0):
        raise InputError(f"convert: target must be a positive number, got {target!r}")
    L = length_scale(model)
    tol_len = LENGTH_SNAP * L
    xb, scale, pitch = normalised_rows(model, L)
    F = IDENTITY
    params, steps = [], []
    snap_angle, snap_length, sqrt = clean_angle, clean_length, math.sqrt  # local names: looked up once per joint
    for i, (x, t) in enumerate(zip(xb, model.types)):
        w, v = inv_apply(F, x)
        p0, p1, p2 = F[0][3], F[1][3], F[2][3]
        origin = sqrt(p0 * p0 + p1 * p1 + p2 * p2)
        if t == PRISMATIC:
            p, info = prismatic_step(v)
        else:
            p, info = screw_step(w, v, L, origin, tol_len)
        p = (snap_angle(p[0]), snap_length(p[1], tol_len), snap_angle(p[2]), snap_length(p[3], tol_len))
        steps.append(Step(i, *info, origin))
        params.append(p)
        F = mul_dh(F, *p)
    G = mul_rows(inv_rows(F), model.M[:3].tolist())
    origin = norm3(F[0][3], F[1][3], F[2][3])
    ln, ht, info = tool_step(G, L, origin, tol_len)
    params.append((clean_angle(ln[0]), clean_length(ln[1], tol_len), clean_angle(ln[2]),
                   clean_length(ln[3], tol_len)))
    steps.append(Step(model.n, *info, origin))
    tool = (clean_angle(ht[0]), clean_length(ht[1], tol_len))
    # |w| (or |v|) of a unit axis carried through a few rotations is 1 +- a few eps: a scale that close
    # to 1 is 1, so a unit-scale table read back (D-H -> POE -> D-H) keeps exactly 1.
    scale = [1.0 if abs(s - 1.0) <= ANGLE_SNAP else s for s in scale]
    dh = DHModel(
        base=np.array(params[0]), joints=np.array(params[1:]).reshape(model.n, 4), tool=np.array(tool),
        types=model.types, pitch=np.array([h + 0.0 for h in pitch]), scale=np.array(scale),
        names=model.names, robot=model.robot, base_link=model.base_link, tip_link=model.tip_link,
        length_unit=model.length_unit,
    )
    conv = Conversion(dh, tuple(steps), L, target)
    if warn:
        for msg in conv.warnings():
            warnings.warn(msg, ConditioningWarning, stacklevel=2)
    return conv


def poe_to_dh(model: POEModel, target: float = DEFAULT_TARGET, warn: bool = True) -> DHModel:
    """The standard general D-H table of a base-form POE model (the table of :func:`poe_conversion`).

    Parameters
    ----------
    model : POEModel
    target : float, default DEFAULT_TARGET (1e-14)
        As for :func:`poe_conversion`.
    warn : bool, default True
        As for :func:`poe_conversion`.

    Returns
    -------
    DHModel
        n joints; FK equal to the model's to rounding (see :func:`error_bound`).
    """
    return poe_conversion(model, target, warn).dh


def joint_frames(model: POEModel) -> np.ndarray:
    """(n, 4, 4) D-H frame of each joint in the base frame at q = 0 (z along the joint axis)."""
    dh = poe_to_dh(model, warn=False)
    return _frames(dh)[:-1]


def _frame_rows(dh: DHModel) -> list:
    """Top 3x4 rows of F_1 = Hb, F_(i+1) = F_i L_i, and the last the tool's F_n L_n Ht: n + 1 frames."""
    F = mul_dh(IDENTITY, *dh.base.tolist())
    out = []
    for row in dh.joints.tolist():
        out.append(F)
        F = mul_dh(F, *row)
    tt, dt = dh.tool.tolist()
    out.append(mul_dh(F, tt, dt, 0.0, 0.0))
    return out


def _frames(dh: DHModel) -> np.ndarray:
    """Frames F_1 = Hb, F_(i+1) = F_i L_i, and the last the tool's F_n L_n Ht: (n+1, 4, 4)."""
    out = np.zeros((dh.n + 1, 4, 4))
    out[:, :3] = _frame_rows(dh)
    out[:, 3, 3] = 1.0
    return out


def dh_to_poe(dh: DHModel) -> POEModel:
    """The base-form POE model of a D-H table: xi_i = s_i Ad(F_i) (e_z, h_i e_z) or s_i Ad(F_i) (0, e_z);
    M = F_n L_n Ht, F_i the frame of joint i at q = 0.

    Parameters
    ----------
    dh : DHModel or ModifiedDHModel

    Returns
    -------
    POEModel
        Twists shape (n, 6), M shape (4, 4), in the table's length unit.
    """
    if not isinstance(dh, DHModel):
        from poe2dh.core.dh import ModifiedDHModel, to_standard

        expect(dh, (DHModel, ModifiedDHModel), "dh_to_poe")

        dh = to_standard(dh)
    frames = _frame_rows(dh)
    twists = []
    for F, t, h, s in zip(frames, dh.types, dh.pitch.tolist(), dh.scale.tolist()):
        x0, x1, x2, x3, x4, x5 = (0.0, 0.0, 0.0, 0.0, 0.0, 1.0) if t == PRISMATIC else (
            0.0, 0.0, 1.0, 0.0, 0.0, h if t == HELICAL else 0.0)
        (r00, r01, r02, p0), (r10, r11, r12, p1), (r20, r21, r22, p2) = F
        # Ad(F) x as lie.adjoint_apply: einsum sums each row from +0 as (t0 + t2) + t1.
        w0 = (0.0 + r00 * x0 + r02 * x2) + r01 * x1
        w1 = (0.0 + r10 * x0 + r12 * x2) + r11 * x1
        w2 = (0.0 + r20 * x0 + r22 * x2) + r21 * x1
        c0, c1, c2 = cross3(p0, p1, p2, w0, w1, w2)
        twists.append((s * w0, s * w1, s * w2,
                       s * (((0.0 + r00 * x3 + r02 * x5) + r01 * x4) + c0),
                       s * (((0.0 + r10 * x3 + r12 * x5) + r11 * x4) + c1),
                       s * (((0.0 + r20 * x3 + r22 * x5) + r21 * x4) + c2)))
    M = np.zeros((4, 4))
    M[:3] = frames[-1]
    M[3, 3] = 1.0
    return POEModel(np.array(twists).reshape(dh.n, 6), M, dh.types, dh.names, robot=dh.robot,
                    base_link=dh.base_link, tip_link=dh.tip_link, length_unit=dh.length_unit)


def error_bound(conv: Conversion) -> float:
    """Documented bound on max |p_DH(q) - p_POE(q)| over q with |s_i q_i| <= pi, in the length unit.

    With R = sum of |d| and |a| over all rows plus the travel pi (P) or pi |h|
    (H) of each joint -- a bound on the distance of any frame origin from the
    base origin at any such q -- the bound is the chain's rounding,
    64 (n + 2) eps (L + R); plus, per step, its exact-zero snaps (2 ANGLE_SNAP
    (L + R) and 2 LENGTH_SNAP L); plus, per snapped step, 4 delta (L + R) (the
    rotation about an axis tilted by delta moves a point at distance <= 2 (L + R)
    from the pivot by <= 2 delta times that); plus, per kept step, twice its
    estimated cost KEEP_COST eps |d|.

    Parameters
    ----------
    conv : Conversion

    Returns
    -------
    float
        A length (the table's unit); divide by ``conv.length_scale`` for the relative bound.
    """
    expect(conv, Conversion, "error_bound")
    dh = conv.dh
    travel = sum(math.pi * (1.0 if t == PRISMATIC else abs(h)) for t, h in zip(dh.types, dh.pitch))
    R = float(np.abs(dh.joints[:, [1, 3]]).sum() + np.abs(dh.base[[1, 3]]).sum() + abs(dh.tool[1])) + travel
    L = conv.length_scale
    rounding = 64 * (dh.n + 2) * EPS * (L + R)
    total = rounding
    for s in conv.steps:
        total += 2 * ANGLE_SNAP * (L + R) + 2 * LENGTH_SNAP * L
        total += 4 * s.sine * (L + R) if s.snapped else 2 * s.cost
    return total


def rotation_bound(conv: Conversion) -> float:
    """Documented bound on the max rotation angle (rad) between FK of the D-H table and of the POE model.

    The chain's rounding, 64 (n + 2) eps; plus, per step, its exact-zero
    snaps 2 ANGLE_SNAP; plus, per snapped step, 2 delta (the table's axis is
    tilted by delta, and a rotation about it differs from one about the true
    axis by at most twice that).  Kept steps cost position only.
    """
    total = 64 * (conv.dh.n + 2) * EPS
    for s in conv.steps:
        total += 2 * ANGLE_SNAP + (2 * s.sine if s.snapped else 0.0)
    return total


def limiting_steps(conv: Conversion, tolerance: float) -> list[str]:
    """Why the bound exceeds tolerance: one line per near-parallel step whose best D-H cost is above it.

    A near-parallel pair leaves a standard D-H table two choices: keep the tiny
    alpha (|d| ~ offset / delta, FK loses ~KEEP_COST eps |d|) or snap to
    parallel (the axis moves by ~delta (L + origin), and tilts by delta rad);
    the better of the two is what any such table can do.
    """
    out = []
    L = conv.length_scale
    for s in conv.steps:
        if not ANGLE_SNAP < s.sine < 0.5:  # exactly parallel, or not near-parallel: rounding only
            continue
        keep = KEEP_COST * EPS * s.d_unsnapped
        best = min(s.sine * (L + s.origin_distance), keep) / L
        rot = s.sine if s.snapped else 0.0
        if best > tolerance or rot > tolerance:
            out.append(f"near-parallel {_step_label(conv.dh, s.index)} (angle {s.sine:.3g} rad): no standard "
                       f"D-H table does better than {best:.3g} x reach"
                       + (f" (this one, snapped, tilts the axis by {rot:.3g} rad)" if s.snapped else ""))
    return out
