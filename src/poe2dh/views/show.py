"""``poe2dh show``: one model in its three POE forms and its D-H table, side by side per joint.

Per joint, the six twist components are rows and the forms are columns:
base twist xi_i (base frame, q = 0), tool twist B_i = Ad(M^-1) xi_i (tool
frame), local twist eta_i (joint i's own frame, H_i given as xyz/rpy), and on
the right the joint's D-H row.  The local form is the URDF's own (joint
origins) when the input is a URDF, otherwise the one in the D-H frames.
"""

from __future__ import annotations

import numpy as np

from poe2dh.conversion.standard import poe_conversion, joint_frames
from poe2dh.core.joints import TYPE_NAMES
from poe2dh.core.poe import length_scale, to_local, to_tool
from poe2dh.textio.escape import visible
from poe2dh.formats.table import FIELDS, to_dict
from poe2dh.formats.text import text_table
from poe2dh.formats.urdf.reader import rpy_of

__all__ = ['show_text']


COMPONENTS = ("w_x", "w_y", "w_z", "v_x", "v_y", "v_z")


#: Twist components this small (w; v relative to the length scale) are shown as 0.
ZERO = 1e-13


def _f(x: float, digits: int) -> str:
    x = float(x) + 0.0
    s = f"{x:.{digits}g}"
    return "0" if float(s) == 0 else s


def _pose(T: np.ndarray, digits: int, unit: str) -> str:
    xyz = ", ".join(_f(v, digits) for v in T[:3, 3])
    rpy = ", ".join(_f(v, digits) for v in rpy_of(T[:3, :3]))
    return f"xyz = ({xyz}) {unit}, rpy = ({rpy}) rad"


def show_text(src, convention: str = "standard", angle_unit: str = "rad", digits: int = 6) -> str:
    """Readable rendering of an inputs.Source: per joint the three POE forms and the D-H row, then the D-H table."""
    model = src.model
    conv = poe_conversion(model, warn=False)  # its warnings go at the end of the text
    dh = conv.dh
    chain = getattr(src, "chain", None)
    local = chain.local if chain is not None else to_local(model, joint_frames(model))
    local_label = "D-H joint frames" if chain is None else "MJCF joint frames" if hasattr(chain, "mjcf_text") else \
        "SDFormat joint frames" if hasattr(chain, "sdf_text") else "URDF joint frames"
    tool = to_tool(model)
    doc = to_dict(dh, convention, angle_unit)
    f = FIELDS[convention]
    lu = model.length_unit or "length"
    unit = {"theta": angle_unit, "alpha": angle_unit, "d": lu, "a": lu}
    w = max(digits + 8, 12)
    L = length_scale(model)
    lines = [f"# {visible(model.robot or 'robot')}: {visible(model.base_link)} -> {visible(model.tip_link)}, {model.n} joints "
             f"({''.join(model.types)}), lengths in {lu}",
             "# twist = (w; v): w in rad per unit of q, v in length per unit of q; base and local at q = 0; "
             f"components within {ZERO:g} (x length scale for v) of zero shown as 0",
             "# T(q) = exp([xi_1] q_1) ... exp([xi_n] q_n) M = M exp([B_1] q_1) ... exp([B_n] q_n)"
             " = H_1 exp([eta_1] q_1) ... H_n exp([eta_n] q_n) H_(n+1)",
             f"# D-H rows: {convention} convention", ""]
    head = f"{'':6}{'base xi':>{w}}{'tool B':>{w}}{'local eta':>{w}}   | D-H row"
    for i in range(model.n):
        lines.append(f"joint {i + 1}  {visible(model.names[i])}  ({TYPE_NAMES[model.types[i]]}, scale {_f(dh.scale[i], digits)}"
                     + (f", pitch {_f(dh.pitch[i], digits)} {lu}/rad" if model.types[i] == "H" else "") + ")")
        lines.append(head)
        row = doc["joints"][i]
        dh_cells = [f"{k:<6} {_f(row[k], digits):>{w}} [{unit[k]}]" for k in f["joint"]]
        for c in range(6):
            # Rounding residue (1e-16 of a cos(pi/2)) printed as 0: the table is read by people.
            tol = ZERO * (1.0 if c < 3 else L)
            cells = "".join(f"{_f(0.0 if abs(x) <= tol else x, digits):>{w}}"
                            for x in (model.twists[i, c], tool.twists[i, c], local.twists[i, c]))
            right = dh_cells[c] if c < len(dh_cells) else ""
            lines.append(f"  {COMPONENTS[c]:<4}{cells}   | {right}".rstrip())
        lines.append(f"  local H_{i + 1} ({local_label}): {_pose(local.H[i], digits, lu)}")
        lines.append("")
    lines.append("tool")
    lines.append(f"  M (tool pose at q = 0, base and tool forms): {_pose(model.M, digits, lu)}")
    lines.append(f"  local H_{model.n + 1}: {_pose(local.H[-1], digits, lu)}")
    base_row = ", ".join(f"{k} {_f(doc['base'][k], digits)}" for k in f["base"])
    tool_row = ", ".join(f"{k} {_f(doc['tool'][k], digits)}" for k in f["tool"])
    lines.append(f"  D-H base row: {base_row}; tool row: {tool_row}")
    lines.append("")
    lines.append(text_table(dh, convention, angle_unit, digits).rstrip("\n"))
    for msg in conv.warnings():
        lines.append(f"warning: {visible(msg)}")
    return "\n".join(lines) + "\n"
