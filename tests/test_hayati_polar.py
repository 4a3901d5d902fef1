"""Hayati's polar rows (theta, a, alpha, beta) are read as the transforms they define and written back Cartesian.

Oracle: the FK of the rows as written in the file, a plain product of
elementary rotations and translations computed here (polar step
``Rz(theta) Tx(a) Rx(alpha) Ry(beta)``, D-H step ``Rz Tz Rx Tx``, Cartesian step
``Tx(x) Ty(y) Rx(alpha) Ry(beta)``), and for files with a source robot that
robot's own POE model.  Two kinds of input: hand-made polar tables (random
rows, mixed with D-H and Cartesian rows, special angles), and the tables the
previous version wrote (tests/data/hayati_polar, README there).
"""

from __future__ import annotations

import csv
import json
import math
import warnings
from pathlib import Path
from unittest import mock

import numpy as np
import pytest
import yaml

from conftest import ROBOTS, cli_run
from poe2dh.conversion.hayati import hayati_to_poe, poe_to_hayati
from poe2dh.core import hayati as hy
from poe2dh.core import poe
from poe2dh.errors import InputNote
import poe2dh.io as registry
from poe2dh.io import hayati_source, load
from test_conversion_properties import angle_diff
from test_hayati import rot, trans

PI = math.pi
DATA = Path(__file__).parent / "data" / "hayati_polar"

#: file -> (source robot, load options) of the tables the previous version wrote (see the README there)
PREVIOUS = {
    "near_parallel.json": (DATA / "near_parallel.urdf", {}),
    "near_parallel.csv": (DATA / "near_parallel.urdf", {}),
    "near_parallel_deg.yaml": (DATA / "near_parallel.urdf", {}),
    "ur5e.json": (ROBOTS / "ur5e.urdf", {}),
    "ur5e_deg.csv": (ROBOTS / "ur5e.urdf", {}),
    "puma560_actual.json": (ROBOTS / "puma560_actual_poe.txt", {"unit": "mm"}),
    "stanford_arm.yaml": (ROBOTS / "stanford_arm.urdf", {}),
    "scara.csv": (ROBOTS / "scara.urdf", {}),
    "ur5e_calibrated.json": (None, {}),
}


# --------------------------------------------------------------------------- the oracle
def row_matrix(row: dict) -> np.ndarray:
    """One step as written (angles in rad): a row with beta is Hayati (x, y or polar theta, a), else D-H."""
    if "beta" not in row:
        return rot("z", row["theta"]) @ trans(z=row["d"]) @ rot("x", row["alpha"]) @ trans(x=row["a"])
    if "x" in row:
        return trans(x=row["x"]) @ trans(y=row["y"]) @ rot("x", row["alpha"]) @ rot("y", row["beta"])
    return rot("z", row["theta"]) @ trans(x=row["a"]) @ rot("x", row["alpha"]) @ rot("y", row["beta"])


def doc_fk(doc: dict, Q: np.ndarray) -> np.ndarray:
    """FK of a table document {base, joints: [{type, scale, pitch, step fields}], tool} at q (N, n)."""
    out = np.empty((len(Q), 4, 4))
    for k, q in enumerate(Q):
        T = row_matrix(doc["base"])
        for j, x in zip(doc["joints"], q):
            x *= j.get("scale", 1.0)
            motion = {"revolute": rot("z", x), "prismatic": trans(z=x),
                      "helical": rot("z", x) @ trans(z=j.get("pitch", 0.0) * x)}[j["type"]]
            T = T @ motion @ row_matrix(j)
        out[k] = T @ rot("z", doc["tool"]["theta"]) @ trans(z=doc["tool"]["d"])
    return out


def in_rad(doc: dict) -> dict:
    """The document with its angles in rad (the file's angle unit undone by multiplying by pi / 180)."""
    if doc.get("angle_unit") != "deg":
        return doc
    def conv(r):
        return {k: v * PI / 180 if k in ("theta", "alpha", "beta") else v for k, v in r.items()}
    return {**doc, "base": conv(doc["base"]), "joints": [conv(j) for j in doc["joints"]], "tool": conv(doc["tool"])}


