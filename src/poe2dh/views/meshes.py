"""A URDF's visual geometry for the interactive page: each visual as triangles in the frame of the body it rides on.

The page moves body k by the frame after step k of the table (joint k's row; body 0 is
the base frame), so each visual is stored in that frame: ``C = B_k(0)^-1 P_link(0) O_visual``
with the link's pose ``P_link(0)`` from the URDF's joint origins at q = 0 (every joint,
off the chain too, at its zero) relative to the chain's base link.  The link and the
table frame are fixed to the same body, so this one constant places the visual at every q.

Meshes are read with trimesh (which yourdfpy brings); box, cylinder and sphere visuals are
built with trimesh too.  All visuals together are cut to at most :data:`MAX_TRIANGLES`
triangles by vertex clustering: the page ships every vertex as text and its script moves
every vertex on each slider step, so the bound keeps the page small and the sliders live.
A mesh that cannot be found or read is a note, never an error.
"""

from __future__ import annotations

import logging
import math
import os

import numpy as np

__all__ = ['MAX_TRIANGLES', 'MAX_MESH_BYTES', 'link_visuals', 'cluster']


#: Triangles of all the visuals of one page together.  ~40 bytes of page text each (coordinates to
#: 6 digits and indices), so 40k keep the meshes near 1.5 MB beside plotly's 4.8 MB; and the page's
#: script re-transforms about half as many vertices on each slider step, well under a frame's time.
MAX_TRIANGLES = 40_000


#: Largest mesh file read: a visual mesh of one link is a few MB; anything far larger is not worth
#: reading to draw 40k triangles in all (and a file named by a model is untrusted input).
MAX_MESH_BYTES = 64 * 2**20


DEFAULT_COLOUR = "#9aa4ad"


