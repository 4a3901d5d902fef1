"""POE model files: the seed's 6 x (n+1) matrix (.txt/.csv) and POE JSON (``poe2dh/poe/v1``).

Matrix: one column per twist, rows w (1-3) then v (4-6); columns 1..n the
joint twists (unnormalised, base frame), column n+1 the tool twist log(M).
Whitespace- or comma-separated; ``#`` starts a comment.  A bare matrix does
not say whether its twists are in the base or the tool frame, nor its length
unit, so every matrix poe2dh writes states both in header comments,
``# form: base`` (or ``tool``) and ``# length_unit: mm``; a file without a
``# form:`` line is base form.
"""

from __future__ import annotations

import json
import math
import re

import numpy as np

from . import lie
from .errors import InputError, ModelError
from .joints import TYPE_FROM_NAME, TYPE_NAMES, infer_type, parse_types
from .poe import LocalPOE, POEModel, ToolPOE, from_local, from_tool, length_scale, to_local, to_tool

POE_SCHEMA = "poe2dh/poe/v1"
FORMS = ("base", "tool", "local")


# One header line each; [ \t]* (not \s*) so an empty value never takes the next line's text.
UNIT_COMMENT = re.compile(r"^[ \t]*#[ \t]*length_unit[ \t]*[:=][ \t]*(\S*)", re.MULTILINE)
FORM_COMMENT = re.compile(r"^[ \t]*#[ \t]*form[ \t]*[:=][ \t]*(\S*)", re.MULTILINE)
#: Forms a 6 x (n+1) matrix can hold (the local form needs a frame per joint).
MATRIX_FORMS = ("base", "tool")


def matrix_unit(text: str) -> str:
    """The length unit a matrix file declares in a '# length_unit: mm' comment, or ''."""
    m = UNIT_COMMENT.search(text)
    return m.group(1) if m else ""


def matrix_form(text: str, where: str = "POE matrix") -> str:
    """The form a matrix file declares in a '# form: base|tool' comment; 'base' without one."""
    m = FORM_COMMENT.search(text)
    if m is None:
        return "base"
    form = m.group(1).lower()
    if form not in MATRIX_FORMS:
        raise InputError(f"{where}: '# form: {m.group(1)}' (a POE matrix is base or tool form)")
    return form


def parse_matrix(text: str, where: str) -> np.ndarray:
    """Text of a 6 x (n+1) matrix -> float array; InputError naming the line on anything else."""
    rows = []
    for lineno, line in enumerate(text.splitlines(), 1):
        line = line.split("#", 1)[0].replace(",", " ").strip()
        if not line:
            continue
        try:
            rows.append([float(tok) for tok in line.split()])
        except ValueError:
            bad = next(t for t in line.split() if not _is_float(t))
            raise InputError(f"{where}:{lineno}: not a number: {bad!r}") from None
    if not rows:
        raise InputError(f"{where}: no matrix found (expected 6 rows of n+1 numbers)")
    widths = {len(r) for r in rows}
    if len(widths) != 1:
        raise InputError(f"{where}: rows have different lengths {sorted(widths)}")
    A = np.array(rows)
    if A.shape[0] != 6 or A.shape[1] < 2:
        raise InputError(f"{where}: expected a 6 x (n+1) matrix with n >= 1, got {A.shape[0]} x {A.shape[1]}")
    if not np.all(np.isfinite(A)):
        r, c = np.argwhere(~np.isfinite(A))[0]
        raise InputError(f"{where}: entry at row {r + 1}, column {c + 1} is {A[r, c]}")
    return A


def _is_float(tok: str) -> bool:
    try:
        float(tok)
        return True
    except ValueError:
        return False


