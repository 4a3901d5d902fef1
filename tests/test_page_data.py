"""What the interactive page is built from, checked without a browser: the elementary ops of each
convention against the table's own FK, the hayati step in both of its forms, the escaping of model
strings into the page, the link meshes against yourdfpy's placement, and the CLI's refusals.
The page itself (its JavaScript FK, sliders, screenshots, network) is tested in test_page.py."""

from __future__ import annotations

import json
import math
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from conftest import ROBOTS, cli_run
from poe2dh.core import dh as dhmod
from poe2dh.core import hayati as hymod
from poe2dh.core.poe import length_scale
from poe2dh.errors import InputNote
from poe2dh.io import convert, hayati_source, load, loads
from poe2dh.views.ops import chain_ops, frames, hayati_step_ops, walk

pytest.importorskip("plotly")

URDFS = sorted(ROBOTS.glob("*.urdf"))


def tables(src):
    dh = convert(src, warn=False).dh
    return {"standard": (dh, dhmod.fk), "modified": (dhmod.to_modified(dh), dhmod.fk),
            "hayati": (hayati_source(src), hymod.fk)}


def test_ops_are_the_tables_fk(rng):
    """Every bundled robot, every convention: the ops multiplied out equal the table's own FK (1e-13 L)."""
    for path in URDFS:
        src = load(str(path))
        L = length_scale(src.model)
        lo, up = src.limits
        for conv, (table, fk) in tables(src).items():
            chain = chain_ops(table, conv)
            assert len(chain["steps"]) == table.n + 2
            for _ in range(5):
                q = lo + (up - lo) * rng.random(table.n)
                err = np.abs(frames(chain, q)[-1] - fk(table, q)).max()
                assert err <= 1e-13 * L, (path.stem, conv, err)


def _rot(axis, t):
    c, s = math.cos(t), math.sin(t)
    R = {"x": [[1, 0, 0], [0, c, -s], [0, s, c]], "y": [[c, 0, s], [0, 1, 0], [-s, 0, c]],
         "z": [[c, -s, 0], [s, c, 0], [0, 0, 1]]}[axis]
    T = np.eye(4)
    T[:3, :3] = R
    return T


def _trans(axis, d):
    T = np.eye(4)
    T["xyz".index(axis), 3] = d
    return T


def test_hayati_step_in_both_forms(rng):
    """A hayati row's ops are the product its definition states, written out here: the Cartesian form
    (x, y, alpha, beta) as the ops of its row, Hayati's polar form (theta, a, alpha, beta) as the ops of
    the table a reader makes of it (rewritten Cartesian when read, so the page never sees a polar row)."""
    for _ in range(20):
        th, a, x, y, al, be, qv, h = rng.uniform(-2, 2, 8)
        # a helical joint's motion Rz(q) Tz(h q) comes first, on the incoming z-axis
        joint = _rot("z", qv) @ _trans("z", h * qv)
        cart = {"kind": "hayati", "x": x, "y": y, "alpha": al, "beta": be}
        want = _trans("x", x) @ _trans("y", y) @ _rot("x", al) @ _rot("y", be)
        chain = {"joints": [{"scale": 1.0}], "steps": [{"ops": hayati_step_ops(cart, (0, 1.0, h))}]}
        assert np.allclose(frames(chain, [qv])[0], joint @ want, atol=1e-14)
        base = {"joints": [], "steps": [{"ops": hayati_step_ops(cart)}]}
        assert np.allclose(frames(base, [])[0], want, atol=1e-14)
        doc = {"schema": "poe2dh/general-dh/v1", "convention": "hayati", "length_unit": "m", "angle_unit": "rad",
               "base": {"theta": 0.0, "d": 0.0, "alpha": 0.0, "a": 0.0}, "tool": {"theta": 0.0, "d": 0.0},
               "joints": [{"name": "j1", "type": "helical", "pitch": h, "scale": 1.0, "theta": th, "a": a,
                           "alpha": al, "beta": be}]}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", InputNote)  # the note that the polar row was rewritten
            table = hayati_source(loads(json.dumps(doc), "json"))
        polar = _rot("z", th) @ _trans("x", a) @ _rot("x", al) @ _rot("y", be)
        assert np.allclose(frames(chain_ops(table, "hayati"), [qv])[-1], joint @ polar, atol=1e-14)


