"""The interactive robot page: one self-contained HTML file, drawn by plotly's own offline bundle.

The page holds, inline: plotly.js (from the plotly Python package, extra 'plot'), the page
data as JSON, and this package's script (``static/viewer.js``), which computes every frame
from the table's elementary ops (:mod:`poe2dh.views.ops`) at the sliders' q.  Nothing is
fetched: the file works offline and makes no network request.  Model strings (robot, link,
joint names) travel only inside the JSON (escaped for a <script> element) and reach the
document as text.
"""

from __future__ import annotations

import html
import json
import warnings
from importlib import resources

import numpy as np

from poe2dh.errors import InputError
from poe2dh.views.ops import CONVENTIONS, chain_ops, frames

__all__ = ['robot_page', 'page_html', 'script_json', 'table_of']


#: Triad colours x, y, z (as the static plot) and the styles of the drawn chains.
TRIAD = ("#d62728", "#2ca02c", "#1f77b4")
STYLES = {
    "table": {"links": "#4d4d4d", "axes": "#7f7f7f", "triad": list(TRIAD)},
    "actual": {"links": "#4d4d4d", "axes": "#7f7f7f", "triad": list(TRIAD)},
    "nominal": {"links": "#b8a1d9", "axes": "#c9c0d9", "dash": "dash",
                "triad": ["rgba(214,39,40,0.35)", "rgba(44,160,44,0.35)", "rgba(31,119,180,0.35)"]},
}


_SCRIPT_ESCAPES = {"<": "\\u003c", ">": "\\u003e", "&": "\\u0026", "\u2028": "\\u2028", "\u2029": "\\u2029"}


def script_json(data) -> str:
    """JSON text safe inside a <script> element: <, >, & and the JavaScript line separators escaped.

    No name can then close the element (``</script>``), open a comment (``<!--``) or break a line of
    script; JSON.parse reads the escapes back as the same characters.  NaN and inf are refused
    (JSON has none): callers write None for an unbounded limit.
    """
    text = json.dumps(data, ensure_ascii=False, allow_nan=False, separators=(",", ":"))
    return "".join(_SCRIPT_ESCAPES.get(c, c) for c in text) if any(c in text for c in _SCRIPT_ESCAPES) else text


def _static(name: str) -> str:
    return resources.files("poe2dh.views").joinpath("static", name).read_text(encoding="utf-8")


def _plotly_js() -> str:
    try:
        from plotly.offline import get_plotlyjs
    except ImportError:
        raise InputError("an HTML page needs plotly: pip install 'poe2dh[plot]'") from None
    return get_plotlyjs()


def page_html(title: str, data: dict, body: str, scripts=("viewer.js",)) -> str:
    """The whole document: head (title, CSS), body markup, the data, plotly.js and our scripts, all inline."""
    parts = ["<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n",
             "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n",
             f"<title>{html.escape(title)}</title>\n<style>\n{_static('page.css')}</style>\n</head>\n<body>\n",
             body,
             # plotly.js before the data: at the same place in every page, so a browser's code cache
             # (kept per address and place) serves each page opened from the same address
             f"<script>{_plotly_js()}</script>\n",
             f"<script type=\"application/json\" id=\"page-data\">{script_json(data)}</script>\n"]
    parts += [f"<script>\n{_static(name)}</script>\n" for name in scripts]
    parts.append("</body>\n</html>\n")
    return "".join(parts)


VIEW_BODY = """<header><h1 id="title"></h1><p id="subtitle"></p></header>
<main>
<section id="view-panel"><div id="view"></div></section>
<section id="side">
<h2>Joints</h2><div id="sliders"></div>
<h2>Tool pose (4&times;4, base frame)</h2><pre id="tool-pose"></pre>
{extra_pose}<h2>Table</h2><table id="dh-table"></table>
<div id="verify"><h2>Verification</h2></div>
<div id="warnings-box"><h2>Conditioning</h2><ul class="notes" id="page-warnings"></ul></div>
<h2>Notes</h2><ul class="notes" id="page-notes"></ul>
</section>
</main>
"""


FOOTER = ("<footer>Drawn by poe2dh with plotly; every frame is computed in this page from the table "
          "above (hover a frame or a row to find the other; #q=... in the address sets the joints).</footer>\n")


def table_of(src, convention: str):
    """The table of a loaded source in a convention: standard or modified D-H, or the hayati table."""
    from poe2dh.core.dh import to_modified
    from poe2dh.io import convert, hayati_source

    if convention not in CONVENTIONS:
        raise InputError(f"unknown convention {convention!r} (expected {', '.join(CONVENTIONS)})")
    if convention == "hayati":
        return hayati_source(src)
    dh = convert(src, warn=False).dh
    return to_modified(dh) if convention == "modified" else dh


def _q0(q, n: int) -> list:
    q = np.zeros(n) if q is None else np.asarray(q, dtype=float)
    if q.shape != (n,) or not np.all(np.isfinite(q)):
        raise InputError(f"q needs {n} finite values (one per joint, in joint order)")
    return [float(x) for x in q]