def model_from_matrix(A: np.ndarray, types: str | None, where: str, unit: str = "", robot: str = "",
                      form: str = "base") -> POEModel:
    """6 x (n+1) matrix of the given form (base, tool) -> base-form POEModel; types declared ('RRPH..') or inferred."""
    if form not in MATRIX_FORMS:
        raise InputError(f"{where}: unknown POE matrix form {form!r} (expected base or tool)")
    twists = A[:, :-1].T.copy()
    M = lie.exp(A[:, -1])
    n = twists.shape[0]
    for i in range(n):
        if not np.any(twists[i]):
            raise ModelError(f"{where}: joint {i + 1} has a zero twist")
    base = twists if form == "base" else lie.adjoint_apply(M[None], twists)  # xi_i = Ad(M) B_i
    if types:
        ty = parse_types(types, n)
    else:
        probe = POEModel(base, M, ("R",) * n)  # R: only for the length scale
        L = length_scale(probe)
        ty = tuple(infer_type(x, L) for x in base)
    try:
        if form == "tool":
            model = from_tool(ToolPOE(twists, M, ty), robot=robot, length_unit=unit)
        else:
            model = POEModel(twists, M, ty, robot=robot, length_unit=unit)
    except ModelError as e:
        raise ModelError(f"{where}: {e}") from None
    return _stash(model, ("matrix", form), np.array(A, dtype=float))


def as_read(model, key):
    """What a reader stored of the file it built this model from (None for a model made otherwise).

    A file stores what the model is computed from in its own form (log M,
    Ad(M^-1) xi, local frames), and the model recomputes those in the last
    digits (exp(log M) != M, Ad(M) Ad(M^-1) != I in float64, a random walk
    that never settles), so a writer asked for the form it was read in writes
    the numbers read.  The stash lives on the model instance only: a model
    derived from it (dataclasses.replace, a new POEModel) has none.
    """
    stash = getattr(model, "_as_read", None)
    return None if stash is None else stash.get(key)


def _stash(model, key, value):
    object.__setattr__(model, "_as_read", {key: value})
    return model


def matrix_text(model: POEModel, form: str = "base") -> str:
    """Base-form model -> the seed's matrix in the given form (base, tool), full precision, one row per line.

    Header comments state the form and the length unit (empty when the model has none); a model
    read from a matrix of this form is written with the numbers read (a second read and write is
    byte-identical).
    """
    return _matrix_text(model, form)


def _matrix_text(model: POEModel, form: str) -> str:
    if form not in MATRIX_FORMS:
        raise InputError(f"a POE matrix holds base or tool form, not {form!r} (the local form needs a frame "
                         "per joint)")
    A = as_read(model, ("matrix", form))
    if A is None:
        m = model if form == "base" else to_tool(model)
        A = np.column_stack([m.twists.T, lie.log(m.M)])
    n = model.n
    unit = " ".join(str(model.length_unit).split())  # one token: the header is one line
    head = [f"# POE model, 6 x {n + 1}: columns 1..{n} the joint twists, column {n + 1} the tool twist log(M); "
            "rows w (1-3) then v (4-6)",
            f"# form: {form}",
            f"# length_unit: {unit}" if unit else "# length_unit:"]
    return "\n".join(head + [" ".join(_num(x) for x in row) for row in A]) + "\n"


def _num(x: float) -> str:
    return repr(float(x) + 0.0)


def _mat(T: np.ndarray) -> list:
    return [[float(x) + 0.0 for x in row] for row in np.asarray(T)]


def _vec(x: np.ndarray) -> list:
    return [float(v) + 0.0 for v in x]


def poe_json_text(model: POEModel, form: str = "base") -> str:
    """Base-form model -> POE JSON text in the given form (see :func:`poe_to_json_dict`)."""
    return dumps(poe_to_json_dict(model, form))


def poe_to_json_dict(model: POEModel, form: str = "base") -> dict:
    """Base-form model -> POE JSON document in the given form."""
    doc = {"schema": POE_SCHEMA, "robot": model.robot, "base_link": model.base_link,
           "tip_link": model.tip_link, "length_unit": model.length_unit, "form": form}
    if form == "base":
        doc["joints"] = [{"name": n, "type": TYPE_NAMES[t], "twist": _vec(x)}
                         for n, t, x in zip(model.names, model.types, model.twists)]
        doc["tool"] = {"pose": _mat(model.M)}
    elif form == "tool":
        tm = as_read(model, ("json", "tool")) or to_tool(model)
        doc["joints"] = [{"name": n, "type": TYPE_NAMES[t], "twist": _vec(x)}
                         for n, t, x in zip(tm.names, tm.types, tm.twists)]
        doc["tool"] = {"pose": _mat(tm.M)}
    elif form == "local":
        lm = as_read(model, ("json", "local")) or to_local(model)
        doc["joints"] = [{"name": n, "type": TYPE_NAMES[t], "origin": _mat(H), "twist": _vec(x)}
                         for n, t, H, x in zip(lm.names, lm.types, lm.H[:-1], lm.twists)]
        doc["tool"] = {"origin": _mat(lm.H[-1])}
    else:
        raise InputError(f"unknown POE form {form!r} (expected base, tool or local)")
    return doc