def parse_csv(text: str) -> dict:
    """A table CSV -> the document: '# angle_unit:' line, header names without units, numeric cells of each row."""
    lines = [ln for ln in text.splitlines() if ln.strip()]
    au = next(ln.split(":")[1].split()[0] for ln in lines if ln.startswith("# angle_unit:"))
    rows = list(csv.reader([ln for ln in lines if not ln.startswith("#")]))
    head = [c.split("[")[0].strip() for c in rows[0]]
    doc = {"angle_unit": au, "joints": []}
    for cells in rows[1:]:
        c = dict(zip(head, cells))
        fields = ("theta", "d") if c["row"] == "tool" else ("theta", "d", "alpha", "a", "x", "y", "beta")
        r = {k: float(c[k]) for k in fields if c.get(k)}
        if c["row"] in ("base", "tool"):
            doc[c["row"]] = r
        else:
            doc["joints"].append({**r, "type": c["type"], "scale": float(c["scale"]), "pitch": float(c["pitch"])})
    return doc


def parse(path: Path) -> dict:
    text = path.read_text()
    doc = json.loads(text) if path.suffix == ".json" else yaml.safe_load(text) if path.suffix == ".yaml" \
        else parse_csv(text)
    return in_rad(doc)


def _read(text: str, name: str):
    """load() of a file named `name` with this text; (source, the InputNote messages it warned)."""
    with mock.patch("poe2dh.textio.files.read_text", lambda p: text), warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        src = load(name)
    return src, [str(x.message) for x in w if issubclass(x.category, InputNote)]


def _fk_error(T, T_ref, L):
    return np.abs(T[:, :3, 3] - T_ref[:, :3, 3]).max() / L, np.abs(T[:, :3, :3] - T_ref[:, :3, :3]).max()


# --------------------------------------------------------------------------- one step
@pytest.mark.parametrize("theta,a,alpha,beta", [
    (0.3, 1.7, -0.4, 0.25), (PI, 0.5, PI, -0.1), (-2.5, 0.0, 0.2, 0.3), (1.0, 2.0, 0.4, PI / 2),
    (-1.2, 0.7, 2.9, -PI / 2), (0.0, 1.0, -0.3, 0.0)])
def test_polar_step_is_the_cartesian_step_and_a_turn(theta, a, alpha, beta):
    """Rz(t) Tx(a) Rx(al) Ry(b) == Tx(x) Ty(y) Rx(al') Ry(b') Rz(turn), al' and b' by the canonical rule
    (beta' = atan2(u_x, |u_yz|), alpha' = atan2(-u_y, u_z)); a = 0, t = pi and beta = +-pi/2 included."""
    x, y, al2, b2, turn = hy.polar_step(theta, a, alpha, beta)
    polar = rot("z", theta) @ trans(x=a) @ rot("x", alpha) @ rot("y", beta)
    cart = trans(x=x) @ trans(y=y) @ rot("x", al2) @ rot("y", b2) @ rot("z", turn)
    assert np.abs(cart - polar).max() < 1e-14
    u = polar[:3, 2]
    assert abs(b2 - math.atan2(u[0], math.hypot(u[1], u[2]))) < 1e-14 and -PI / 2 <= b2 <= PI / 2
    assert angle_diff(al2, math.atan2(-u[1], u[2])) < 1e-14 and -PI < al2 <= PI
    np.testing.assert_allclose([x, y], [a * math.cos(theta), a * math.sin(theta)], rtol=0, atol=1e-15)


# --------------------------------------------------------------------------- hand-made polar tables
def _hand_made(seed: int) -> dict:
    """A table document of random rows: D-H, polar and Cartesian Hayati steps, R/P/H joints, special angles."""
    g = np.random.default_rng(seed)
    unit = float(g.choice([1e-3, 1.0, 1e3]))
    n = int(g.integers(1, 7))

    def angle():
        return float(g.choice([PI, -PI / 2, 0.0, PI / 2])) if g.random() < 0.2 else float(g.uniform(-PI, PI))

    def step():
        kind = g.choice(["dh", "polar", "polar", "cartesian"])
        beta = float(g.choice([PI / 2, -PI / 2])) if g.random() < 0.15 else float(g.uniform(-PI / 2, PI / 2))
        a = 0.0 if g.random() < 0.2 else unit * float(g.uniform(0, 2))
        if kind == "dh":
            return {"theta": angle(), "d": unit * float(g.uniform(-1, 1)), "alpha": angle(), "a": a}
        if kind == "polar":  # a = 0 with theta != 0 too: only the literature's hand would write it
            return {"theta": angle(), "a": a, "alpha": angle(), "beta": beta}
        return {"x": unit * float(g.uniform(-1, 1)), "y": unit * float(g.uniform(-1, 1)), "alpha": angle(),
                "beta": beta}

    joints = []
    for i in range(n):
        t = str(g.choice(["revolute", "prismatic", "helical"]))
        joints.append({"name": f"j{i + 1}", "type": t, "pitch": unit * float(g.uniform(-0.2, 0.2)) if t == "helical"
                       else 0.0, "scale": float(g.uniform(0.5, 2)), **step()})
    doc = {"schema": "poe2dh/general-dh/v1", "robot": f"hand{seed}", "base_link": "b", "tip_link": "t",
           "convention": "hayati", "length_unit": "m", "angle_unit": "rad", "base": step(), "joints": joints,
           "tool": {"theta": angle(), "d": unit * float(g.uniform(-1, 1))}}
    if not any("a" in r and "beta" in r for r in [doc["base"]] + joints):
        doc["base"] = {"theta": 0.4, "a": unit, "alpha": 0.1, "beta": -0.2}  # at least one polar row
    return doc


