"""The general POE model in its three forms: base (space), tool (body) and local.

* base (space) form, :class:`POEModel`: ``T(q) = exp([xi_1] q_1) ... exp([xi_n] q_n) M``,
  twists in the base frame at q = 0;
* tool (body) form, :class:`ToolPOE`: ``T(q) = M exp([B_1] q_1) ... exp([B_n] q_n)``,
  ``B_i = Ad(M^-1) xi_i``;
* local form, :class:`LocalPOE`: ``T(q) = H_1 exp([eta_1] q_1) H_2 ... H_n exp([eta_n] q_n) H_(n+1)``.

Twists are (w, v), unnormalised (the joint's scale included).  Models are
plain data; the base form is the hub every conversion goes through.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from poe2dh.core import _soa, lie
from poe2dh.core.render import Shown
from poe2dh.core.floats import cross3, dot3, norm3
from poe2dh.core.joints import (PRISMATIC, ROUNDING, TYPES, as_floats, as_tuple, check_text_fields, normalise_row,
                                only_real_numbers)
from poe2dh.core.units import check_unit
from poe2dh.errors import InputError, ModelError, expect

__all__ = ['POEModel', 'ToolPOE', 'LocalPOE', 'fk', 'length_scale', 'normalised', 'to_tool', 'from_tool', 'to_local', 'from_local', 'check_transform', 'check_q', 'sample_configurations']


def check_transform(T, label: str) -> np.ndarray:
    """A finite 4x4 rigid transform (orthonormal rotation to 1e-9, det +1), else ModelError."""
    T = as_floats(T, label)
    if T.shape != (4, 4):
        raise ModelError(f"{label}: expected a 4x4 transform, got shape {T.shape}")
    R = T[:3, :3]
    if np.abs(R.T @ R - np.eye(3)).max() > 1e-9 or np.linalg.det(R) < 0:
        raise ModelError(f"{label}: rotation part is not a proper rotation matrix")
    if np.abs(T[3] - [0, 0, 0, 1]).max() != 0:
        raise ModelError(f"{label}: last row of a transform must be 0 0 0 1")
    return T


def _check_chain(twists, types, names, label):
    twists = as_floats(twists, f"{label}: twists")
    if twists.ndim != 2 or twists.shape[1] != 6:
        raise ModelError(f"{label}: twists must have shape (n, 6), got {twists.shape}")
    n = twists.shape[0]
    if n == 0:
        raise ModelError(f"{label}: a model needs at least one joint")
    types = as_tuple(types, f"{label}: types")
    if len(types) != n:
        raise ModelError(f"{label}: {len(types)} joint types for {n} joints")
    if not set(types) <= set(TYPES):
        i, t = next((i, t) for i, t in enumerate(types) if t not in TYPES)
        raise ModelError(f"{label}: joint {i + 1} has unknown type {t!r} (expected R, P or H)")
    zero = ~twists.any(axis=1)
    if zero.any():
        raise ModelError(f"{label}: joint {int(np.argmax(zero)) + 1} has a zero twist")
    names = as_tuple(names, f"{label}: names") or tuple(f"joint{i + 1}" for i in range(n))
    if len(names) != n:
        raise ModelError(f"{label}: {len(names)} joint names for {n} joints")
    if not all(isinstance(x, str) for x in names):
        raise ModelError(f"{label}: joint names must be strings")
    if len(set(names)) != n:
        raise ModelError(f"{label}: duplicate joint names")
    return twists, types, names


def _set_chain(m, label) -> np.ndarray:
    """Check a (frozen) model's twists, types and names and store them normalised; returns the twists."""
    tw, ty, na = _check_chain(m.twists, m.types, m.names, label)
    for k, v in (("twists", tw), ("types", ty), ("names", na)):
        object.__setattr__(m, k, v)
    return tw