def _field(obj, key, where, kind=None):
    if not isinstance(obj, dict) or key not in obj:
        raise InputError(f"{where}: missing field {key!r}")
    val = obj[key]
    if kind is not None and not isinstance(val, kind):
        raise InputError(f"{where}: field {key!r} must be {kind.__name__ if isinstance(kind, type) else 'a ' + kind[0].__name__}")
    return val


def _is_number_tree(val) -> bool:
    if isinstance(val, list):
        return all(_is_number_tree(v) for v in val)
    return isinstance(val, (int, float)) and not isinstance(val, bool)


def _numbers(val, shape, where) -> np.ndarray:
    """JSON numbers (not strings, not booleans) of the given shape, finite."""
    if not _is_number_tree(val):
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
    return val


def poe_from_json_dict(doc: dict, where: str) -> POEModel:
    """POE JSON document (any form) -> base-form POEModel."""
    if not isinstance(doc, dict):
        raise InputError(f"{where}: top level must be a JSON object")
    schema = _field(doc, "schema", where, str)
    if schema != POE_SCHEMA:
        raise InputError(f"{where}: unknown schema {schema!r} (expected {POE_SCHEMA!r})")
    form = doc.get("form", "base")
    if form not in FORMS:
        raise InputError(f"{where}: unknown form {form!r} (expected base, tool or local)")
    joints = _field(doc, "joints", where, list)
    if not joints:
        raise InputError(f"{where}: 'joints' is empty")
    names, types, twists, origins = [], [], [], []
    for i, j in enumerate(joints):
        jw = f"{where}: joints[{i}]"
        _field(j, "name", jw, str)
        names.append(text_field(j, "name", jw, ""))
        tname = _field(j, "type", jw, str)
        if tname not in TYPE_FROM_NAME:
            raise InputError(f"{jw}: unknown type {tname!r} (expected revolute, prismatic or helical)")
        types.append(TYPE_FROM_NAME[tname])
        twists.append(_numbers(_field(j, "twist", jw), (6,), f"{jw}.twist"))
        if form == "local":
            origins.append(_numbers(_field(j, "origin", jw), (4, 4), f"{jw}.origin"))
    tool = _field(doc, "tool", where, dict)
    meta = dict(robot=text_field(doc, "robot", where, ""), base_link=text_field(doc, "base_link", where, "base"),
                tip_link=text_field(doc, "tip_link", where, "tool"),
                length_unit=text_field(doc, "length_unit", where, ""))
    try:
        if form == "local":
            origins.append(_numbers(_field(tool, "origin", f"{where}: tool"), (4, 4), f"{where}: tool.origin"))
            lm = LocalPOE(np.array(origins), np.array(twists), tuple(types), tuple(names))
            return _stash(from_local(lm, **meta), ("json", "local"), lm)
        if "pose" in tool:
            M = _numbers(tool["pose"], (4, 4), f"{where}: tool.pose")
        elif "twist" in tool:
            M = lie.exp(_numbers(tool["twist"], (6,), f"{where}: tool.twist"))
        else:
            raise InputError(f"{where}: tool needs 'pose' (4x4) or 'twist' (log of the pose)")
        if form == "tool":
            tm = ToolPOE(np.array(twists), M, tuple(types), tuple(names))
            return _stash(from_tool(tm, **meta), ("json", "tool"), tm)
        return POEModel(np.array(twists), M, tuple(types), tuple(names), **meta)
    except ModelError as e:
        raise ModelError(f"{where}: {e}") from None


def dumps(doc: dict) -> str:
    """JSON text with full float64 precision (Python's repr round-trips)."""
    def check(x):
        if isinstance(x, float) and not math.isfinite(x):
            raise InputError("refusing to write NaN/inf to JSON")
    _walk(doc, check)
    return json.dumps(doc, indent=2) + "\n"


def _walk(x, f):
    if isinstance(x, dict):
        for v in x.values():
            _walk(v, f)
    elif isinstance(x, list):
        for v in x:
            _walk(v, f)
    else:
        f(x)
