"""Length units: the one table of their size in metres, and rescaling a model to another unit.

A plain dictionary, not a units library: a robot model has one length unit,
the conversions are exact decimal factors, and the unit is written back as
the same short token it was read as.
"""

from __future__ import annotations

import re
from dataclasses import replace

import numpy as np

from poe2dh.core.joints import PRISMATIC
from poe2dh.errors import InputError

__all__ = ['METRES_PER', 'MAX_UNIT_LENGTH', 'check_unit', 'length_factor', 'scale_dh', 'scale_poe']


#: Every length unit poe2dh converts: its size in metres.
METRES_PER = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "dm": 1e-1, "km": 1e3, "um": 1e-6, "µm": 1e-6,
              "in": 0.0254, "ft": 0.3048}


#: Longest length unit poe2dh keeps (a unit is a token such as "mm", or a short word).
MAX_UNIT_LENGTH = 32

#: A unit other than METRES_PER's is plain text: letters, digits, inner spaces and . / ^ * ( ) - +.
#: A unit is written into every output's header, comments and column titles: it must not hold a line
#: break, a control or formatting character, a quote, a comment marker or a markup character.
_UNIT_TEXT = re.compile(r"(?:[^\W_]|[./^*()+-])(?:(?:[^\W_]|[ ./^*()+-])*(?:[^\W_]|[./^*()+-]))?\Z")


def check_unit(unit, where: str) -> str:
    """unit if it is a length unit poe2dh keeps ('' for none): a METRES_PER token, or at most MAX_UNIT_LENGTH
    characters of plain text (_UNIT_TEXT); InputError naming where otherwise."""
    if not isinstance(unit, str):
        raise InputError(f"{where}: the length unit must be a string, got {type(unit).__name__}")
    if unit == "" or unit in METRES_PER:
        return unit
    shown = repr(unit[:40]) + ("..." if len(unit) > 40 else "")  # repr: every non-printable escaped
    if len(unit) > MAX_UNIT_LENGTH:
        raise InputError(f"{where}: length unit {shown} is {len(unit)} characters long (at most {MAX_UNIT_LENGTH})")
    if not _UNIT_TEXT.match(unit):
        raise InputError(f"{where}: length unit {shown} is not a unit: a unit is one of "
                         f"{', '.join(sorted(METRES_PER))}, or letters, digits, inner spaces and . / ^ * ( ) - +")
    return unit


def length_factor(src: str, dst: str, where: str = "") -> float:
    """The factor k with (length in dst) = k * (length in src); 1 when the units are equal."""
    if src == dst:
        return 1.0
    at = f"{where}: " if where else ""
    if not src:
        raise InputError(f"{at}the lengths have no stated unit, so they cannot be converted to {dst!r}; "
                         "pass --unit to state it")
    for u in (src, dst):
        if u not in METRES_PER:
            raise InputError(f"{at}unknown length unit {u!r} (known: {', '.join(sorted(METRES_PER))})")
    return METRES_PER[src] / METRES_PER[dst]


def scale_poe(model, k: float, unit: str):
    """The same robot with lengths multiplied by k (v of every twist, M's translation), in unit."""
    if k == 1.0:
        return replace(model, length_unit=unit)
    tw = model.twists.copy()
    tw[:, 3:] *= k
    M = model.M.copy()
    M[:3, 3] *= k
    return replace(model, twists=tw, M=M, length_unit=unit)


def scale_dh(model, k: float, unit: str):
    """The same D-H (or hayati) table with every length multiplied by k: d, a (base, rows, tool), pitches,
    prismatic limits."""
    if k == 1.0:
        return replace(model, length_unit=unit)
    joints = model.joints.copy()
    base, tool = model.base.copy(), model.tool.copy()
    kinds = getattr(model, "kinds", None)
    if kinds is not None:  # a hayati table: a dh row's lengths are d and a, a hayati row's x and y; tool theta, d
        for row, kind in zip([base, *joints], kinds):
            row[[1, 3] if kind == "dh" else [0, 1]] *= k
        tool[1] *= k
    elif base.shape == (4,):  # standard: base theta, d, alpha, a; tool theta, d
        joints[:, [1, 3]] *= k
        base[[1, 3]] *= k
        tool[1] *= k
    else:  # modified: base theta, d; tool alpha, a, theta, d
        joints[:, [1, 3]] *= k
        base[1] *= k
        tool[[1, 3]] *= k
    lim = {}
    if model.lower is not None:
        prismatic = np.array([t == PRISMATIC for t in model.types])
        lim = dict(lower=np.where(prismatic, model.lower * k, model.lower),
                   upper=np.where(prismatic, model.upper * k, model.upper))
    return replace(model, base=base, joints=joints, tool=tool, pitch=model.pitch * k, length_unit=unit, **lim)