def test_walk_axes_are_the_joint_axes():
    """The axis frame of joint i has z along the POE model's joint axis, through a point of it (at q = 0)."""
    for path in URDFS:
        src = load(str(path))
        L = length_scale(src.model)
        for conv, (table, _) in tables(src).items():
            w = walk(chain_ops(table, conv), np.zeros(table.n))
            for (A, _), tw, t in zip(w["axes"], src.model.twists, src.model.types):
                wv, v = tw[:3], tw[3:]
                if t == "P":
                    assert abs(abs(A[:3, 2] @ v / np.linalg.norm(v)) - 1) < 1e-12
                    continue
                u = wv / np.linalg.norm(wv)
                assert abs(abs(A[:3, 2] @ u) - 1) < 1e-12
                p = np.cross(u, v / np.linalg.norm(wv))  # the axis point nearest the origin (pitch part drops)
                off = A[:3, 3] - p
                assert np.linalg.norm(off - (off @ u) * u) < 1e-12 * L, (path.stem, conv)


HOSTILE = "</script><script>window.PWNED=1</script><!--\u2028\u2029&amp;<img src=x onerror=alert(1)>"


def test_script_json_cannot_end_the_script():
    from poe2dh.views.page import script_json

    text = script_json({"name": HOSTILE, "n": [1.5, -0.0]})
    assert not re.search(r"[<>&\u2028\u2029]", text)
    assert json.loads(text) == {"name": HOSTILE, "n": [1.5, -0.0]}
    with pytest.raises(ValueError):
        script_json({"x": math.inf})  # never the non-JSON Infinity


def hostile_urdf(folder: Path, src: Path, package_dir: Path | None = None) -> Path:
    """A copy of a URDF with hostile robot and joint names (and package:// kept as it is)."""
    text = src.read_text(encoding="utf-8")
    esc = HOSTILE.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    text = re.sub(r'<robot([^>]*)name="[^"]*"', lambda m: f'<robot{m.group(1)}name="{esc}"', text, count=1)
    text = text.replace('name="shoulder_pan_joint"', f'name="pan {esc}"')
    out = folder / "hostile.urdf"
    out.write_text(text, encoding="utf-8")
    return out


def test_page_holds_names_only_as_escaped_data(tmp_path):
    """A hostile robot and joint name: the page's markup has no tag from it, only the escaped JSON does."""
    path = hostile_urdf(tmp_path, ROBOTS / "ur5e.urdf")
    out = tmp_path / "p.html"
    r = cli_run("plot", path, "-o", out, "--convention", "hayati")
    assert r.returncode == 0, r.stderr
    page = out.read_text(encoding="utf-8")
    assert "PWNED" in page  # the name is there ...
    assert "<script>window.PWNED" not in page and "<img src=x" not in page  # ... never as markup
    title = re.search(r"<title>(.*?)</title>", page, re.S).group(1)
    assert "<" not in title and "&lt;/script&gt;" in title
    data = re.search(r'<script type="application/json" id="page-data">(.*?)</script>', page, re.S).group(1)
    doc = json.loads(data)
    assert doc["chains"][0]["joints"][0]["name"] == "pan " + HOSTILE


def test_link_meshes_ride_on_their_bodies(erd, rng):
    """ERD's UR5 with its meshes: each visual in its body frame, moved by the table's frame after the
    body's row, is where yourdfpy's own scene graph puts the link's mesh file at the same q."""
    import trimesh
    import yourdfpy

    from poe2dh.views.meshes import link_visuals

    path = erd / "ur_description" / "urdf" / "ur5_robot.urdf"
    src = load(str(path), tip="tool0")
    table = convert(src, warn=False).dh
    chain = chain_ops(table, "standard")
    bodies = np.concatenate([np.eye(4)[None], frames(chain, np.zeros(table.n))[1:-1]])
    items, notes = link_visuals(src.chain, bodies, max_triangles=10**9)
    assert len(items) == 7 and not [n for n in notes if "not found" in n]
    urdf = yourdfpy.URDF.load(str(path), build_scene_graph=True, load_meshes=False)
    links = {lk.name: lk for lk in urdf.robot.links}
    for q in rng.uniform(-3, 3, (3, table.n)):
        urdf.update_cfg(dict(zip(src.model.names, q)))
        F = frames(chain, q)
        base = np.linalg.inv(urdf.get_transform(src.model.base_link))
        for it in items:
            vis = links[it["name"]].visuals[0]
            mesh = trimesh.load(yourdfpy.filename_handler_magic(vis.geometry.mesh.filename, str(path.parent)),
                                force="mesh")
            O = np.eye(4) if vis.origin is None else vis.origin
            T = base @ urdf.get_transform(it["name"]) @ O
            theirs = mesh.vertices @ T[:3, :3].T + T[:3, 3]
            B = np.eye(4) if it["body"] == 0 else F[it["body"]]
            ours = it["vertices"] @ B[:3, :3].T + B[:3, 3]
            assert np.abs(ours - theirs).max() < 1e-12, it["name"]


