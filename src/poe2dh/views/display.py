"""How models show themselves in a terminal, a notebook and pandas: the renderers behind print(model).

Registered into :mod:`poe2dh.core.render` when :mod:`poe2dh.views` is imported, as any name of the package
face (``poe2dh.load``, ``poe2dh.POEModel``, ...) does on first use (the core cannot import a writer itself).  Per class: "text" (the aligned table, as ``convert --format text``),
"markdown" (the Markdown writer's table), "html" (the same table as HTML, for Jupyter) and "rows"
(one dict per step, keys as in the JSON document, for ``to_dataframe``).  Tables at 6 significant
digits, angles in rad; the exact numbers are in ``export(..., "json")``.
"""

from __future__ import annotations

import html

import numpy as np

from poe2dh.conversion.standard import error_bound
from poe2dh.core import render
from poe2dh.core.dh import to_standard
from poe2dh.core.hayati import PARAMETERS, TOOL_PARAMETERS
from poe2dh.core.hayati import rows as hayati_rows
from poe2dh.core.joints import TYPE_NAMES
from poe2dh.textio import escape
from poe2dh.formats.table import ROW_FORM, num_text, table_cells, to_dict
from poe2dh.formats.markdown import markdown_text
from poe2dh.formats.text import text_table

DIGITS = 6

TWIST = ("w_x", "w_y", "w_z", "v_x", "v_y", "v_z")


def _aligned(cols: list, body: list, left: int) -> list[str]:
    """Lines of a table: the first ``left`` columns flush left (names), the rest flush right (numbers)."""
    widths = [max(len(r[c]) for r in [cols] + body) for c in range(len(cols))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(cols, widths)).rstrip()]
    for r in body:
        lines.append("  ".join(c.ljust(w) if k < left else c.rjust(w)
                               for k, (c, w) in enumerate(zip(r, widths))).rstrip())
    return lines


def _markdown(caption: str, cols: list, body: list, left: int) -> str:
    lines = [caption, "", "| " + " | ".join(cols) + " |",
             "|" + "".join("---|" if k < left else "---:|" for k in range(len(cols)))]
    lines += ["| " + " | ".join(escape.markdown(c) for c in r) + " |" for r in body]
    return "\n".join(lines) + "\n"


def _html(caption: str, cols: list, body: list, left: int) -> str:
    def cell(tag, c, k):
        align = "left" if k < left else "right"
        return f'<{tag} style="text-align:{align}">{html.escape(str(c))}</{tag}>'

    head = "".join(cell("th", c, k) for k, c in enumerate(cols))
    rows = "".join("<tr>" + "".join(cell("td", c, k) for k, c in enumerate(r)) + "</tr>" for r in body)
    return (f"<table><caption style=\"text-align:left\">{html.escape(caption)}</caption>"
            f"<thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>")


def _caption(m, what: str) -> str:
    unit = m.length_unit or "unspecified units"
    return (f"{escape.visible(m.robot or 'robot')}: {escape.visible(m.base_link)} -> {escape.visible(m.tip_link)}, "
            f"{m.n} joints, {what}; lengths in {unit}, angles in rad")


# ----------------------------------------------------------------------------- D-H tables
def _dh_html(dh, convention: str) -> str:
    fields = {"standard": ("theta", "d", "alpha", "a"), "modified": ("alpha", "a", "theta", "d")}[convention]
    cols = ["row", "name", "type"] + list(fields)
    body = [[label, name, typ] + cells
            for label, name, typ, cells in table_cells(dh, convention, "rad", DIGITS, lambda i: f"q{i}", "-")]
    return _html(_caption(dh, f"{convention} D-H, row i = {ROW_FORM[convention]}"), cols, body, 3)


def _dh_rows(dh, convention: str) -> list[dict]:
    doc = to_dict(dh, convention)
    base = {"row": "base", "name": dh.base_link, "type": "fixed", **doc["base"]}
    joints = [{"row": str(i + 1), **j} for i, j in enumerate(doc["joints"])]
    tool = {"row": "tool", "name": dh.tip_link, "type": "fixed", **doc["tool"]}
    return [base, *joints, tool]


# ----------------------------------------------------------------------------- parallel-safe table
def _hayati_body(t) -> tuple[list, list]:
    names = ("theta", "d", "alpha", "a", "x", "y", "beta")
    cols = ["row", "name", "type", "kind"] + list(names) + ["pitch", "scale"]
    body = []
    steps = [("base", t.base_link, "fixed", t.kinds[0], dict(zip(PARAMETERS[t.kinds[0]], t.base)), None)]
    for i in range(t.n):
        steps.append((str(i + 1), t.names[i], TYPE_NAMES[t.types[i]], t.kinds[i + 1],
                      dict(zip(PARAMETERS[t.kinds[i + 1]], t.joints[i])), i))
    steps.append(("tool", t.tip_link, "fixed", "tool", dict(zip(TOOL_PARAMETERS, t.tool)), None))
    for label, name, typ, kind, values, i in steps:
        extra = ["-", "-"] if i is None else [num_text(t.pitch[i], DIGITS), num_text(t.scale[i], DIGITS)]
        body.append([label, escape.visible(name), typ, kind] +
                    [num_text(values[k], DIGITS) if k in values else "-" for k in names] + extra)
    return cols, body


