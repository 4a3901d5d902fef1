"""Joint types and twist normalisation (xi = scale * xibar).

A joint twist is ``xi = s * xibar``: for R and H ``|wbar| = 1``, for P
``wbar = 0, |vbar| = 1``; ``s > 0`` is the scale and ``h = wbar . vbar`` the
pitch (length per radian).
"""

from __future__ import annotations

import math

import numpy as np

from poe2dh.errors import ModelError


EPS = float(np.finfo(float).eps)


#: Types in the one-letter form the models use.
REVOLUTE, PRISMATIC, HELICAL = "R", "P", "H"


TYPES = (REVOLUTE, PRISMATIC, HELICAL)


#: Names used in JSON files and reports.
TYPE_NAMES = {REVOLUTE: "revolute", PRISMATIC: "prismatic", HELICAL: "helical"}


TYPE_FROM_NAME = {v: k for k, v in TYPE_NAMES.items()}


#: Rounding, relative to the model's length scale (or in radians): 1024 eps
#: (2.3e-13).  A 12-joint chain of composed float64 transforms accumulates
#: a few tens of eps; this is comfortably above that and far below any
#: geometry a designer means.
ROUNDING = 1024 * EPS

#: Model numbers beyond this magnitude are refused: norms, products and FK of a model square its
#: lengths (1e154 squared is already inf), and no robot is 1e100 of any unit across.
MAX_MAGNITUDE = 1e100


def as_tuple(x, label: str) -> tuple:
    """Joint types or names as a tuple: a string (one letter per joint), a list or tuple, or None; ModelError otherwise."""
    if x is None:
        return ()
    if not isinstance(x, (str, list, tuple)):
        raise ModelError(f"{label}: expected a string, list or tuple, got {type(x).__name__}")
    return tuple(x)


def check_text_fields(m, label: str) -> None:
    """A model's robot, base_link, tip_link and length_unit must be strings."""
    for k in ("robot", "base_link", "tip_link", "length_unit"):
        if not isinstance(getattr(m, k), str):
            raise ModelError(f"{label}: {k} must be a string, got {type(getattr(m, k)).__name__}")


def as_floats(x, label: str) -> np.ndarray:
    """x as a float array, every entry finite and at most MAX_MAGNITUDE in size; ModelError naming label.

    Only real numbers are numbers: complex values (numpy would drop their imaginary part with a warning),
    strings ('1.5' would be parsed) and booleans (True would be 1) are refused."""
    only_real_numbers(x, label)
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise ModelError(f"{label}: expected numbers, got {type(x).__name__}") from None
    if not np.all(np.isfinite(a)):
        raise ModelError(f"{label}: NaN or inf entries")
    if a.size and np.abs(a).max() > MAX_MAGNITUDE:
        raise ModelError(f"{label}: a number of size {np.abs(a).max():.3g}, beyond the {MAX_MAGNITUDE:g} poe2dh accepts")
    return a


def only_real_numbers(x, label: str, error=ModelError) -> None:
    """error naming label if x (an array, or nested lists and tuples) holds anything but real numbers:
    booleans, strings, complex numbers, None or other objects (numpy would coerce or drop them)."""
    bad = _first_not_real(x)
    if bad is not _REAL:
        what = ("booleans" if isinstance(bad, (bool, np.bool_)) else "complex numbers"
                if isinstance(bad, (complex, np.complexfloating)) else "strings" if isinstance(bad, (str, bytes))
                else "None" if bad is None else f"{type(bad).__name__} values")
        raise error(f"{label}: expected real numbers, got {what}")


_REAL = object()


def _first_not_real(x):
    """The first entry of x that is not a real number (_REAL if there is none); arrays by their dtype."""
    stack = [x]
    while stack:
        v = stack.pop()
        if isinstance(v, np.ndarray):
            if v.dtype.kind in "fiu":
                continue
            if v.dtype.kind != "O":
                return v.dtype.type(0) if v.size == 0 or v.dtype.kind in "bcUS" else v.ravel()[0]
            stack.extend(v.ravel().tolist())
        elif isinstance(v, (list, tuple)):
            stack.extend(v)
        elif isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
            return v
    return _REAL


#: A scale within this of 1 is exactly 1 (16 eps = 3.6e-15).  A URDF axis is
#: a unit vector, but its norm after the chain's float64 rotations
#: (|R_1 ... R_k a|) is 1 within a few eps: 0 to 2.5 eps measured over every
#: chain of example-robot-data, composed through up to ~15 transforms.  No
#: joint scale a model means (a gear ratio, a calibrated correction, known to
#: 1e-6 at best) is that close to 1 without being 1.
SCALE_SNAP = 16 * EPS


def exact_scale(s):
    """Scale(s) with values within SCALE_SNAP of 1 set to exactly 1.0 (float in, float out; arrays too)."""
    if np.ndim(s) == 0:
        s = float(s)
        return 1.0 if abs(s - 1.0) <= SCALE_SNAP else s
    s = np.asarray(s, dtype=float)
    return np.where(np.abs(s - 1.0) <= SCALE_SNAP, 1.0, s)


