"""A picture of the D-H frames (the paper's Fig. 1 for a given robot), drawn with matplotlib (extra 'plot').

At a configuration q (default 0) the standard table is walked:
``F_0 = Hb``; joint i's foot frame ``G_i = F_(i-1) Rz(theta_i + j s q) Tz(d_i + k s q)``
(on axis i, x along the common normal to the next axis); ``F_i = G_i Rx(alpha_i) Tx(a_i)``;
the tool ``F_n Rz(theta_t) Tz(d_t)``.  Standard D-H frames are the F_i, modified
(Craig) frames the G_i.  Drawn: the skeleton base -> ... -> tool through those
points, each joint axis as a line, each common normal (G_i -> F_i, and the
base's), labelled RGB triads for the frames of the chosen convention, base and
tool.  matplotlib is imported only here, without pyplot (no global state).
"""

from __future__ import annotations

from dataclasses import dataclass
import io
import math
import os

import numpy as np

from poe2dh.core.dh import DHModel, dh_matrix, jk
from poe2dh.errors import InputError, missing_dependency
from poe2dh.textio.files import is_number

__all__ = ['Frames', 'VIEWS', 'figure', 'frames_at', 'hayati_table', 'parse_view', 'render', 'IMAGE_FORMATS']


IMAGE_FORMATS = ("png", "svg", "pdf")


AXIS_COLOURS = ("#d62728", "#2ca02c", "#1f77b4")  # x red, y green, z blue


@dataclass(frozen=True)
class Frames:
    """Frames of a standard D-H model at q, all in the base frame (4x4 each)."""

    base_foot: np.ndarray   # Rz(theta_b) Tz(d_b): on the base z-axis, x along the base common normal
    standard: np.ndarray    # (n+1, 4, 4): F_0 = Hb, F_i after row i
    modified: np.ndarray    # (n, 4, 4): G_i on joint i's axis (the modified frames 1..n)
    tool: np.ndarray        # (4, 4)


def frames_at(model: DHModel, q=None) -> Frames:
    """Standard, modified, base-foot and tool frames of a standard D-H model at q (default 0), base frame."""
    q = np.zeros(model.n) if q is None else np.asarray(q, dtype=float)
    if q.shape != (model.n,):
        raise InputError(f"--q needs {model.n} values (one per joint, in joint order), got {q.size}")
    if not np.all(np.isfinite(q)):
        raise InputError("--q has NaN or inf entries")
    tb, db, ab, aab = model.base
    foot = dh_matrix(tb, db, 0.0, 0.0)
    F = foot @ dh_matrix(0.0, 0.0, ab, aab)
    std, mod = [F], []
    for i in range(model.n):
        theta, d, alpha, a = model.joints[i]
        j, k = jk(model.types[i], model.pitch[i])
        x = model.scale[i] * q[i]
        G = F @ dh_matrix(theta + j * x, d + k * x, 0.0, 0.0)
        F = G @ dh_matrix(0.0, 0.0, alpha, a)
        mod.append(G)
        std.append(F)
    tool = F @ dh_matrix(model.tool[0], model.tool[1], 0.0, 0.0)
    return Frames(foot, np.array(std), np.array(mod), tool)


def parse_q(values, n: int) -> np.ndarray:
    """--q as numbers (space- or comma-separated, several arguments allowed) -> (n,) array."""
    toks = [t for v in values for t in str(v).replace(",", " ").split()]
    bad = next((t for t in toks if not is_number(t)), None)
    if bad is not None:
        raise InputError(f"--q: not a number: {bad!r}")
    q = np.array([float(t) for t in toks])
    if not np.all(np.isfinite(q)):
        raise InputError("--q: a value is beyond the float range")
    if q.shape != (n,):
        raise InputError(f"--q needs {n} values (one per joint, in joint order), got {q.size}")
    return q


def _groups(origins: np.ndarray, labels: list, tol: float):
    """Labels of frames sharing an origin (within tol) joined, so coincident frames get one readable label."""
    out = []
    for p, lab in zip(origins, labels):
        for g in out:
            if np.linalg.norm(g[0] - p) <= tol:
                g[1].append(lab)
                break
        else:
            out.append((p, [lab]))
    return out