def _in_deg(doc: dict) -> dict:
    def conv(r):
        return {k: math.degrees(v) if k in ("theta", "alpha", "beta") else v for k, v in r.items()}
    return {**doc, "angle_unit": "deg", "base": conv(doc["base"]), "joints": [conv(j) for j in doc["joints"]],
            "tool": conv(doc["tool"])}


def _old_csv(doc: dict) -> str:
    """The document as the previous version's CSV (step column; theta, d, alpha, a, beta; x, y if any row has them)."""
    cart = any("x" in r for r in [doc["base"]] + doc["joints"])
    fields = ["theta", "d", "alpha", "a"] + (["x", "y"] if cart else []) + ["beta"]
    unit = {"theta": "rad", "alpha": "rad", "beta": "rad"}
    out = ["# convention: hayati", "# length_unit: m",
           "row,name,type,variable,step," + ",".join(f"{k} [{unit.get(k, 'm')}]" for k in fields) + ",pitch,scale"]

    def cells(r):
        return ",".join(repr(r[k]) if k in r else "" for k in fields)

    out.append(f"base,b,,,{'hayati' if 'beta' in doc['base'] else 'dh'},{cells(doc['base'])},,")
    for i, j in enumerate(doc["joints"]):
        out.append(f"{i + 1},{j['name']},{j['type']},,{'hayati' if 'beta' in j else 'dh'},{cells(j)},"
                   f"{j['pitch']!r},{j['scale']!r}")
    out.append(f"tool,t,,,,{cells(doc['tool'])},,")
    return "\n".join(out) + "\n"


def test_hand_made_polar_tables_read_as_the_transforms_they_define():
    for seed in range(40):
        doc = _hand_made(seed)
        polar_rows = [lb for lb, r in zip(["base"] + [j["name"] for j in doc["joints"]], [doc["base"]] + doc["joints"])
                      if "a" in r and "beta" in r]
        n = len(doc["joints"])
        Q = np.random.default_rng(seed).uniform(-PI, PI, (20, n))
        T_ref = doc_fk(doc, Q)
        unit = max(abs(v) for r in [doc["base"], doc["tool"]] + doc["joints"] for k, v in r.items()
                   if k in ("a", "d", "x", "y")) + 1e-3
        L = max(unit, 2 * PI * unit)  # the reach, prismatic travel and helical rise included, to a factor
        tables = []
        for text, name in ((json.dumps(doc), "t.json"), (json.dumps(_in_deg(doc)), "t.json"),
                           (json.dumps(doc), "t.yaml"), (_old_csv(doc), "t.csv")):
            src, notes = _read(text, name)
            assert len(notes) == 1 and notes[0].startswith(f"{name}: hayati rows {', '.join(polar_rows)} ")
            t = src.hayati
            assert t.kinds == tuple("hayati" if "beta" in r else "dh" for r in [doc["base"]] + doc["joints"])
            dp, dr = _fk_error(hy.fk(t, Q), T_ref, L)
            assert dp <= 1e-12 and dr <= 1e-12, (seed, name, dp, dr)
            tables.append(t)
            # written back: Cartesian rows, no note on the second read, and byte-identical from then on
            out = registry.export(hayati_source(src), "json", "hayati")
            assert cartesian(json.loads(out))
            again, notes2 = _read(out, "u.json")
            assert notes2 == [] and registry.export(hayati_source(again), "json", "hayati") == out
        for t in tables[1:]:  # the same rows whichever format carried them (deg to rounding)
            np.testing.assert_allclose(np.vstack([t.base, t.joints]), np.vstack([tables[0].base, tables[0].joints]),
                                       rtol=0, atol=1e-12 * L)
        # and the library's rows, as to_dataframe gives them
        rows = [{"row": "base", "kind": "hayati" if "beta" in doc["base"] else "dh", **doc["base"]}]
        rows += [{"row": j["name"], "kind": "hayati" if "beta" in j else "dh", **j, "type": j["type"][0].upper()}
                 for j in doc["joints"]]
        rows.append({"row": "tool", "kind": "tool", **doc["tool"]})
        with pytest.warns(InputNote, match="polar form"):
            t = hy.from_rows(rows)
        np.testing.assert_array_equal(np.vstack([t.base, t.joints]), np.vstack([tables[0].base, tables[0].joints]))