def parse_types(spec: str, n: int, where: str = "--types") -> tuple[str, ...]:
    """'RRPH...' (case-insensitive, commas/spaces ignored) -> tuple of n one-letter types."""
    letters = [c.upper() for c in spec if c not in ", "]
    bad = [c for c in letters if c not in TYPES]
    if bad:
        raise ModelError(f"{where}: unknown joint type {bad[0]!r} (expected R, P or H)")
    if len(letters) != n:
        raise ModelError(f"{where}: {len(letters)} joint types given for {n} joints")
    return tuple(letters)


def infer_type(xi: np.ndarray, length_scale: float) -> str:
    """Type of a twist: P when w = 0, H when the pitch is beyond rounding, else R."""
    w, v = xi[:3], xi[3:]
    nw, nv = math.hypot(*w), math.hypot(*v)  # no underflow of |w|^2 for a tiny scale
    if nw == 0.0 or nw * length_scale <= ROUNDING * nv:
        return PRISMATIC
    h = float((w / nw) @ (v / nw))
    return HELICAL if abs(h) > ROUNDING * (length_scale + nv / nw) else REVOLUTE


def normalise(xi: np.ndarray, jtype: str, length_scale: float, label: str = "joint"):
    """Twist (6,) of a declared type -> (xibar (6,), scale, pitch); a scale within SCALE_SNAP of 1 is 1.0.

    A revolute twist whose pitch is within rounding has it projected out, so
    the D-H model (which has no pitch for R) is exact; a larger pitch is an
    error, since silently dropping it would change the robot.
    """
    row = [float(x) for x in np.asarray(xi, dtype=float).reshape(6)]
    xb, s, h = normalise_row(row, jtype, length_scale, label)
    return np.array(xb), s, h


def normalise_row(xi, jtype: str, length_scale: float, label: str = "joint"):
    """:func:`normalise` on six Python floats -> (xibar as a 6-tuple of floats, scale, pitch).

    Plain float arithmetic: a per-joint loop pays microseconds for each numpy
    call on a 3-vector, and this runs once per joint of every conversion.
    """
    w0, w1, w2, v0, v1, v2 = xi
    if not all(map(math.isfinite, xi)):
        raise ModelError(f"{label}: twist has NaN or inf entries")
    # hypot, not sqrt of a sum of squares: |w| ~ 1e-160 squares to a subnormal and the pitch w.v/|w|^2
    # comes out wrong (1e-5 relative at 1e-160, w = 0 claimed at 1e-300)
    nw = math.hypot(w0, w1, w2)
    nv = math.hypot(v0, v1, v2)
    if jtype == PRISMATIC:
        if nv == 0.0:
            raise ModelError(f"{label}: prismatic twist has zero translation (v = 0)")
        if nw * length_scale > ROUNDING * nv:
            raise ModelError(f"{label}: declared prismatic but its twist rotates (|w| = {nw:.3g})")
        return (0.0, 0.0, 0.0, v0 / nv, v1 / nv, v2 / nv), (1.0 if abs(nv - 1.0) <= SCALE_SNAP else nv), 0.0
    if jtype not in (REVOLUTE, HELICAL):
        raise ModelError(f"{label}: unknown joint type {jtype!r} (expected R, P or H)")
    if nw == 0.0:
        raise ModelError(f"{label}: declared {TYPE_NAMES[jtype]} but its twist has w = 0")
    if nv > MAX_MAGNITUDE * nw:  # |v| / |w| is the axis' distance from the origin (plus the pitch)
        raise ModelError(f"{label}: |v| / |w| = {nv:.3g} / {nw:.3g} puts the axis beyond the "
                         f"{MAX_MAGNITUDE:g} length units poe2dh accepts")
    w0, w1, w2, v0, v1, v2 = w0 / nw, w1 / nw, w2 / nw, v0 / nw, v1 / nw, v2 / nw
    h = w0 * v0 + w1 * v1 + w2 * v2
    if jtype == REVOLUTE:
        if abs(h) > ROUNDING * (length_scale + math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)):
            raise ModelError(
                f"{label}: declared revolute but its twist has pitch {h:.6g} per rad "
                "(w.v/|w|^2); declare it H (helical) or correct the twist"
            )
        v0, v1, v2 = v0 - h * w0, v1 - h * w1, v2 - h * w2
        h = 0.0
    return (w0, w1, w2, v0, v1, v2), (1.0 if abs(nw - 1.0) <= SCALE_SNAP else nw), h


def unit_twist(jtype: str, pitch: float = 0.0) -> np.ndarray:
    """The joint's twist in its own D-H frame: (e_z, h e_z) for R/H, (0, e_z) for P."""
    if jtype == PRISMATIC:
        return np.array([0.0, 0, 0, 0, 0, 1])
    return np.array([0.0, 0, 1, 0, 0, pitch if jtype == HELICAL else 0.0])
