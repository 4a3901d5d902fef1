"""POE model as the 6 x (n+1) twist matrix (``.txt``/``.csv``): reader and writer."""

from __future__ import annotations

import re

import numpy as np

from poe2dh.core import lie
from poe2dh.core.joints import infer_type, parse_types
from poe2dh.core.poe import POEModel, ToolPOE, from_tool, length_scale, to_tool
from poe2dh.core.units import check_unit
from poe2dh.errors import InputError, ModelError
from poe2dh.textio import escape
from poe2dh.textio.files import is_number
from poe2dh.formats.poe_json import MATRIX_FORMS, as_read, keep_as_read
from poe2dh.formats.table import num_text

# One header line each; [ \t]* (not \s*) so an empty value never takes the next line's text.
UNIT_COMMENT = re.compile(r"^[ \t]*#[ \t]*length_unit[ \t]*[:=][ \t]*([^\r\n]*?)[ \t]*\r?$", re.MULTILINE)


def matrix_unit(text: str, where: str = "a POE matrix") -> str:
    """The length unit a matrix file declares in a '# length_unit: mm' comment, or ''; InputError if it is
    not a unit (core.units.check_unit)."""
    m = UNIT_COMMENT.search(text)
    return check_unit(m.group(1), f"{where}: '# length_unit:'") if m else ""


def parse_matrix(text: str, where: str) -> np.ndarray:
    """Text of a 6 x (n+1) matrix -> float array; InputError naming the line on anything else."""
    rows = []
    for lineno, line in enumerate(text.splitlines(), 1):
        line = line.split("#", 1)[0].replace(",", " ").strip()
        if not line:
            continue
        bad = next((t for t in line.split() if not is_number(t)), None)
        if bad is not None:
            raise InputError(f"{where}:{lineno}: not a number: {bad!r}")
        rows.append([float(tok) for tok in line.split()])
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
    return keep_as_read(model, ("matrix", form), np.array(A, dtype=float))


def matrix_text(model: POEModel, form: str = "base") -> str:
    """Base-form model -> the 6 x (n+1) POE matrix in the given form (base, tool), full precision, one row per line.

    Header comments state the form and the length unit (empty when the model has none); a model
    read from a matrix of this form is written with the numbers read (a second read and write is
    byte-identical).
    """
    if form not in MATRIX_FORMS:
        raise InputError(f"a POE matrix holds base or tool form, not {form!r} (the local form needs a frame "
                         "per joint)")
    A = as_read(model, ("matrix", form))
    if A is None:
        m = model if form == "base" else to_tool(model)
        A = np.column_stack([m.twists.T, lie.log(m.M)])
    n = model.n
    unit = escape.visible(model.length_unit)  # the header is one line
    head = [f"# POE model, 6 x {n + 1}: columns 1..{n} the joint twists, column {n + 1} the tool twist log(M); "
            "rows w (1-3) then v (4-6)",
            f"# form: {form}",
            f"# length_unit: {unit}" if unit else "# length_unit:"]
    return "\n".join(head + [" ".join(num_text(x, None) for x in row) for row in A]) + "\n"
