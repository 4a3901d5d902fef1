"""The general D-H model (Hb, joint rows Q_i L_i, Ht), standard and modified (Craig) forms.

Standard: ``T(q) = Hb . prod_i [Q_i(s_i q_i) L_i] . Ht`` with
``Hb = Rz(tb) Tz(db) Rx(ab) Tx(ab)``, ``Q_i(x) = Rz(j x) Tz(k x)``,
``L_i = Rz(theta_i) Tz(d_i) Rx(alpha_i) Tx(a_i)``, ``Ht = Rz(tt) Tz(dt)``;
angles in radians, lengths in the model's unit.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from poe2dh.core import _soa
from poe2dh.core.render import Shown
from poe2dh.core.joints import HELICAL, PRISMATIC, REVOLUTE, SCALE_SNAP, TYPES, as_floats, as_tuple, check_text_fields, exact_scale
from poe2dh.core.poe import check_q
from poe2dh.core.trig import cos_sin
from poe2dh.core.units import check_unit
from poe2dh.errors import ModelError, expect

_TYPE_SET = frozenset(TYPES)

__all__ = ['DHModel', 'ModifiedDHModel', 'fk', 'to_modified', 'to_standard', 'dh_matrix', 'jk']


def _arr(x, shape, label):
    x = as_floats(x, f"D-H model: {label}")
    if x.shape != shape:
        raise ModelError(f"D-H model: {label} must have shape {shape}, got {x.shape}")
    return x


def _check_joint_meta(n, types, pitch, scale, names, label):
    types = as_tuple(types, f"{label}: types")
    if len(types) != n:
        raise ModelError(f"{label}: {len(types)} joint types for {n} joints")
    if not set(types) <= _TYPE_SET:
        i = next(i for i, t in enumerate(types) if t not in TYPES)
        raise ModelError(f"{label}: joint {i + 1} has unknown type {types[i]!r}")
    pitch = _arr(np.zeros(n) if pitch is None else pitch, (n,), "pitch")
    scale = _arr(np.ones(n) if scale is None else scale, (n,), "scale")
    names = as_tuple(names, f"{label}: names") or tuple(f"joint{i + 1}" for i in range(n))
    if len(names) != n:
        raise ModelError(f"{label}: {len(names)} joint names for {n} joints")
    if not all(isinstance(x, str) for x in names):
        raise ModelError(f"{label}: joint names must be strings")
    return types, pitch, scale, names


def check_table(m, base_shape, tool_shape, label) -> None:
    """Check and normalise a (frozen) D-H model's fields in place: shapes, finiteness, joint metadata.

    One pass over Python floats per field (a numpy call per check costs more
    than the check itself for a few joints); messages name the first bad field.
    """
    check_text_fields(m, label)
    check_unit(m.length_unit, label)
    joints = as_floats(m.joints, f"{label}: joints")
    if joints.ndim != 2 or joints.shape[1] != 4:
        raise ModelError(f"{label}: joints must have shape (n, 4), got {joints.shape}")
    n = joints.shape[0]
    base, tool = _arr(m.base, base_shape, "base"), _arr(m.tool, tool_shape, "tool")
    types, pitch, scale, names = _check_joint_meta(n, m.types, m.pitch, m.scale, m.names, label)
    sl, pl = scale.tolist(), pitch.tolist()
    # sum of all: a NaN/inf anywhere makes it non-finite (or finite values overflow: then look field by field)
    if not math.isfinite(sum(joints.ravel().tolist() + base.tolist() + tool.tolist() + pl + sl)):
        for key, x in (("joints", joints), ("base", base), ("tool", tool), ("pitch", pitch), ("scale", scale)):
            if not np.all(np.isfinite(x)):
                raise ModelError(f"D-H model: {key} has NaN or inf entries")
    # A scale written within rounding of 1 (by an older writer, or by hand from a computed value) is 1.
    if any(s != 1.0 and abs(s - 1.0) <= SCALE_SNAP for s in sl):
        scale = exact_scale(scale)
    if sl and min(sl) <= 0:
        raise ModelError(f"{label}: joint {int(np.argmax(scale <= 0)) + 1} has a non-positive scale")
    for i, (t, h) in enumerate(zip(types, pl)):
        if h != 0 and t != HELICAL:
            raise ModelError(f"{label}: joint {i + 1} is {t} but has pitch {h}")
    limits = _check_limits(n, getattr(m, "lower", None), getattr(m, "upper", None), label)
    for k, v in (("joints", joints), ("base", base), ("tool", tool), ("types", types), ("pitch", pitch),
                 ("scale", scale), ("names", names), *limits.items()):
        object.__setattr__(m, k, v)


def _check_limits(n, lower, upper, label) -> dict:
    """Joint limits: both None, or both (n,) with lower <= upper; +-inf where a joint is unbounded."""
    if lower is None and upper is None:
        return {}
    if lower is None or upper is None:
        raise ModelError(f"{label}: joint limits need both lower and upper")
    lo, up = (np.asarray(x, dtype=float) for x in (lower, upper))
    if lo.shape != (n,) or up.shape != (n,):
        raise ModelError(f"{label}: joint limits must have shape ({n},), got {lo.shape} and {up.shape}")
    bad = np.flatnonzero(np.isnan(lo) | np.isnan(up) | (lo > up))
    if bad.size:
        i = int(bad[0])
        raise ModelError(f"{label}: joint {i + 1} has limits [{lo[i]}, {up[i]}] (need lower <= upper)")
    return dict(lower=lo, upper=up)


@dataclass(frozen=True, eq=False, repr=False)
class _Rows(Shown):
    """The fields both D-H forms share; each form says what its base, joint and tool rows hold."""

    base: np.ndarray
    joints: np.ndarray
    tool: np.ndarray
    types: tuple
    pitch: np.ndarray | None = None
    scale: np.ndarray | None = None
    names: tuple = ()
    robot: str = ""
    base_link: str = "base"
    tip_link: str = "tool"
    length_unit: str = ""
    lower: np.ndarray | None = None  # joint limits in q's unit (rad or length unit), -inf/inf where unbounded
    upper: np.ndarray | None = None

    @property
    def n(self) -> int:
        return self.joints.shape[0]


@dataclass(frozen=True, eq=False, repr=False)
class DHModel(_Rows):
    """A serial robot as a standard general D-H table: ``T(q) = Hb . prod_i [Q_i(s_i q_i) L_i] . Ht``.

    ``Hb = Rz(theta_b) Tz(d_b) Rx(alpha_b) Tx(a_b)``, ``L_i = Rz(theta_i) Tz(d_i) Rx(alpha_i) Tx(a_i)``,
    ``Q_i(x) = Rz(j x) Tz(k x)`` ((j, k) = (1, 0) revolute, (0, 1) prismatic, (1, h_i) helical) and
    ``Ht = Rz(theta_t) Tz(d_t)``.  Angles in rad, lengths in the length unit.

    The fields robot, base_link, tip_link and length_unit are
    :class:`~poe2dh.core.poe.POEModel`'s.

    Parameters
    ----------
    base : array-like, shape (4,)
        Hb's (theta, d, alpha, a).
    joints : array-like, shape (n, 4)
        Row i's (theta, d, alpha, a).
    tool : array-like, shape (2,)
        Ht's (theta, d).
    types : str or sequence of str
        One per joint: ``"R"``, ``"P"`` or ``"H"``.
    pitch : array-like, shape (n,), optional
        Helical pitches h_i (length unit per rad; 0 for R and P; default 0).
    scale : array-like, shape (n,), optional
        Joint scales s_i (> 0; default 1): the joint moves by s_i q_i.
    names : sequence of str, optional
        The joint names (default ``joint1`` ... ``jointn``).
    lower : array-like, shape (n,), optional
        Lower joint limits in q's unit (rad, or the length unit for P), -inf where unbounded.
    upper : array-like, shape (n,), optional
        Upper joint limits, +inf where unbounded; both limits or none.

    Raises
    ------
    poe2dh.errors.ModelError
        Naming the field: a shape, a NaN, a pitch on a non-helical joint, a scale <= 0, lower > upper.
    """

    def __post_init__(self):
        check_table(self, (4,), (2,), "D-H model")


@dataclass(frozen=True, eq=False, repr=False)
class ModifiedDHModel(_Rows):
    """A serial robot as a modified (Craig) D-H table: each row ``Rx(alpha) Tx(a) Rz(theta) Tz(d)``.

    The same product as :class:`DHModel`'s regrouped: ``Rz(theta_b) Tz(d_b) . prod_i [Rx(alpha'_i)
    Tx(a'_i) Rz(theta_i + j x) Tz(d_i + k x)] . Rx(alpha'_t) Tx(a'_t) Rz(theta_t) Tz(d_t)``, with
    alpha'_(i+1) = alpha_i and a'_(i+1) = a_i of the standard table (:func:`to_modified`).

    The joint fields (types, pitch, scale, names), the link and unit fields and the joint limits are
    :class:`DHModel`'s.

    Parameters
    ----------
    base : array-like, shape (2,)
        (theta, d) of the base.
    joints : array-like, shape (n, 4)
        Row i's (alpha, a, theta, d).
    tool : array-like, shape (4,)
        The tool's (alpha, a, theta, d).
    """

    def __post_init__(self):
        check_table(self, (2,), (4,), "modified D-H model")


def _meta(m) -> dict:
    return dict(types=m.types, pitch=m.pitch.copy(), scale=m.scale.copy(), names=m.names, robot=m.robot,
                base_link=m.base_link, tip_link=m.tip_link, length_unit=m.length_unit,
                lower=m.lower, upper=m.upper)


def to_modified(m: DHModel) -> ModifiedDHModel:
    """The modified table of a standard one: the same product regrouped (alpha'_(i+1) = alpha_i, a'_(i+1) = a_i).

    Parameters
    ----------
    m : DHModel

    Returns
    -------
    ModifiedDHModel
        The same robot (the same FK, exactly: no number is recomputed).
    """
    expect(m, DHModel, "to_modified")
    tb, db, ab, aab = m.base
    joints = np.empty((m.n, 4))
    alphas = np.concatenate([[ab], m.joints[:, 2]])
    lengths = np.concatenate([[aab], m.joints[:, 3]])
    joints[:, 0] = alphas[:-1]
    joints[:, 1] = lengths[:-1]
    joints[:, 2] = m.joints[:, 0]
    joints[:, 3] = m.joints[:, 1]
    tool = np.array([alphas[-1], lengths[-1], m.tool[0], m.tool[1]])
    return ModifiedDHModel(np.array([tb, db]), joints, tool, **_meta(m))


def to_standard(m: ModifiedDHModel) -> DHModel:
    """The standard table of a modified one: the inverse regrouping of :func:`to_modified`.

    Parameters
    ----------
    m : ModifiedDHModel

    Returns
    -------
    DHModel
    """
    expect(m, ModifiedDHModel, "to_standard")
    alphas = np.concatenate([m.joints[:, 0], [m.tool[0]]])
    lengths = np.concatenate([m.joints[:, 1], [m.tool[1]]])
    base = np.array([m.base[0], m.base[1], alphas[0], lengths[0]])
    joints = np.column_stack([m.joints[:, 2], m.joints[:, 3], alphas[1:], lengths[1:]])
    return DHModel(base, joints, np.array([m.tool[2], m.tool[3]]), **_meta(m))


def jk(jtype: str, pitch: float) -> tuple[float, float]:
    """(j, k) of Q(x) = Rz(j x) Tz(k x): (1, 0) R, (0, 1) P, (1, h) H."""
    if jtype == REVOLUTE:
        return 1.0, 0.0
    if jtype == PRISMATIC:
        return 0.0, 1.0
    return 1.0, float(pitch)


def dh_matrix(theta, d, alpha, a) -> np.ndarray:
    """The D-H step Rz(theta) Tz(d) Rx(alpha) Tx(a) (angles in rad).

    Parameters
    ----------
    theta, d, alpha, a : float or array-like, broadcastable to one shape S

    Returns
    -------
    ndarray, shape S + (4, 4)
    """
    theta, d, alpha, a = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (theta, d, alpha, a)))
    (ct, st), (ca, sa) = cos_sin(theta), cos_sin(alpha)
    T = np.zeros(theta.shape + (4, 4))
    T[..., 0, 0], T[..., 0, 1], T[..., 0, 2], T[..., 0, 3] = ct, -st * ca, st * sa, a * ct
    T[..., 1, 0], T[..., 1, 1], T[..., 1, 2], T[..., 1, 3] = st, ct * ca, -ct * sa, a * st
    T[..., 2, 1], T[..., 2, 2], T[..., 2, 3] = sa, ca, d
    T[..., 3, 3] = 1.0
    return T


def fk(model: DHModel | ModifiedDHModel, q) -> np.ndarray:
    """Forward kinematics of a D-H table: the tool pose in the base frame.

    Parameters
    ----------
    model : DHModel or ModifiedDHModel
    q : array-like, shape (n,) or (N, n)
        Joint values: rad (revolute, helical) or the length unit (prismatic).

    Returns
    -------
    ndarray, shape (4, 4) or (N, 4, 4)
    """
    expect(model, (DHModel, ModifiedDHModel), "fk")
    if isinstance(model, ModifiedDHModel):
        model = to_standard(model)
    Q, batched = check_q(q, model.n)
    steps = [(*jk(t, h), s, theta, d, alpha, a, 0.0, 0.0)
             for (theta, d, alpha, a), t, h, s in zip(model.joints, model.types, model.pitch, model.scale)]
    T = _soa.chain(dh_matrix(*model.base), steps, model.tool, Q)
    return T if batched else T[0]