@dataclass(frozen=True, eq=False, repr=False)
class POEModel(Shown):
    """A serial robot in the base (space) POE form: ``T(q) = exp([xi_1] q_1) ... exp([xi_n] q_n) M``.

    Parameters
    ----------
    twists : array-like, shape (n, 6)
        The joint twists xi_i = (w, v) in the base frame at q = 0, angular part first, unnormalised:
        a revolute or helical joint's |w| is its scale (1 when it reads its angle), a prismatic
        joint's w is 0 and |v| its scale; v in the length unit.
    M : array-like, shape (4, 4)
        The tool pose at q = 0 (a rigid transform; translation in the length unit).
    types : str or sequence of str
        One per joint: ``"R"`` revolute, ``"P"`` prismatic, ``"H"`` helical.
    names : sequence of str, optional
        The joint names (default ``joint1`` ... ``jointn``; no two alike).
    robot : str, optional
        The robot's name.
    base_link : str, optional
        The link the chain starts at.
    tip_link : str, optional
        The link the chain ends at (the tool).
    length_unit : str, optional
        The unit of every length (``"m"``, ``"mm"``, ...; ``""`` unspecified).

    Raises
    ------
    poe2dh.errors.ModelError
        Naming the field: a shape, a NaN, a zero twist, an improper rotation, an unknown type.
    """

    twists: np.ndarray
    M: np.ndarray
    types: tuple
    names: tuple = ()
    robot: str = ""
    base_link: str = "base"
    tip_link: str = "tool"
    length_unit: str = ""

    def __post_init__(self):
        _set_chain(self, "POE model")
        check_text_fields(self, "POE model")
        check_unit(self.length_unit, "POE model")
        object.__setattr__(self, "M", check_transform(self.M, "POE model tool pose M"))

    @property
    def n(self) -> int:
        return self.twists.shape[0]


@dataclass(frozen=True, eq=False)
class ToolPOE:
    """A serial robot in the tool (body) form: ``T(q) = M exp([B_1] q_1) ... exp([B_n] q_n)``.

    Parameters
    ----------
    twists : array-like, shape (n, 6)
        The body twists B_i = Ad(M^-1) xi_i, in the tool frame at q = 0, (w, v).
    M : array-like, shape (4, 4)
        The tool pose at q = 0.
    types : str or sequence of str
        One per joint: ``"R"``, ``"P"`` or ``"H"``.
    names : sequence of str, optional
        The joint names.
    """

    twists: np.ndarray
    M: np.ndarray
    types: tuple
    names: tuple = ()

    def __post_init__(self):
        _set_chain(self, "tool-form POE model")
        object.__setattr__(self, "M", check_transform(self.M, "tool-form POE model M"))


@dataclass(frozen=True, eq=False)
class LocalPOE:
    """A serial robot in the local form: ``T(q) = H_1 exp([eta_1] q_1) ... H_n exp([eta_n] q_n) H_(n+1)``.

    Parameters
    ----------
    H : array-like, shape (n + 1, 4, 4)
        The fixed transforms: H_i from frame i-1 to joint i's frame at q = 0 (a URDF's joint origins),
        H_(n+1) from the last joint's frame to the tool.
    twists : array-like, shape (n, 6)
        Each joint's twist eta_i = (w, v) in its own frame.
    types : str or sequence of str
        One per joint: ``"R"``, ``"P"`` or ``"H"``.
    names : sequence of str, optional
        The joint names.
    """

    H: np.ndarray
    twists: np.ndarray
    types: tuple
    names: tuple = ()

    def __post_init__(self):
        tw = _set_chain(self, "local-form POE model")
        H = as_floats(self.H, "local-form POE model: H")
        if H.shape != (tw.shape[0] + 1, 4, 4):
            raise ModelError(f"local-form POE model: H must have shape (n+1, 4, 4), got {H.shape}")
        for i, Hi in enumerate(H):
            check_transform(Hi, f"local-form POE model H_{i + 1}")
        object.__setattr__(self, "H", H)


def length_scale(model: POEModel) -> float:
    """Largest distance of a joint axis (R/H) or the tool origin from the base origin; 1 if all are 0.

    Every length tolerance is relative to this, so a model in mm and in m
    decide the same way.  A distance within rounding of the numbers it is
    computed from (ROUNDING (1 + |h|): unit directions and, for H, the pitch
    part h w of v) counts as 0, so a spherical wrist at the origin, generically
    rotated, has scale 1 and not its 1e-17 noise.
    """
    M = model.M
    dists = [norm3(float(M[0, 3]), float(M[1, 3]), float(M[2, 3]))]
    # Plain floats (numpy's per-call cost on 3-vectors dominates), rounded as np.cross, @ and norm.
    for (w0, w1, w2, v0, v1, v2), t in zip(model.twists.tolist(), model.types):
        if t != PRISMATIC:
            nw2 = dot3(w0, w1, w2, w0, w1, w2)
            if nw2 > 0:
                dist = norm3(*cross3(w0, w1, w2, v0, v1, v2)) / nw2
                pitch = abs(dot3(w0, w1, w2, v0, v1, v2)) / nw2
                if dist > ROUNDING * (1.0 + pitch):
                    dists.append(dist)
    L = max(dists)
    return L if L > ROUNDING else 1.0