# --------------------------------------------------------------------------- tables the previous version wrote
def _source(name: str):
    path, opts = PREVIOUS[name]
    return None if path is None else load(str(path), **opts)


@pytest.mark.parametrize("name", sorted(PREVIOUS))
def test_tables_written_by_the_previous_version(name):
    path = DATA / name
    doc = parse(path)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        src = load(str(path))
    notes = [str(x.message) for x in w if issubclass(x.category, InputNote)]
    labels = ["base"] + list(src.hayati.names)
    hayati_rows = [lb for lb, r in zip(labels, [doc["base"]] + doc["joints"]) if "beta" in r]
    assert len(notes) == 1 and notes[0].startswith(f"{path}: hayati rows {', '.join(hayati_rows)} "), notes
    t = src.hayati
    assert t.kinds == tuple("hayati" if "beta" in r else "dh" for r in [doc["base"]] + doc["joints"])
    n = t.n
    Q = np.random.default_rng(0).uniform(-PI, PI, (30, n))
    L = poe.length_scale(src.model)
    dp, dr = _fk_error(hy.fk(t, Q), doc_fk(doc, Q), L)
    assert dp <= 1e-12 and dr <= 1e-12, (dp, dr)
    source = _source(name)
    robot = source.model if source is not None else hayati_to_poe(t)
    if source is not None:
        dp, dr = _fk_error(hy.fk(t, Q), poe.fk(robot, Q), L)
        assert dp <= 1e-12 and dr <= 1e-12, (dp, dr)
    # the rows land on the canonical table of the same robot (to the rounding of the file's numbers)
    canon = poe_to_hayati(robot)
    assert canon.kinds == t.kinds
    for k in range(n + 1):
        (kind, p), (_, c) = t.step(k), canon.step(k)
        lengths, angles = ([0, 1], [2, 3]) if kind == "hayati" else ([1, 3], [0, 2])
        assert np.abs(p[lengths] - c[lengths]).max() <= 1e-12 * L, (k, p, c)
        assert angle_diff(p[angles], c[angles]).max() <= 1e-9, (k, p, c)
    assert angle_diff(t.tool[0], canon.tool[0]) <= 1e-9 and abs(t.tool[1] - canon.tool[1]) <= 1e-12 * L
    # written back in its own format and angle unit: Cartesian rows, then byte-identical
    fmt = path.suffix[1:]
    out = registry.export(hayati_source(src), fmt, "hayati", doc.get("angle_unit", "rad"))
    assert "Rz(theta) Tx(a)" not in out and cartesian(parse_text(out, fmt))
    again, notes2 = _read(out, f"again.{fmt}")
    assert notes2 == [] and registry.export(hayati_source(again), fmt, "hayati", doc.get("angle_unit", "rad")) == out


def parse_text(text: str, fmt: str) -> dict:
    return json.loads(text) if fmt == "json" else yaml.safe_load(text) if fmt == "yaml" else parse_csv(text)


def cartesian(doc: dict) -> bool:
    """Every Hayati row (a row with beta) of the document has x and y, and neither theta nor a."""
    rows = [r for r in [doc["base"]] + doc["joints"] if "beta" in r]
    return bool(rows) and all({"x", "y"} <= r.keys() and not {"theta", "a"} & r.keys() for r in rows)


def test_cli_says_in_one_line_that_polar_rows_were_rewritten(tmp_path):
    out = tmp_path / "o.json"
    r = cli_run("convert", DATA / "ur5e_calibrated.json", "--convention", "hayati", "--format", "json", "-o", out)
    assert r.returncode == 0, r.stderr
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("poe2dh: warning: ") and "polar form (theta, a)" in lines[0]
    assert "rewritten as x, y" in lines[0] and "same robot" in lines[0]
    d = json.loads(out.read_text())
    assert "x" in d["base"] and "theta" not in d["base"]
    r = cli_run("verify", DATA / "ur5e_calibrated.json", "--samples", "20")
    assert r.returncode == 0 and r.stderr.count("polar form") == 1, r.stderr
