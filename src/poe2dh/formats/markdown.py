"""D-H table as a Markdown table (writer)."""

from __future__ import annotations

from poe2dh.core.dh import DHModel
from poe2dh.textio import escape
from poe2dh.formats.table import FIELDS, ROW_FORM, field_units, q_units, table_cells

__all__ = ['markdown_text']


def markdown_text(model: DHModel, convention: str = "standard", angle_unit: str = "rad",
                  precision: int | None = 6) -> str:
    """GitHub-flavoured Markdown: a caption line (convention, units) and a table; variable cells read 'q1 + offset'.

    Convention "hayati" (a HayatiModel) adds a 'step' column (dh / hayati) and x, y, β columns.
    """
    sym = {"theta": "θ", "d": "d", "alpha": "α", "a": "a", "x": "x", "y": "y", "beta": "β"}
    fields = FIELDS[convention]["joint"]
    unit = field_units(model, angle_unit, lambda s: escape.markdown(s, False))
    form = ROW_FORM[convention].replace("theta", "θ").replace("alpha", "α").replace("beta", "β")
    step = ["step"] if convention == "hayati" else []

    def esc(s, code=True):
        return escape.markdown(s, code)

    lines = [f"**{esc(model.robot or 'robot', False)}** (`{esc(model.base_link)}` → `{esc(model.tip_link)}`), "
             f"{'parallel-safe (hayati)' if step else convention} D-H: row i = {form}; lengths in {esc(model.length_unit, False) or 'unspecified units'}, "
             f"angles in {angle_unit}; qi is joint i's variable "
             f"({q_units(model, angle_unit, lambda s: esc(s, False))}).", ""]
    lines.append("| row | name | type | " + " | ".join(step + [f"{sym[k]} [{unit[k]}]" for k in fields]) + " |")
    lines.append("|---|---|---|" + "---|" * len(step) + "---:|" * len(fields))
    for label, name, typ, cells in table_cells(model, convention, angle_unit, precision, lambda i: f"q{i}", "–"):
        lines.append(f"| {label} | `{esc(name)}` | {typ} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