def normalised(model: POEModel):
    """(xibar (n, 6), scale (n,), pitch (n,)) of a base-form model: xi = scale * xibar, |wbar| = 1 (R/H) or wbar = 0, |vbar| = 1 (P), pitch = wbar . vbar."""
    return _normalised(model, length_scale(model))


def _normalised(model: POEModel, L: float):
    """:func:`normalised` given the model's length scale L (so a caller needing both computes it once)."""
    rows, s, h = normalised_rows(model, L)
    return np.array(rows).reshape(model.n, 6), np.array(s), np.array(h)


def normalised_rows(model: POEModel, L: float):
    """:func:`_normalised` as Python floats: ([6-tuple per joint], [scale], [pitch])."""
    rows, s, h = [], [], []
    for i, (xi, t) in enumerate(zip(model.twists.tolist(), model.types)):
        try:
            r, si, hi = normalise_row(xi, t, L)
        except ModelError:  # again with the joint's label, built only on failure (a format per joint costs)
            normalise_row(xi, t, L, f"joint {i + 1} ({model.names[i]})")
            raise
        rows.append(r)
        s.append(si)
        h.append(hi)
    return rows, s, h


def check_q(q, n: int):
    """q of shape (n,) or (N, n) -> ((N, n) array, batched?)."""
    only_real_numbers(q, "q", InputError)
    try:
        q = np.asarray(q, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"q must be numbers, got {type(q).__name__}") from None
    batched = q.ndim == 2
    if q.ndim not in (1, 2) or q.shape[-1] != n:
        raise InputError(f"q must have shape ({n},) or (N, {n}), got {q.shape}")
    if not np.all(np.isfinite(q)):
        raise InputError("q has NaN or inf entries")
    return (q if batched else q[None, :]), batched


#: Largest joint motion the samplers draw: 1000 rad (R, H; about 160 turns) or 1000 length scales (P).
#: A limit beyond it (a URDF's 1e100 standing for "unlimited") is sampled within it, with a note: at
#: |q| = 1e100 no float FK means anything (its angle's rounding is 1e84 rad), so a check there would
#: fail any table.  Within it FK's rounding stays below ~1e-12 of the reach.
MAX_SAMPLED_MOTION = 1000.0


def sample_configurations(model: POEModel, samples: int, rng: np.random.Generator,
                          lower=None, upper=None) -> np.ndarray:
    """(samples, n) configurations uniform in [lower, upper]; default [-pi, pi] rad (R/H) and [-L, L] (P, L the length scale).

    Limits beyond MAX_SAMPLED_MOTION (of the joint's motion s q) are clipped to it, with an InputNote."""
    if samples < 1:
        raise InputError(f"--samples must be a positive integer, got {samples}")
    L = length_scale(model)
    default = np.array([L if t == PRISMATIC else math.pi for t in model.types])
    lo = -default if lower is None else np.asarray(lower, dtype=float)
    hi = default if upper is None else np.asarray(upper, dtype=float)
    if lower is not None or upper is not None:
        lo, hi = _clip_limits(model, lo, hi, L)
    return lo + (hi - lo) * rng.random((samples, model.n))


def _clip_limits(model: POEModel, lo: np.ndarray, hi: np.ndarray, L: float):
    """lo, hi clipped to MAX_SAMPLED_MOTION of each joint's motion (an InputNote names the joints clipped)."""
    prismatic = np.array([t == PRISMATIC for t in model.types])
    s = np.where(prismatic, np.linalg.norm(model.twists[:, 3:], axis=1), np.linalg.norm(model.twists[:, :3], axis=1))
    bound = MAX_SAMPLED_MOTION * np.where(prismatic, L, 1.0) / s
    wide = (np.abs(lo) > bound) | (np.abs(hi) > bound)
    if not wide.any():
        return lo, hi
    import warnings

    from poe2dh.errors import InputNote

    names = ", ".join(f"{model.names[i]!r} [{lo[i]:.3g}, {hi[i]:.3g}]" for i in np.flatnonzero(wide)[:5])
    warnings.warn(f"joint limits beyond {MAX_SAMPLED_MOTION:g} rad (revolute, helical) or {MAX_SAMPLED_MOTION:g} "
                  f"length scales (prismatic) are sampled within that: {names}", InputNote, stacklevel=3)
    return np.clip(lo, -bound, bound), np.clip(hi, -bound, bound)