def chain_data(table, convention: str, name: str, label: str, prefix: str) -> dict:
    """One drawn chain: its ops and joints (:func:`chain_ops`), a style and the labels of its frames."""
    data = chain_ops(table, convention)
    data.update(name=name, label=label, prefix=prefix, style=STYLES[name], visuals=[])
    return data


def _verify_data(report) -> dict:
    """verify's figures for the page: a checks.verify Report (read by its fields, views do not import checks)."""
    rows = [["standard D-H", report.dh.max_position_relative, report.dh.max_rotation]]
    if getattr(report, "hayati", None) is not None:
        rows.append(["hayati", report.hayati.max_position_relative, report.hayati.max_rotation])
    rows.append(["POE", report.poe.max_position_relative, report.poe.max_rotation])
    detail = (f"oracle: {report.oracle}; {report.samples} random configurations (seed {report.seed}); tolerance "
              f"{report.tolerance:g} x reach, reach {report.reach:.6g} {report.length_unit}".rstrip())
    tables = report.tables_line() if hasattr(report, "tables_line") else ""
    return {"ok": bool(report.ok), "summary": report.summary(), "rows": [[r[0], float(r[1]), float(r[2])] for r in rows],
            "detail": detail + (f"; {tables}" if tables else "")}


def _warnings_of(src, convention: str) -> list[str]:
    """The standard D-H table's conditioning notes (near-parallel axes), as convert reports them."""
    from poe2dh.io import convert

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        notes = list(convert(src, warn=False).warnings())
    if convention == "hayati" and notes:  # the hayati rows are regular there: say whose notes these are
        return [f"standard D-H table: {n}" for n in notes] + ["the hayati rows are regular at these axes"]
    return notes


def robot_page(src, convention: str = "standard", angles: str = "rad", q=None, packages: dict | None = None,
               verify=None, meshes: bool = True) -> str:
    """HTML text of the interactive page of a loaded source (poe2dh.io.load) in a convention.

    ``angles`` 'rad' or 'deg': the unit of the table's angles and of the revolute sliders; ``q``
    the configuration the page opens at, in those units (a ``#q=`` link overrides it);
    ``packages`` {NAME: DIR} for package:// meshes; ``verify`` a verify report whose figures the
    page shows; ``meshes`` False leaves the link meshes out.
    """
    from poe2dh.core.poe import length_scale

    if angles not in ("rad", "deg"):
        raise InputError(f"unknown angle unit {angles!r} (expected rad or deg)")
    table = table_of(src, convention)
    chain = chain_data(table, convention, "table", table.robot or "robot", convention[0].upper())
    notes = []
    if meshes:
        notes += _add_visuals(chain, src, packages)
    model = src.model
    robot = model.robot or "robot"
    names = {"standard": "standard D-H (Rz Tz Rx Tx per row)", "modified": "modified D-H (Craig: Rx Tx Rz Tz per row)",
             "hayati": "hayati (D-H rows, and Hayati steps where consecutive axes are near-parallel)"}
    data = {
        "title": f"{robot}: {convention} frames",
        "subtitle": f"{model.base_link} -> {model.tip_link}, {model.n} joints ({''.join(model.types)}); "
                    f"{names[convention]}; angles in {angles}"
                    + (f", lengths in {model.length_unit}" if model.length_unit else ""),
        "angle_unit": angles, "length_unit": model.length_unit, "reach": float(length_scale(model)),
        "q0": _q0(q, model.n), "chains": [chain], "notes": notes, "warnings": _warnings_of(src, convention),
        "verify": None if verify is None else _verify_data(verify),
    }
    body = VIEW_BODY.format(extra_pose="") + FOOTER
    return page_html(data["title"], data, body)


def _add_visuals(chain: dict, src, packages) -> list[str]:
    """Put the source's link meshes on the chain (URDF input); the notes say what was drawn or not."""
    from poe2dh.views.meshes import link_visuals, visuals_json

    urdf = getattr(src.chain, "urdf_text", None)
    if urdf is None:
        return [] if src.chain is None else ["link meshes are drawn for URDF and xacro input only"]
    body_frames = frames(chain, np.zeros(len(chain["joints"])))
    bodies = np.concatenate([np.eye(4)[None], body_frames[1:-1]])  # body k rides on the frame after step k
    try:
        items, notes = link_visuals(src.chain, bodies, packages)
    except InputError as e:  # the kinematics read, but the whole file not: no meshes, say why
        return [f"meshes not drawn: {e}"]
    chain["visuals"] = visuals_json(items)
    missing = sum("not found" in n or "could not be read" in n for n in notes)
    if missing:
        from poe2dh.errors import InputNote

        warnings.warn(f"{src.path}: {missing} link mesh(es) not found or not readable: the page draws the others "
                      "and every frame (the page's notes list them; --package NAME=DIR resolves package:// paths)",
                      InputNote, stacklevel=3)
    if items:
        notes.insert(0, f"{len(items)} link visual(s) drawn, {sum(len(v['i']) for v in chain['visuals'])} triangles")
    elif not notes:
        notes.append("the model has no visual geometry")
    return notes