#: Named camera directions (elevation, azimuth in degrees): iso the default three-quarter view,
#: front looks along +y (the x-z plane), side along -x (the y-z plane), top down the z-axis (x-y plane).
VIEWS = {"iso": (22.0, -60.0), "front": (0.0, -90.0), "side": (0.0, 0.0), "top": (90.0, -90.0)}


#: Largest --dpi accepted: an 8-inch figure at 1200 dpi is already a 10k-pixel image.
MAX_DPI = 1200


def parse_view(view) -> tuple[float, float]:
    """A view name (VIEWS), 'ELEV,AZIM' in degrees or an (elev, azim) pair -> (elev, azim)."""
    if view is None:
        return VIEWS["iso"]
    if isinstance(view, str):
        name = view.strip().lower()
        if name in VIEWS:
            return VIEWS[name]
        parts = [t for t in name.replace(",", " ").split()]
        if len(parts) != 2 or not all(is_number(t) for t in parts):
            raise InputError(f"--view: expected {', '.join(VIEWS)} or ELEV,AZIM in degrees, got {view!r}")
        view = parts
    try:
        elev, azim = (float(x) for x in view)
    except (TypeError, ValueError):
        raise InputError(f"view: expected a name ({', '.join(VIEWS)}) or (elev, azim) in degrees, got {view!r}") from None
    if not (math.isfinite(elev) and math.isfinite(azim)):
        raise InputError(f"--view: elevation and azimuth must be finite, got {view!r}")
    return elev, azim


def _dh_geometry(model: DHModel, q, convention: str):
    """(skeleton points, joint axes [(point on it, second point, z)], common normals, frames shown, labels, tool)."""
    fr = frames_at(model, q)
    n = model.n
    # Skeleton: base origin, base foot, F_0, then G_i, F_i per joint, then the tool.
    pts = [np.zeros(3), fr.base_foot[:3, 3], fr.standard[0][:3, 3]]
    for i in range(n):
        pts += [fr.modified[i][:3, 3], fr.standard[i + 1][:3, 3]]
    pts.append(fr.tool[:3, 3])
    # Joint axes through the two points known on axis i (F_(i-1) and G_i).
    axes = [(fr.modified[i][:3, 3], fr.standard[i][:3, 3], fr.modified[i][:3, 2]) for i in range(n)]
    # Common normals: base foot -> F_0, and G_i -> F_i (length a_i); drawn where a is not zero.
    normals = [(fr.base_foot[:3, 3], fr.standard[0][:3, 3])]
    normals += [(fr.modified[i][:3, 3], fr.standard[i + 1][:3, 3]) for i in range(n)]
    if convention == "standard":
        shown, labels = list(fr.standard), [f"{i}" for i in range(n + 1)]
    else:
        shown, labels = list(fr.modified), [f"{i + 1}" for i in range(n)]
    return np.array(pts), axes, normals, shown, labels, fr.tool


def hayati_table(table):
    """The hayati table of a HayatiModel, loaded Source, POE model, D-H table or Conversion."""
    from poe2dh.conversion.hayati import poe_to_hayati
    from poe2dh.conversion.standard import Conversion, dh_to_poe
    from poe2dh.core.dh import ModifiedDHModel, to_standard
    from poe2dh.core.hayati import HayatiModel
    from poe2dh.core.poe import POEModel
    from poe2dh.io import Source, hayati_source

    if isinstance(table, HayatiModel):
        return table
    if isinstance(table, Source):
        return hayati_source(table)
    if isinstance(table, Conversion):
        table = table.dh
    if isinstance(table, ModifiedDHModel):
        table = to_standard(table)
    if isinstance(table, DHModel):
        table = dh_to_poe(table)
    if isinstance(table, POEModel):
        return poe_to_hayati(table)
    raise InputError(f"plot: expected a hayati or D-H table, a Conversion, a POE model or a Source, "
                     f"got {type(table).__name__}")


def _hayati_geometry(table, q):
    """As :func:`_dh_geometry`, for a hayati table: the frame after each row, from its elementary steps."""
    from poe2dh.views.ops import chain_ops, walk

    q = np.zeros(table.n) if q is None else np.asarray(q, dtype=float)
    if q.shape != (table.n,):
        raise InputError(f"--q needs {table.n} values (one per joint, in joint order), got {q.size}")
    w = walk(chain_ops(table, "hayati"), q)
    fr = w["frames"]
    axes = [(A[:3, 3], end, A[:3, 2]) for A, end in w["axes"]]
    # D-H rows' common normals: from the row's joint motion to the end of its Tx(a)
    normals = [(end, fr[i + 1][:3, 3]) for i, (_, end, _) in enumerate(axes) if table.kinds[i + 1] == "dh"]
    return w["path"], axes, normals, list(fr[:-1]), [f"{i}" for i in range(table.n + 1)], fr[-1]