def fk(model: POEModel, q) -> np.ndarray:
    """Forward kinematics of the base form: the tool pose in the base frame.

    Parameters
    ----------
    model : POEModel
    q : array-like, shape (n,) or (N, n)
        Joint values: rad (revolute, helical) or the length unit (prismatic).

    Returns
    -------
    ndarray, shape (4, 4) or (N, 4, 4)
    """
    expect(model, POEModel, "fk")
    Q, batched = check_q(q, model.n)
    xb, s, h = normalised(model)
    F = _soa.from_matrix(np.eye(4))
    for i in range(model.n):
        t = s[i] * Q[:, i]
        if model.types[i] == PRISMATIC:
            F = _soa.mul_translation(F, xb[i, 3:], t)
        else:
            w = xb[i, :3]
            F = _soa.mul_screw(F, w, np.cross(w, xb[i, 3:]), h[i], t)
    F = _soa.mul_const(F, model.M)
    T = _soa.to_matrix(F, Q.shape[0])
    return T if batched else T[0]


def to_tool(model: POEModel) -> ToolPOE:
    """The tool (body) form of a base-form model: B_i = Ad(M^-1) xi_i.

    Parameters
    ----------
    model : POEModel

    Returns
    -------
    ToolPOE
        Twists shape (n, 6), in the tool frame at q = 0.
    """
    expect(model, POEModel, "to_tool")
    B = lie.adjoint_apply(lie.inv(model.M)[None], model.twists)
    return ToolPOE(B, model.M.copy(), model.types, model.names)


def from_tool(tool: ToolPOE, **meta) -> POEModel:
    """The base form of a tool-form model: xi_i = Ad(M) B_i.

    Parameters
    ----------
    tool : ToolPOE
    **meta
        ``robot``, ``base_link``, ``tip_link``, ``length_unit`` of the model made.

    Returns
    -------
    POEModel
    """
    expect(tool, ToolPOE, "from_tool")
    xi = lie.adjoint_apply(tool.M[None], tool.twists)
    return POEModel(xi, tool.M.copy(), tool.types, tool.names, **meta)


def from_local(local: LocalPOE, **meta) -> POEModel:
    """The base form of a local-form model: xi_i = Ad(H_1 ... H_i) eta_i, M = H_1 ... H_(n+1).

    Parameters
    ----------
    local : LocalPOE
        H of shape (n + 1, 4, 4), twists (n, 6).
    **meta
        As for :func:`from_tool`.

    Returns
    -------
    POEModel
    """
    expect(local, LocalPOE, "from_local")
    F = np.eye(4)
    xi = np.empty_like(local.twists)
    for i in range(local.twists.shape[0]):
        F = F @ local.H[i]
        xi[i] = lie.adjoint_apply(F, local.twists[i])
    M = F @ local.H[-1]
    return POEModel(xi, M, local.types, local.names, **meta)


def to_local(model: POEModel, frames: np.ndarray) -> LocalPOE:
    """The local form of a base-form model, with joint i's frame at ``frames[i]``.

    With the D-H frames of :func:`poe2dh.conversion.joint_frames` (z along each
    axis), eta_i = s_i (e_z, h_i e_z) or s_i (0, e_z): the canonical local form.

    Parameters
    ----------
    model : POEModel
    frames : array-like, shape (n, 4, 4)
        Each joint's frame in the base frame at q = 0.

    Returns
    -------
    LocalPOE
        H shape (n + 1, 4, 4), twists shape (n, 6).
    """
    expect(model, POEModel, "to_local")
    frames = np.asarray(frames, dtype=float)
    n = model.n
    if frames.shape != (n, 4, 4):
        raise ModelError(f"to_local: frames must have shape ({n}, 4, 4), got {frames.shape}")
    H = np.empty((n + 1, 4, 4))
    eta = lie.adjoint_apply(lie.inv(frames), model.twists)
    prev = np.eye(4)
    for i in range(n):
        H[i] = lie.inv(prev) @ frames[i]
        prev = frames[i]
    H[n] = lie.inv(prev) @ model.M
    return LocalPOE(H, eta, model.types, model.names)
