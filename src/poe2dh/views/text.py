"""Aligned text renderings of D-H tables and POE models, for people."""

from __future__ import annotations

import numpy as np

from poe2dh.core.joints import TYPE_NAMES
from poe2dh.conversion.standard import joint_frames
from poe2dh.core.poe import POEModel, to_local, to_tool
from poe2dh.textio.escape import visible


def _row(values, digits):
    return "  ".join(f"{float(x) + 0.0:>{digits + 8}.{digits}g}" for x in values)


def _matrix_lines(T, digits, indent="    "):
    return [indent + _row(r, digits) for r in np.asarray(T)[:3]]


def poe_text(model: POEModel, form: str = "base", digits: int = 10) -> str:
    """The model in base, tool or local form: one block per joint (type, twist (w, v)), then the tool."""
    lu = model.length_unit or "length"
    head = {"base": "base (space) form: T(q) = exp([xi_1] q_1) ... exp([xi_n] q_n) M, twists in the base frame",
            "tool": "tool (body) form: T(q) = M exp([B_1] q_1) ... exp([B_n] q_n), twists in the tool frame",
            "local": "local form: T(q) = H_1 exp([eta_1] q_1) ... H_n exp([eta_n] q_n) H_(n+1)"}[form]
    lines = [f"# {visible(model.robot or 'robot')}: {visible(model.base_link)} -> {visible(model.tip_link)}, {head}; "
             f"twist = (w [rad/unit q], v [{lu}/unit q])"]
    if form == "local":
        lm = to_local(model, joint_frames(model))
        for i in range(model.n):
            lines.append(f"H_{i + 1}:")
            lines += _matrix_lines(lm.H[i], digits)
            lines.append(f"joint {i + 1} {visible(model.names[i])} ({TYPE_NAMES[model.types[i]]}): eta = {_row(lm.twists[i], digits)}")
        lines.append(f"H_{model.n + 1} (tool):")
        lines += _matrix_lines(lm.H[-1], digits)
        return "\n".join(lines) + "\n"
    tw, M = (model.twists, model.M) if form == "base" else (to_tool(model).twists, model.M)
    for i in range(model.n):
        lines.append(f"joint {i + 1} {visible(model.names[i])} ({TYPE_NAMES[model.types[i]]}): xi = {_row(tw[i], digits)}")
    lines.append("M (tool pose at q = 0):")
    lines += _matrix_lines(M, digits)
    return "\n".join(lines) + "\n"