_HAYATI_FORM = "row = Rz(theta) Tz(d) Rx(alpha) Tx(a) (dh step) or Tx(x) Ty(y) Rx(alpha) Ry(beta) (hayati step)"


def _hayati_text(t) -> str:
    cols, body = _hayati_body(t)
    return "\n".join(["# " + _caption(t, "parallel-safe table, " + _HAYATI_FORM)] + _aligned(cols, body, 4)) + "\n"


def _hayati_rows(t) -> list[dict]:
    # The rows the table's writers and readers share (row: base, a joint name, tool).
    return hayati_rows(t)


# ----------------------------------------------------------------------------- POE model
_POE_FORM = "base form T(q) = exp([xi_1] q_1) ... exp([xi_n] q_n) M, twists xi = (w, v) in the base frame"


def _poe_body(m) -> tuple[list, list, list]:
    cols = ["joint", "name", "type", *TWIST]
    body = [[str(i + 1), escape.visible(m.names[i]), TYPE_NAMES[m.types[i]]] + [num_text(x, DIGITS) for x in m.twists[i]]
            for i in range(m.n)]
    M = [[num_text(x, DIGITS) for x in row] for row in np.asarray(m.M)[:3]]
    return cols, body, M


def _poe_text(m) -> str:
    cols, body, M = _poe_body(m)
    lines = ["# " + _caption(m, _POE_FORM)] + _aligned(cols, body, 3) + ["M (tool pose at q = 0):"]
    lines += ["  " + line for line in _aligned(["", "", "", ""], M, 0)[1:]]
    return "\n".join(lines) + "\n"


def _poe_markdown(m) -> str:
    cols, body, M = _poe_body(m)
    return _markdown(_caption(m, _POE_FORM), cols, body, 3) + "\nM (tool pose at q = 0):\n\n" + \
        "| | | | |\n|---:|---:|---:|---:|\n" + "".join("| " + " | ".join(r) + " |\n" for r in M)


def _poe_html(m) -> str:
    cols, body, M = _poe_body(m)
    return _html(_caption(m, _POE_FORM), cols, body, 3) + _html("M (tool pose at q = 0)", ["", "", "", ""], M, 0)


def _poe_rows(m) -> list[dict]:
    return [{"row": str(i + 1), "name": m.names[i], "type": TYPE_NAMES[m.types[i]],
             **{k: float(x) + 0.0 for k, x in zip(TWIST, m.twists[i])}} for i in range(m.n)]


# ----------------------------------------------------------------------------- conversion result
def _bound_line(conv) -> str:
    u = f" {conv.dh.length_unit}" if conv.dh.length_unit else ""
    b = error_bound(conv)
    return f"conversion error bound: {b:.3g}{u} ({b / conv.length_scale:.3g} of the length scale {conv.length_scale:.6g}{u})"


def _conversion_text(conv) -> str:
    lines = [text_table(conv.dh).rstrip("\n"), "# " + _bound_line(conv)]
    lines += [f"# warning: {escape.visible(w)}" for w in conv.warnings()]
    return "\n".join(lines) + "\n"


def register() -> None:
    """Fill the core's renderer table (idempotent)."""
    table = {
        "DHModel": dict(text=text_table, markdown=markdown_text, html=lambda m: _dh_html(m, "standard"),
                        rows=lambda m: _dh_rows(m, "standard")),
        "ModifiedDHModel": dict(text=lambda m: text_table(to_standard(m), "modified"),
                                markdown=lambda m: markdown_text(to_standard(m), "modified"),
                                html=lambda m: _dh_html(to_standard(m), "modified"),
                                rows=lambda m: _dh_rows(to_standard(m), "modified")),
        "HayatiModel": dict(text=_hayati_text, markdown=lambda t: _markdown(
            _caption(t, "parallel-safe table, " + _HAYATI_FORM), *_hayati_body(t), 4),
            html=lambda t: _html(_caption(t, "parallel-safe table, " + _HAYATI_FORM), *_hayati_body(t), 4),
            rows=_hayati_rows),
        "POEModel": dict(text=_poe_text, markdown=_poe_markdown, html=_poe_html, rows=_poe_rows),
        "Conversion": dict(text=_conversion_text, markdown=lambda c: markdown_text(c.dh) + "\n" + _bound_line(c) + "\n",
                           html=lambda c: _dh_html(c.dh, "standard") + f"<p>{html.escape(_bound_line(c))}</p>",
                           rows=lambda c: _dh_rows(c.dh, "standard")),
    }
    for cls, kinds in table.items():
        for kind, fn in kinds.items():
            render.register(cls, kind, fn)


register()
