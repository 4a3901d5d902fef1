"""D-H table as an aligned text table, the default output for people."""

from __future__ import annotations

from poe2dh.core.dh import DHModel, to_modified
from poe2dh.core.joints import HELICAL, PRISMATIC, TYPE_NAMES
from poe2dh.textio.escape import visible
from poe2dh.formats.table import FIELDS, ROW_FORM, field_units, field_value, table_rows


def _fmt(x: float, digits: int | None) -> str:
    x = float(x) + 0.0
    if digits is None:
        return repr(x)
    return f"{x:.{digits}g}"


def text_table(model: DHModel, convention: str = "standard", angle_unit: str = "rad",
               digits: int | None = 6) -> str:
    """Aligned table: header with robot, links, convention and units; base row, joint rows, tool row.

    Convention "hayati" takes a HayatiModel: a 'step' column says dh or hayati per row, and each row fills
    the columns of its step (theta d alpha a, or x y alpha beta).
    """
    if convention == "hayati":
        return _hayati_table(model, angle_unit, digits)
    m = model if convention == "standard" else to_modified(model)
    f = FIELDS[convention]
    lu = visible(model.length_unit) or "length"
    unit = {"theta": angle_unit, "alpha": angle_unit, "d": lu, "a": lu}
    cols = ["row", "name", "type", "variable"] + [f"{k} [{unit[k]}]" for k in f["joint"]] + \
        [f"pitch [{lu}/rad]", "scale"]
    body = []

    def vals(values, names):
        return {k: _fmt(field_value(v, k, angle_unit), digits) for k, v in zip(names, values)}

    b = vals(m.base, f["base"])
    body.append(["base", visible(model.base_link), "-", "-"] + [b.get(k, "-") for k in f["joint"]] + ["-", "-"])
    for i in range(m.n):
        t = m.types[i]
        var = {"R": "theta", "P": "d", "H": "theta, d"}[t]
        r = vals(m.joints[i], f["joint"])
        body.append([str(i + 1), visible(m.names[i]), TYPE_NAMES[t], var] + [r[k] for k in f["joint"]] +
                    [_fmt(m.pitch[i], digits) if t == HELICAL else "0" if t != PRISMATIC else "-",
                     _fmt(m.scale[i], digits)])
    tl = vals(m.tool, f["tool"])
    body.append(["tool", visible(model.tip_link), "-", "-"] + [tl.get(k, "-") for k in f["joint"]] + ["-", "-"])
    head = (f"# {visible(model.robot or 'robot')}: {visible(model.base_link)} -> {visible(model.tip_link)}, {m.n} joints, "
            f"{convention} D-H ({'Rx(alpha) Tx(a) Rz(theta) Tz(d) per row' if convention == 'modified' else 'Rz(theta) Tz(d) Rx(alpha) Tx(a) per row'}), "
            f"lengths in {lu}, angles in {angle_unit}; the joint variable moves the 'variable' column of its own row")
    return _aligned(head, cols, body, 4)


def _hayati_table(table, angle_unit: str, digits: int | None) -> str:
    fields = FIELDS["hayati"]["joint"]
    lu = visible(table.length_unit) or "length"
    unit = field_units(table, angle_unit)
    cols = ["row", "name", "type", "variable", "step"] + [f"{k} [{unit[k]}]" for k in fields] + \
        [f"pitch [{lu}/rad]", "scale"]
    body = []
    for r in table_rows(table, "hayati", angle_unit):
        cells = ["-" if r["values"][k] is None else _fmt(r["values"][k], digits) for k in fields]
        if r["kind"]:
            t = r["kind"]
            body.append([r["label"], visible(r["name"]), TYPE_NAMES[t], {"R": "theta", "P": "d", "H": "theta, d"}[t],
                         r["step"]] + cells + [_fmt(r["pitch"], digits) if t == HELICAL else "0" if t != PRISMATIC
                                               else "-", _fmt(r["scale"], digits)])
        else:
            body.append([r["label"], visible(r["name"]), "-", "-", r["step"] or "-"] + cells + ["-", "-"])
    head = (f"# {visible(table.robot or 'robot')}: {visible(table.base_link)} -> {visible(table.tip_link)}, "
            f"{table.n} joints, parallel-safe (hayati) table ({ROW_FORM['hayati']}), lengths in {lu}, angles in "
            f"{angle_unit}; the joint variable moves the 'variable' column of its own row (a hayati row has no theta or "
            "d: there the variable turns or slides along z just before the row's step)")
    return _aligned(head, cols, body, 5)


def _aligned(head: str, cols: list, body: list, text_columns: int) -> str:
    """Header line, column titles and rows padded to one width per column: the first text_columns
    (labels, names, types) left-aligned, the numbers right-aligned."""
    widths = [max(len(r[c]) for r in [cols] + body) for c in range(len(cols))]
    lines = [head, "  ".join(c.ljust(w) for c, w in zip(cols, widths)).rstrip()]
    for r in body:
        lines.append("  ".join(c.ljust(w) if k < text_columns else c.rjust(w)
                               for k, (c, w) in enumerate(zip(r, widths))).rstrip())
    return "\n".join(lines) + "\n"