def render(model, path_or_format: str, q=None, convention: str = "standard",
           title: str | None = None, view=None, dpi: int | None = None) -> bytes:
    """Image bytes (png, svg or pdf, from the extension or the name) of the robot's frames at q (any table-like)."""
    fmt = os.path.splitext(path_or_format)[1].lower().lstrip(".") or path_or_format.lower()
    if fmt not in IMAGE_FORMATS:
        raise InputError(f"{path_or_format}: unknown image format (expected .png, .svg or .pdf)")
    if dpi is not None and not (isinstance(dpi, int) and 1 <= dpi <= MAX_DPI):
        raise InputError(f"--dpi must be an integer from 1 to {MAX_DPI}, got {dpi}")
    fig = figure(model, q, convention, title, view)
    buf = io.BytesIO()
    # No timestamps: the same robot gives the same file.
    meta = {"png": {"Software": None}, "svg": {"Date": None}, "pdf": {"CreationDate": None}}[fmt]
    fig.savefig(buf, format=fmt, metadata=meta, bbox_inches="tight", **({} if dpi is None else {"dpi": dpi}))
    return buf.getvalue()


def figure(table, q=None, convention: str = "standard", title: str | None = None, view=None):
    """matplotlib Figure of the robot's frames at q (default 0); table: D-H or hayati table, Conversion, POE model or Source.

    convention: which frames get triads (standard F_i, modified G_i, or the hayati table's frame
    after each row, whose skeleton is then drawn from the hayati rows); view: a name in VIEWS
    ('iso', 'front', 'side', 'top') or (elevation, azimuth) in degrees.  No pyplot: the figure is
    shown by Jupyter as it is, or saved with ``fig.savefig(path)``.
    """
    if convention not in ("standard", "modified", "hayati"):
        raise InputError(f"unknown convention {convention!r} (expected standard, modified or hayati)")
    elev, azim = parse_view(view)
    try:
        from matplotlib.figure import Figure
        from matplotlib.lines import Line2D
        from matplotlib.ticker import MaxNLocator
        from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the 3d projection)
    except ImportError as e:
        raise missing_dependency(e.name or "matplotlib", "poe2dh plot") from None

    if convention == "hayati":
        model = hayati_table(table)
        geo = _hayati_geometry(model, q)
    else:
        from poe2dh.io import standard_table

        model = standard_table(table, "plot: expected", warn=False)
        geo = _dh_geometry(model, q, convention)
    pts, axis_lines, normals, shown, labels, tool = geo
    extent = float(np.ptp(pts, axis=0).max())
    L = extent if extent > 0 else 1.0
    triad = 0.12 * L

    fig = Figure(figsize=(8, 7.6), dpi=110)
    # Axes above a band for the legend: a 3D axes' labels reach below its box.
    ax = fig.add_axes((0.02, 0.25, 0.96, 0.69), projection="3d")
    ax.plot(*pts.T, color="0.35", lw=3.0, solid_capstyle="round", zorder=1)

    # Joint axes: through the two points known on axis i (F_(i-1) and G_i), extended by a margin.
    ends = [pts]
    axis_tags = []
    for i, (p_out, p_in, z) in enumerate(axis_lines):
        s = [0.0, float((p_in - p_out) @ z)]
        lo, hi = min(s) - 0.18 * L, max(s) + 0.18 * L
        seg = np.array([p_out + lo * z, p_out + hi * z])
        ends.append(seg)
        ax.plot(*seg.T, color="#7f7f7f", lw=1.0, ls="-.", zorder=2)
        axis_tags.append((seg[1] + 0.04 * L * z, f"J{i + 1}"))
    # Axes that coincide at this q (a PUMA's 4 and 6 at q = 0) get one label, not two on top of each other.
    for p, labs in _groups(np.array([p for p, _ in axis_tags]).reshape(-1, 3), [t for _, t in axis_tags], 0.08 * L):
        ax.text(*p, ", ".join(labs), color="#555555", fontsize=8, ha="center", va="center", parse_math=False)

    for a, b in normals:
        if np.linalg.norm(b - a) > 1e-9 * L:
            ax.plot(*np.array([a, b]).T, color="#ff7f0e", lw=2.0, ls="--", zorder=3)

    def draw_triad(T, scale=1.0, lw=1.6):
        for c in range(3):
            tip = T[:3, 3] + scale * triad * T[:3, c]
            ax.plot(*np.array([T[:3, 3], tip]).T, color=AXIS_COLOURS[c], lw=lw, zorder=4)
            ends.append(tip[None])

    for T in shown:
        draw_triad(T)
    draw_triad(np.eye(4), 1.3, 2.4)
    draw_triad(tool, 1.3, 2.4)
    origins = np.array([T[:3, 3] for T in shown] + [np.zeros(3), tool[:3, 3]])
    names = [f"{convention[0].upper()}{lab}" for lab in labels] + ["base", "tool"]
    offset = 0.05 * L * np.array([1.0, 1.0, 1.0]) / math.sqrt(3)
    for p, labs in _groups(origins, names, 1e-6 * L):
        ax.text(*(p + offset), ", ".join(labs), fontsize=9, parse_math=False, color="black", zorder=5,
                bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.7))

    # Equal scale on all three axes, but a box shaped like the robot (a cube wastes most of the picture
    # on a long, flat arm); no side shorter than half the longest, so a planar robot keeps depth.
    allp = np.vstack(ends)
    centre = 0.5 * (allp.max(axis=0) + allp.min(axis=0))
    span = np.ptp(allp, axis=0) * 1.08
    span = np.maximum(span, 0.5 * span.max())
    ax.set_xlim(centre[0] - span[0] / 2, centre[0] + span[0] / 2)
    ax.set_ylim(centre[1] - span[1] / 2, centre[1] + span[1] / 2)
    ax.set_zlim(centre[2] - span[2] / 2, centre[2] + span[2] / 2)
    # A flat, long robot in a tall figure leaves bands of white: size the figure to the box's height,
    # and zoom a flat box in (a tall one already fills the height).
    tall = span[2] / max(span[0], span[1])
    ax.set_box_aspect(tuple(span), zoom=1.3 if tall < 0.8 else 1.05)
    fig.set_size_inches(8, 8 * min(1.0, max(0.62, 0.4 + 0.45 * tall)))
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(5))  # fewer ticks: they collide on a short side
    ax.tick_params(labelsize=8)
    unit = f" [{model.length_unit}]" if model.length_unit else ""
    ax.set_xlabel(f"x{unit}")
    ax.set_ylabel(f"y{unit}")
    ax.set_zlabel(f"z{unit}")
    ax.view_init(elev=elev, azim=azim)
    qtext = "q = 0" if q is None or not np.any(q) else "q = (" + ", ".join(f"{x:.3g}" for x in q) + ")"
    # parse_math=False: a name such as '$\\frac{a}{$' is text, not a formula matplotlib fails to parse.
    fig.suptitle(title or f"{model.robot or 'robot'}: {convention} {'D-H ' if convention != 'hayati' else ''}frames at {qtext}", fontsize=11, y=0.97,
                 parse_math=False)
    frame_label = {"standard": "S_i: standard frame i (z on axis i+1)",
                   "modified": "M_i: modified frame i (z on axis i)",
                   "hayati": "H_i: frame after row i (z on axis i+1)"}[convention]
    handles = [Line2D([], [], color="0.35", lw=3, label="links (D-H skeleton)"),
               Line2D([], [], color="#7f7f7f", lw=1, ls="-.", label="joint axes J1..Jn"),
               Line2D([], [], color="#ff7f0e", lw=2, ls="--",
                      label="common normals (a)" if convention != "hayati" else "common normals (D-H rows)"),
               Line2D([], [], color=AXIS_COLOURS[0], lw=2, label="x"),
               Line2D([], [], color=AXIS_COLOURS[1], lw=2, label="y"),
               Line2D([], [], color=AXIS_COLOURS[2], lw=2, label="z"),
               Line2D([], [], color="none", label=frame_label),
               Line2D([], [], color="none", label="base, tool: the model's frames (larger)")]
    # Below the axes, not inside them: inside, it hides whatever part of the robot is up there.
    fig.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, 0.0), ncol=3, fontsize=8, frameon=False)
    return fig