def cluster(vertices: np.ndarray, faces: np.ndarray, max_faces: int) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, faces) with at most max_faces triangles: vertices merged per cell of a cubic grid.

    Vertex clustering (Rossignac and Borrel): each vertex moves to the mean of its cell,
    triangles that collapse are dropped and duplicates kept once.  The cell size is found by
    bisection on the grid resolution, the finest grid that meets the bound.  Unlike edge
    collapse it reaches any bound on meshes with open borders and loose parts (CAD exports).
    """
    if len(faces) <= max_faces:
        return vertices, faces
    lo = vertices.min(axis=0)
    extent = float(np.ptp(vertices, axis=0).max()) or 1.0

    def at(cells: int):
        key = np.minimum(np.floor((vertices - lo) * (cells / extent)).astype(np.int64), cells)
        key = (key[:, 0] * (cells + 1) + key[:, 1]) * (cells + 1) + key[:, 2]  # one integer per cell
        _, inv, count = np.unique(key, return_inverse=True, return_counts=True)
        v = np.column_stack([np.bincount(inv, weights=vertices[:, c]) for c in range(3)]) / count[:, None]
        f = inv[faces]
        f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])]
        s = np.sort(f, axis=1)
        if len(v) < 2**20:  # one integer per triangle (no overflow below 2^60)
            _, first = np.unique((s[:, 0] * len(v) + s[:, 1]) * len(v) + s[:, 2], return_index=True)
        else:
            _, first = np.unique(s, axis=0, return_index=True)
        f = f[np.sort(first)]
        used, f = np.unique(f, return_inverse=True)
        return v[used], f.reshape(-1, 3)

    lo_cells, hi_cells = 1, 1024
    best = at(lo_cells)
    while hi_cells - lo_cells > 1:
        mid = (lo_cells + hi_cells) // 2
        v, f = at(mid)
        if len(f) <= max_faces:
            lo_cells, best = mid, (v, f)
        else:
            hi_cells = mid
    return best


def _resolve(filename: str, model_path: str, packages: dict | None) -> str | None:
    """The file a visual names: package://NAME/... through --package, else as yourdfpy finds it
    (relative to the model's folder or one of its parents); None if no regular file is there."""
    import yourdfpy

    if filename.startswith("package://") and packages:
        name, _, rest = filename[len("package://"):].partition("/")
        if name in packages:
            cand = os.path.join(packages[name], rest)
            return cand if os.path.isfile(cand) else None
    folder = os.path.dirname(os.path.abspath(model_path))
    logging.getLogger("yourdfpy").setLevel(logging.ERROR)
    cand = yourdfpy.filename_handler_magic(filename, dir=folder)
    return cand if os.path.isfile(cand) else None


def _rgba(x, scale: float = 1.0):
    """Four (or three) colour components in [0, 1] from whatever a file gave, or None."""
    try:
        c = np.asarray(x, dtype=float).ravel() / scale
    except (TypeError, ValueError):
        return None
    return c[:3] if c.size >= 3 and np.all(np.isfinite(c[:3])) else None


def _colour(visual, materials: dict, mesh) -> str:
    """#rrggbb of a visual: its URDF material (inline or named), else the mesh file's own colour, else grey."""
    mat = visual.material
    rgb = None
    if mat is not None:
        if mat.color is not None:
            rgb = _rgba(mat.color.rgba)
        elif mat.name in materials:
            rgb = _rgba(materials[mat.name])
    if rgb is None and mesh is not None:
        try:
            main = getattr(mesh.visual, "main_color", None)
            if main is None and hasattr(mesh.visual, "to_color"):
                main = mesh.visual.to_color().main_color
            rgb = None if main is None else _rgba(main, 255.0)
        except Exception:  # a texture trimesh cannot sample: keep the default
            rgb = None
    if rgb is None:
        return DEFAULT_COLOUR
    r, g, b = (int(round(255 * min(max(float(c), 0.0), 1.0))) for c in rgb)
    return f"#{r:02x}{g:02x}{b:02x}"


def _geometry(geom, model_path, packages):
    """(trimesh.Trimesh or None, note or None) of one URDF geometry element."""
    import trimesh

    if geom.box is not None:
        return trimesh.creation.box(extents=np.asarray(geom.box.size, dtype=float)), None
    if geom.cylinder is not None:
        return trimesh.creation.cylinder(radius=float(geom.cylinder.radius), height=float(geom.cylinder.length),
                                         sections=24), None
    if geom.sphere is not None:
        return trimesh.creation.icosphere(subdivisions=2, radius=float(geom.sphere.radius)), None
    if geom.mesh is None:
        return None, None
    name = geom.mesh.filename
    path = _resolve(name, model_path, packages)
    if path is None:
        return None, f"mesh {name!r} not found (pass --package NAME=DIR for package:// paths)"
    size = os.path.getsize(path)
    if size > MAX_MESH_BYTES:
        return None, f"mesh {name!r} skipped: {size / 2**20:.0f} MB is above the {MAX_MESH_BYTES // 2**20} MB read limit"
    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as e:  # any reader error of any format: the mesh is simply not drawn
        return None, f"mesh {name!r} could not be read ({type(e).__name__}: {str(e).splitlines()[0][:120] if str(e) else ''})"
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        return None, f"mesh {name!r} has no triangles"
    scale = geom.mesh.scale
    if scale is not None:
        mesh.apply_scale(np.broadcast_to(np.asarray(scale, dtype=float), (3,)) if np.ndim(scale) else float(scale))
    return mesh, None


def _poses_at_zero(robot) -> tuple[dict, dict]:
    """({link: pose in the root frame at q = 0}, {link: parent joint}) of a yourdfpy robot's tree."""
    by_parent, parent_joint = {}, {}
    for j in robot.joints:
        by_parent.setdefault(j.parent, []).append(j)
        parent_joint[j.child] = j
    roots = [lk.name for lk in robot.links if lk.name not in parent_joint]
    pose = {r: np.eye(4) for r in roots}
    stack = list(roots)
    while stack:
        link = stack.pop()
        for j in by_parent.get(link, []):
            if j.child in pose:  # a loop: yourdfpy refuses these, but never walk one
                continue
            pose[j.child] = pose[link] @ (np.eye(4) if j.origin is None else np.asarray(j.origin, dtype=float))
            stack.append(j.child)
    return pose, parent_joint


def link_visuals(chain, body_frames: np.ndarray, packages: dict | None = None,
                 max_triangles: int = MAX_TRIANGLES) -> tuple[list, list]:
    """([visual], [note]) of a URDF chain; body_frames (n+1, 4, 4): body k's frame at q = 0 in the base frame.

    Each visual: {'body': k, 'colour', 'name', 'vertices' (m, 3) in body k's frame, 'faces' (f, 3)}.
    """
    from poe2dh.formats.urdf.reader import yourdfpy_urdf

    robot = yourdfpy_urdf(chain.urdf_text, chain.path).robot
    materials = {m.name: m.color.rgba for m in robot.materials if m.color is not None}
    pose, parent_joint = _poses_at_zero(robot)
    if chain.base_link not in pose:
        return [], [f"{chain.base_link!r}: not in the URDF's tree; meshes not drawn"]
    slot = {name: i + 1 for i, name in enumerate(chain.local.names)}
    base_inv = np.linalg.inv(pose[chain.base_link])

    def body_of(link: str) -> int:
        """The nearest chain joint above link (0: none, the link rides on the base)."""
        seen = set()
        while link in parent_joint and link not in seen:
            seen.add(link)
            j = parent_joint[link]
            if j.name in slot:
                return slot[j.name]
            link = j.parent
        return 0

    items, notes = [], []
    for link in robot.links:
        if link.name not in pose:
            continue
        k = body_of(link.name)
        to_body = np.linalg.inv(body_frames[k]) @ base_inv @ pose[link.name]
        for vis in link.visuals:
            mesh, note = _geometry(vis.geometry, chain.path, packages)
            if note:
                notes.append(f"link {link.name!r}: {note}")
            if mesh is None:
                continue
            T = to_body @ (np.eye(4) if vis.origin is None else np.asarray(vis.origin, dtype=float))
            v = np.asarray(mesh.vertices, dtype=float) @ T[:3, :3].T + T[:3, 3]
            items.append({"body": k, "colour": _colour(vis, materials, mesh), "name": link.name,
                          "vertices": v, "faces": np.asarray(mesh.faces, dtype=np.int64)})
    total = sum(len(it["faces"]) for it in items)
    if total > max_triangles:
        for it in items:  # each visual's share of the bound in proportion to its size
            budget = max(12, int(max_triangles * len(it["faces"]) / total))
            it["vertices"], it["faces"] = cluster(it["vertices"], it["faces"], budget)
        notes.append(f"meshes simplified from {total} to {sum(len(it['faces']) for it in items)} triangles "
                     f"(at most {max_triangles} per page)")
    return items, notes


def visuals_json(items: list) -> list[dict]:
    """The visuals as page data: coordinates rounded to 6 digits of each visual's size (a picture, not a model)."""
    out = []
    for it in items:
        v = it["vertices"]
        extent = float(np.ptp(v, axis=0).max()) if len(v) else 1.0
        digits = max(0, 6 - int(math.floor(math.log10(extent))) - 1) if extent > 0 else 6
        r = np.round(v, digits)
        out.append({"body": it["body"], "colour": it["colour"], "name": it["name"],
                    "x": r[:, 0].tolist(), "y": r[:, 1].tolist(), "z": r[:, 2].tolist(),
                    "i": it["faces"][:, 0].tolist(), "j": it["faces"][:, 1].tolist(), "k": it["faces"][:, 2].tolist()})
    return out
