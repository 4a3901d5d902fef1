"""The fields of poe2dh's own JSON and YAML documents (a POE model, a D-H table): present, typed, bounded, finite.

What a parsed document may hold is checked here, field by field, with messages naming the file and the
field; the parse itself (strict JSON, YAML without aliases) is :mod:`poe2dh.textio.files`'s and
:mod:`poe2dh.formats.dh_yaml`'s.
"""

from __future__ import annotations

import numpy as np

from poe2dh.core.units import check_unit
from poe2dh.errors import InputError
from poe2dh.textio.encoding import check_text

__all__ = ["field", "is_number_tree", "numbers", "text_field"]


def field(obj, key, where, kind=None):
    """obj[key], InputError naming where if obj is no object, lacks key, or its value is not of kind."""
    if not isinstance(obj, dict) or key not in obj:
        raise InputError(f"{where}: missing field {key!r}")
    val = obj[key]
    if kind is not None and not isinstance(val, kind):
        raise InputError(f"{where}: field {key!r} must be {kind.__name__ if isinstance(kind, type) else 'a ' + kind[0].__name__}")
    return val


def is_number_tree(val) -> bool:
    """True for a JSON number or nested lists of them (not a string, not a boolean)."""
    if isinstance(val, list):
        return all(is_number_tree(v) for v in val)
    return isinstance(val, (int, float)) and not isinstance(val, bool)


def numbers(val, shape, where) -> np.ndarray:
    """JSON numbers (not strings, not booleans) of the given shape, finite."""
    if not is_number_tree(val):
        raise InputError(f"{where}: expected numbers of shape {shape} (strings and booleans are not numbers)")
    try:
        arr = np.array(val, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{where}: expected numbers of shape {shape}") from None
    if arr.shape != shape:
        raise InputError(f"{where}: expected shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{where}: NaN or inf")
    return arr


def text_field(doc, key, where, default: str) -> str:
    """An optional string field (robot, link, unit or joint name): a string of at most 256 characters."""
    if not isinstance(doc, dict) or key not in doc:
        return default
    val = doc[key]
    if not isinstance(val, str):
        raise InputError(f"{where}: field {key!r} must be a string")
    if len(val) > 256:
        raise InputError(f"{where}: field {key!r} is {len(val)} characters long (at most 256)")
    check_text(val, f"{where}: field {key!r}")
    if key == "length_unit":
        check_unit(val, f"{where}: field 'length_unit'")
    return val