def test_meshes_are_bounded_and_missing_ones_are_notes(erd, tmp_path):
    """Decimated to the bound (ERD's UR5 has ~95k triangles); a URDF away from its meshes still plots."""
    from poe2dh.views.meshes import MAX_TRIANGLES, cluster

    v = np.random.default_rng(0).normal(size=(3000, 3))
    f = np.random.default_rng(1).integers(0, 3000, (6000, 3))
    v2, f2 = cluster(v, f, 500)
    assert 0 < len(f2) <= 500 and f2.max() < len(v2)
    assert np.all(v2.min(axis=0) >= v.min(axis=0) - 1e-12) and np.all(v2.max(axis=0) <= v.max(axis=0) + 1e-12)
    path = erd / "ur_description" / "urdf" / "ur5_robot.urdf"
    out = tmp_path / "ur5.html"
    assert cli_run("plot", path, "-o", out, "--tip", "tool0").returncode == 0
    doc = page_data(out)
    visuals = doc["chains"][0]["visuals"]
    assert len(visuals) == 7 and sum(len(x["i"]) for x in visuals) <= MAX_TRIANGLES
    assert any("simplified" in n for n in doc["notes"])
    lonely = tmp_path / "alone" / "ur5.urdf"
    lonely.parent.mkdir()
    lonely.write_text(path.read_text(encoding="utf-8"), encoding="utf-8")
    r = cli_run("plot", lonely, "-o", tmp_path / "alone.html", "--tip", "tool0")
    assert r.returncode == 0 and r.stderr.count("\n") == 1 and "7 link mesh(es) not found" in r.stderr, r.stderr
    doc = page_data(tmp_path / "alone.html")
    assert doc["chains"][0]["visuals"] == [] and sum("not found" in n for n in doc["notes"]) == 7


def page_data(path) -> dict:
    page = Path(path).read_text(encoding="utf-8")
    return json.loads(re.search(r'<script type="application/json" id="page-data">(.*?)</script>', page, re.S).group(1))


def test_cli_refusals(tmp_path):
    ur = ROBOTS / "ur5e.urdf"
    r = cli_run("plot", ur, "-o", tmp_path / "a.html", "--q", "1", "2")
    assert r.returncode == 2
    assert not any(tmp_path.iterdir())


def test_plot_verify_shows_the_figures(tmp_path):
    out = tmp_path / "v.html"
    r = cli_run("plot", ROBOTS / "puma560.urdf", "-o", out, "--verify", "--angles", "deg", "--q", "10", "20", "30",
                "40", "50", "60")
    assert r.returncode == 0, r.stderr
    doc = page_data(out)
    assert doc["verify"]["ok"] is True and [r[0] for r in doc["verify"]["rows"]] == ["standard D-H", "hayati", "POE"]
    assert all(r[1] < 1e-9 for r in doc["verify"]["rows"])
    assert doc["q0"] == [10, 20, 30, 40, 50, 60]  # in the page's units, as given


def test_every_input_kind_makes_a_page(tmp_path, rng):
    """POE matrix, D-H JSON, hayati JSON and MJCF input, each convention: a page whose ops (multiplied out
    here) give the input model's FK (POE, base form) to 1e-12 of the reach."""
    from poe2dh.core import poe

    ur = ROBOTS / "ur5e.urdf"
    inputs = [ROBOTS / "puma560_nominal_poe.txt"]
    for fmt, conv, ext in (("json", "standard", "json"), ("json", "hayati", "hjson"), ("mjcf", "standard", "xml")):
        out = tmp_path / f"ur5e.{ext}"
        assert cli_run("convert", ur, "--format", fmt, "--convention", conv, "-o", out).returncode == 0
        if ext == "hjson":
            out = out.rename(tmp_path / "ur5e_hayati.json")
        inputs.append(out)
    for path in inputs:
        src = load(str(path))
        L = length_scale(src.model)
        for conv in ("standard", "modified", "hayati"):
            out = tmp_path / f"{path.name}-{conv}.html"
            r = cli_run("plot", path, "-o", out, "--convention", conv)
            assert r.returncode == 0, r.stderr
            chain = page_data(out)["chains"][0]
            for q in rng.uniform(-2, 2, (3, src.model.n)):
                err = np.abs(frames(chain, q)[-1] - poe.fk(src.model, q)).max()
                assert err <= 1e-12 * L, (path.name, conv, err)


def test_the_wheel_ships_the_page_scripts():
    """pyproject's package data covers every file the pages read from views/static (a wheel carries them)."""
    import fnmatch

    tomllib = pytest.importorskip("tomllib")
    root = ROBOTS.parent
    conf = tomllib.loads((root / "pyproject.toml").read_text(encoding="utf-8"))
    patterns = conf["tool"]["setuptools"]["package-data"]["poe2dh.views"]
    static = sorted(p.name for p in (root / "src" / "poe2dh" / "views" / "static").iterdir())
    assert {"viewer.js", "report.js", "page.css"} <= set(static)
    for name in static:
        assert any(fnmatch.fnmatch(f"static/{name}", pat) for pat in patterns), name
    plot_extra = " ".join(conf["project"]["optional-dependencies"]["plot"])
    assert "plotly" in plot_extra and "selenium" in " ".join(conf["project"]["optional-dependencies"]["test"])


def test_calibrate_report_is_refused_before_the_fit(tmp_path):
    """--report to stdout, or onto an existing file without --force: exit 2 and nothing written or fitted."""
    model = ROBOTS / "puma560_nominal_poe.txt"
    meas = tmp_path / "m.csv"
    assert cli_run("simulate", model, "--perturb", 0.01, "--noise", 0.01, "--samples", 30, "-o", meas).returncode == 0
    r = cli_run("calibrate", model, "--measurements", meas, "-o", tmp_path / "a.json", "--report", "-")
    assert r.returncode == 2 and "--report needs a file name" in r.stderr
    (tmp_path / "r.html").write_text("mine", encoding="utf-8")
    r = cli_run("calibrate", model, "--measurements", meas, "-o", tmp_path / "a.json", "--report", tmp_path / "r.html")
    assert r.returncode == 2 and "exists" in r.stderr and r.stdout == ""
    assert (tmp_path / "r.html").read_text(encoding="utf-8") == "mine" and not (tmp_path / "a.json").exists()


def test_report_residuals_are_the_fits(tmp_path):
    """The report's residuals per pose give the fit's own RMS before and after, measurements in mm on a
    model in m included (the page converts them as the fit does)."""
    meas = tmp_path / "m.csv"
    assert cli_run("simulate", ROBOTS / "puma560_nominal_poe.txt", "--perturb", 0.01, "--noise", 0.01,
                   "--samples", 40, "-o", meas).returncode == 0
    out = tmp_path / "r.html"
    r = cli_run("calibrate", ROBOTS / "puma560.urdf", "--measurements", meas, "-o", tmp_path / "a.json",
                "--report", out, "--format", "json")
    assert r.returncode == 0, r.stderr
    cal = json.loads(r.stdout)
    assert "mm" in cal["measurement_unit_note"]
    res = page_data(out)["report"]["residuals"]
    for when in ("before", "after"):
        rms = math.sqrt(np.mean(np.square(res[f"{when}_position"])))
        assert rms == pytest.approx(cal[f"residuals_{when}"]["position_rms"], rel=1e-9)
        rot = math.sqrt(np.mean(np.square(res[f"{when}_rotation"])))
        assert rot == pytest.approx(cal[f"residuals_{when}"]["rotation_rms"], rel=1e-9)
