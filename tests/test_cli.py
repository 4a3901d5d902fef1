"""The command line: ``poe2dh convert | dh2poe | verify`` run in-process through cli.main.

Output formats (text table, SPEC section 6 JSON, POE JSON and the seed's
matrix) are read back and checked against the library's own conversion and
forward kinematics.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import poe2dh
import poe2dh.core.dh
import poe2dh.io
import poe2dh.core.poe
from poe2dh.core import lie
from poe2dh.core.poe import ToolPOE, from_tool, length_scale
from poe2dh.formats.poe_matrix import model_from_matrix, parse_matrix
from poe2dh.formats.poe_json import poe_from_json_dict
from poe2dh.formats.dh_json import from_dict
from conftest import cli_run
from test_golden import POE_NOMINAL, matrix_text

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "robots"
TOL = 1e-12

# SPEC section 5: PUMA 560 nominal POE (mm), columns = twists (w; v), last column the tool twist log(M)
PUMA_NOMINAL = matrix_text(POE_NOMINAL, "# PUMA 560 nominal POE model (Okamura & Park 1996), mm; SPEC section 5\n")
# SPEC section 5: expected standard D-H (theta, d, alpha, a), rows base, joints 1-6; tool (theta, d)
PUMA_DH_BASE = [0, 0, 0, 0]
PUMA_DH_JOINTS = [[0, 0, math.pi / 2, 0], [0, 0, 0, 100], [0, -50, math.pi / 2, 150],
                  [math.pi, 20, math.pi / 2, 0], [math.pi, 0, math.pi / 2, 0], [0, 0, math.pi, 0]]
PUMA_DH_TOOL = [0, 0]

TOP_KEYS = {"schema", "robot", "base_link", "tip_link", "convention", "length_unit", "angle_unit",
            "base", "joints", "tool"}
ROW_KEYS = {
    "standard": ({"theta", "d", "alpha", "a"}, {"theta", "d", "alpha", "a"}, {"theta", "d"}),
    "modified": ({"theta", "d"}, {"alpha", "a", "theta", "d"}, {"alpha", "a", "theta", "d"}),
}
TYPE_NAMES = {"R": "revolute", "P": "prismatic", "H": "helical"}


def run(*args, cwd=None):
    return cli_run(*args, cwd=cwd)


def ok(res):
    assert res.returncode == 0, (res.returncode, res.stderr)
    assert "Traceback" not in res.stderr
    return res.stdout


def assert_input_error(res, *fragments):
    assert res.returncode == 2, (res.returncode, res.stdout, res.stderr)
    lines = res.stderr.splitlines()
    assert len(lines) == 1, res.stderr
    assert "Traceback" not in res.stderr
    assert lines[0].startswith("poe2dh: error: "), lines[0]
    for f in fragments:
        assert f in lines[0], (f, lines[0])


@pytest.fixture(scope="module")
def puma(tmp_path_factory):
    p = tmp_path_factory.mktemp("puma") / "puma_nominal.txt"
    p.write_text(PUMA_NOMINAL)
    return p


def _reference(path, **kw):
    """In-process: (source, conversion) of a model file."""
    src = poe2dh.io.load(str(path), **kw)
    return src, poe2dh.convert(src.model, warn=False)


def _q(n, rng, samples=300):
    return rng.uniform(-math.pi, math.pi, (samples, n))


def _fk_close(T, T_ref, reach):
    dp = np.linalg.norm(T[:, :3, 3] - T_ref[:, :3, 3], axis=1).max()
    dr = np.abs(T[:, :3, :3] - T_ref[:, :3, :3]).max()
    assert dp <= TOL * reach, dp / reach
    assert dr <= TOL, dr


def check_dh_json(doc, convention="standard", angle_unit="rad", n=None):
    """SPEC section 6: schema string, field names, types."""
    assert set(doc) == TOP_KEYS
    assert doc["schema"] == "poe2dh/general-dh/v1"
    assert doc["convention"] == convention
    assert doc["angle_unit"] == angle_unit
    for k in ("robot", "base_link", "tip_link", "length_unit"):
        assert isinstance(doc[k], str)
    base_keys, joint_keys, tool_keys = ROW_KEYS[convention]
    assert set(doc["base"]) == base_keys
    assert set(doc["tool"]) == tool_keys
    assert isinstance(doc["joints"], list) and doc["joints"]
    if n is not None:
        assert len(doc["joints"]) == n
    for j in doc["joints"]:
        assert set(j) - {"lower", "upper"} == {"name", "type", "pitch", "scale"} | joint_keys  # limits optional
        assert j["type"] in ("revolute", "prismatic", "helical")
        assert isinstance(j["name"], str)
        if j["type"] != "helical":
            assert j["pitch"] == 0.0
    for row in [doc["base"], doc["tool"], *doc["joints"]]:
        for k, v in row.items():
            if k not in ("name", "type"):
                assert isinstance(v, float) and math.isfinite(v), (k, v)


# ----------------------------------------------------------------------------- convert: text


def test_convert_text_ur5e():
    out = ok(run("convert", ROBOTS / "ur5e.urdf"))
    lines = out.splitlines()
    head = lines[0]
    assert head.startswith("#")
    assert "base_link -> tool0" in head and "lengths in m" in head and "angles in rad" in head
    assert "standard" in head
    cols = lines[1]
    for c in ("theta [rad]", "d [m]", "alpha [rad]", "a [m]"):
        assert c in cols
    rows = [ln.split()[0] for ln in lines[2:]]
    assert rows == ["base", "1", "2", "3", "4", "5", "6", "tool"]
    names = [ln.split()[1] for ln in lines[3:9]]
    assert names == ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                     "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
    assert lines[-1].split()[1] == "tool0" and lines[2].split()[1] == "base_link"


def test_convert_text_puma_matrix_units(puma):
    out = ok(run("convert", puma, "--unit", "mm"))
    lines = out.splitlines()
    assert "lengths in mm" in lines[0] and "angles in rad" in lines[0]
    assert "d [mm]" in lines[1] and "a [mm]" in lines[1]
    assert [ln.split()[0] for ln in lines[2:]] == ["base", "1", "2", "3", "4", "5", "6", "tool"]
    deg = ok(run("convert", puma, "--unit", "mm", "--angles", "deg", "--convention", "modified"))
    dl = deg.splitlines()
    assert "angles in deg" in dl[0] and "modified" in dl[0]
    assert "alpha [deg]" in dl[1] and "theta [deg]" in dl[1]
    assert "90" in dl[3] or "90" in dl[4]


def test_convert_precision_option(puma):
    out = ok(run("convert", puma, "--precision", "3"))
    assert "1.57" in out and "1.5708" not in out


# ----------------------------------------------------------------------------- convert: JSON


@pytest.mark.parametrize("which", ["ur5e", "stanford_arm", "screw_chain", "puma"])
def test_convert_json_schema_and_full_precision(which, puma):
    path = puma if which == "puma" else ROBOTS / f"{which}.urdf"
    out = ok(run("convert", path, "--format", "json"))
    doc = json.loads(out)
    src, conv = _reference(path)
    dh = conv.dh
    check_dh_json(doc, n=dh.n)
    assert [j["name"] for j in doc["joints"]] == list(dh.names)
    assert [j["type"] for j in doc["joints"]] == [TYPE_NAMES[t] for t in dh.types]
    assert (doc["robot"], doc["base_link"], doc["tip_link"], doc["length_unit"]) == (
        dh.robot, dh.base_link, dh.tip_link, dh.length_unit)
    # full precision: the numbers read back are the identical table
    back = from_dict(doc, "cli")
    np.testing.assert_array_equal(back.base, dh.base)
    np.testing.assert_array_equal(back.joints, dh.joints)
    np.testing.assert_array_equal(back.tool, dh.tool)
    np.testing.assert_array_equal(back.pitch, dh.pitch)
    np.testing.assert_array_equal(back.scale, dh.scale)
    assert back.types == dh.types and back.names == dh.names
    for j, row in zip(doc["joints"], dh.joints):
        assert [j["theta"], j["d"], j["alpha"], j["a"]] == [float(x) for x in row]


def test_convert_json_puma_matches_spec(puma):
    doc = json.loads(ok(run("convert", puma, "--format", "json", "--unit", "mm")))
    assert doc["length_unit"] == "mm"
    b = doc["base"]
    np.testing.assert_allclose([b["theta"], b["d"], b["alpha"], b["a"]], PUMA_DH_BASE, atol=1e-12 * 250)
    got = [[j["theta"], j["d"], j["alpha"], j["a"]] for j in doc["joints"]]
    np.testing.assert_allclose(got, PUMA_DH_JOINTS, atol=1e-12 * 250)
    np.testing.assert_allclose([doc["tool"]["theta"], doc["tool"]["d"]], PUMA_DH_TOOL, atol=1e-12 * 250)
    assert all(j["type"] == "revolute" and j["scale"] == 1.0 and j["pitch"] == 0.0 for j in doc["joints"])


@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize("angles", ["rad", "deg"])
@pytest.mark.parametrize("which", ["ur5e", "screw_chain", "puma"])
def test_convention_and_angles_round_trip(convention, angles, which, puma, tmp_path, rng):
    path = puma if which == "puma" else ROBOTS / f"{which}.urdf"
    src, conv = _reference(path)
    out = tmp_path / "table.json"
    res = run("convert", path, "--format", "json", "--convention", convention, "--angles", angles, "-o", out)
    assert ok(res) == ""
    doc = json.loads(out.read_text())
    check_dh_json(doc, convention, angles, n=conv.dh.n)
    if convention == "modified":
        m = poe2dh.to_modified(conv.dh)
        conv_angle = math.degrees if angles == "deg" else float
        assert doc["base"]["theta"] == conv_angle(m.base[0])
        for j, row in zip(doc["joints"], m.joints):
            assert j["alpha"] == conv_angle(row[0]) and j["a"] == row[1]
            assert j["theta"] == conv_angle(row[2]) and j["d"] == row[3]
        assert doc["tool"]["alpha"] == conv_angle(m.tool[0]) and doc["tool"]["a"] == m.tool[1]
    # tables.from_dict reads either convention and unit back to the same FK
    back = from_dict(doc, str(out))
    Q = _q(conv.dh.n, rng)
    reach = length_scale(src.model)
    T_ref = poe2dh.core.dh.fk(conv.dh, Q)
    _fk_close(poe2dh.core.dh.fk(back, Q), T_ref, reach)
    if angles == "rad" and convention == "standard":
        np.testing.assert_array_equal(back.joints, conv.dh.joints)
    # poe2dh dh2poe reads it too
    poe = json.loads(ok(run("dh2poe", out, "--format", "json")))
    _fk_close(poe2dh.core.poe.fk(poe_from_json_dict(poe, "dh2poe"), Q), T_ref, reach)
    # and the D-H JSON is a valid input to convert/verify again
    again = json.loads(ok(run("convert", out, "--format", "json")))
    _fk_close(poe2dh.core.dh.fk(from_dict(again, "again"), Q), T_ref, reach)
    assert ok(run("verify", out)).rstrip().endswith("OK")


# ----------------------------------------------------------------------------- -o, --verify


def test_output_file_and_nothing_on_stdout(tmp_path):
    out = tmp_path / "ur5e.json"
    res = run("convert", ROBOTS / "ur5e.urdf", "--format", "json", "-o", out)
    assert ok(res) == ""
    assert out.read_text() == ok(run("convert", ROBOTS / "ur5e.urdf", "--format", "json"))
    txt = tmp_path / "ur5e.txt"
    assert ok(run("convert", ROBOTS / "ur5e.urdf", "-o", txt)) == ""
    assert txt.read_text() == ok(run("convert", ROBOTS / "ur5e.urdf"))
    assert sorted(f.name for f in tmp_path.iterdir()) == ["ur5e.json", "ur5e.txt"]


def test_convert_verify_good_input(tmp_path, puma):
    assert ok(run("convert", ROBOTS / "ur5e.urdf", "--verify")).startswith("#")
    assert ok(run("convert", ROBOTS / "screw_chain.urdf", "--verify", "--samples", "50")).startswith("#")
    assert ok(run("convert", puma, "--verify", "--format", "json")).lstrip().startswith("{")


def test_convert_verify_impossible_tolerance(tmp_path):
    out = tmp_path / "t.json"
    res = run("convert", ROBOTS / "ur5e.urdf", "--verify", "--tolerance", "1e-30", "-o", out)
    assert res.returncode == 1, res.stderr
    assert len(res.stderr.splitlines()) == 1 and "Traceback" not in res.stderr
    assert "verification failed" in res.stderr
    assert res.stdout == ""
    assert not out.exists()


# ----------------------------------------------------------------------------- verify


VERIFY_KEYS = {"input", "oracle", "robot", "base_link", "tip_link", "joint_types", "samples", "seed", "reach",
               "length_unit", "tolerance", "dh", "poe", "error_bound_relative", "warnings", "ok",
               "rotation_bound", "limits", "cross_checks", "hayati", "near_parallel", "tables"}
ERR_KEYS = {"max_position", "rms_position", "max_position_relative", "max_rotation"}


def test_verify_text():
    out = ok(run("verify", ROBOTS / "ur5e.urdf"))
    assert "oracle: pinocchio-urdf" in out
    assert "D-H table" in out and "POE model" in out and "reach" in out
    assert out.rstrip().splitlines()[-1].endswith("OK")


def test_verify_json(puma):
    doc = json.loads(ok(run("verify", ROBOTS / "ur5e.urdf", "--format", "json", "--samples", "200",
                            "--seed", "7")))
    assert set(doc) == VERIFY_KEYS
    assert set(doc["dh"]) == ERR_KEYS and set(doc["poe"]) == ERR_KEYS and set(doc["hayati"]) == ERR_KEYS
    assert doc["hayati"]["max_position_relative"] <= TOL and doc["near_parallel"] == [] and doc["tables"] == ""
    assert doc["ok"] is True
    assert doc["samples"] == 200 and doc["seed"] == 7
    assert doc["joint_types"] == "RRRRRR"
    assert (doc["base_link"], doc["tip_link"]) == ("base_link", "tool0")
    assert doc["dh"]["max_position_relative"] <= TOL and doc["dh"]["max_rotation"] <= TOL
    assert doc["oracle"].startswith("pinocchio-urdf")
    # the POE matrix has no URDF: the oracle is built from the twists
    doc = json.loads(ok(run("verify", puma, "--format", "json")))
    assert doc["ok"] is True and doc["oracle"].startswith("pinocchio-from-poe")
    doc = json.loads(ok(run("verify", ROBOTS / "screw_chain.urdf", "--format", "json")))
    assert doc["ok"] is True and doc["joint_types"] == "RHRP"


@pytest.mark.parametrize("fmt", ["text", "json"])
def test_verify_impossible_tolerance_exit_1(fmt):
    res = run("verify", ROBOTS / "ur5e.urdf", "--tolerance", "1e-30", "--format", fmt)
    assert res.returncode == 1, res.stderr
    assert "Traceback" not in res.stderr
    if fmt == "json":
        doc = json.loads(res.stdout)
        assert doc["ok"] is False and doc["tolerance"] == 1e-30
    else:
        assert res.stdout.rstrip().endswith("FAILED")


@pytest.mark.parametrize("args", [["--tolerance", "0"], ["--tolerance", "-1"], ["--tolerance", "nan"],
                                  ["--samples", "0"], ["--samples", "-5"]])
def test_verify_bad_options(args):
    assert_input_error(run("verify", ROBOTS / "ur5e.urdf", *args))


# ----------------------------------------------------------------------------- dh2poe


@pytest.fixture(scope="module")
def tables(tmp_path_factory, puma):
    """D-H JSON tables written by ``poe2dh convert``: {name: (path, DHModel)}."""
    d = tmp_path_factory.mktemp("tables")
    out = {}
    for which in ("ur5e", "stanford_arm", "screw_chain", "puma"):
        src = puma if which == "puma" else ROBOTS / f"{which}.urdf"
        p = d / f"{which}.json"
        ok(run("convert", src, "--format", "json", "-o", p))
        out[which] = (p, from_dict(json.loads(p.read_text()), str(p)))
    return out


@pytest.mark.parametrize("which", ["ur5e", "stanford_arm", "screw_chain", "puma"])
@pytest.mark.parametrize("form", ["base", "tool", "local"])
@pytest.mark.parametrize("fmt", ["text", "json", "txt"])
def test_dh2poe_forms_and_formats(which, form, fmt, tables, rng):
    path, dh = tables[which]
    res = run("dh2poe", path, "--form", form, "--format", fmt)
    if fmt == "txt" and form == "local":
        assert_input_error(res, "local")
        return
    out = ok(res)
    Q = _q(dh.n, rng)
    T_ref = poe2dh.core.dh.fk(dh, Q)
    reach = length_scale(poe2dh.dh_to_poe(dh))
    types = "".join(dh.types)
    if fmt == "json":
        doc = json.loads(out)
        assert doc["schema"] == "poe2dh/poe/v1" and doc["form"] == form
        assert [j["name"] for j in doc["joints"]] == list(dh.names)
        model = poe_from_json_dict(doc, "dh2poe")
        assert model.types == dh.types and model.names == dh.names
        assert (model.base_link, model.tip_link) == (dh.base_link, dh.tip_link)
        _fk_close(poe2dh.core.poe.fk(model, Q), T_ref, reach)
    elif fmt == "txt":
        A = parse_matrix(out, "dh2poe")
        assert A.shape == (6, dh.n + 1)
        if form == "base":
            model = model_from_matrix(A, types, "dh2poe")
            assert model_from_matrix(A, None, "dh2poe").types == dh.types  # inferred types agree
        else:
            tool = ToolPOE(A[:, :-1].T, lie.exp(A[:, -1]), dh.types)
            model = from_tool(tool)
        _fk_close(poe2dh.core.poe.fk(model, Q), T_ref, reach)
    else:
        head = {"base": "base (space) form", "tool": "tool (body) form", "local": "local form"}[form]
        assert out.startswith("#") and head in out.splitlines()[0]
        for i, name in enumerate(dh.names):
            assert f"joint {i + 1} {name} (" in out


def test_dh2poe_output_file(tables, tmp_path):
    path, _ = tables["ur5e"]
    out = tmp_path / "poe.json"
    assert ok(run("dh2poe", path, "--format", "json", "-o", out)) == ""
    assert out.read_text() == ok(run("dh2poe", path, "--format", "json"))
    # a POE JSON file is a valid input to convert
    doc = json.loads(ok(run("convert", out, "--format", "json")))
    check_dh_json(doc, n=6)


def test_poe_txt_round_trip_through_convert(tables, tmp_path, rng):
    # dh2poe --format txt writes the seed's matrix, which convert reads back
    path, dh = tables["stanford_arm"]
    m = tmp_path / "stanford.txt"
    ok(run("dh2poe", path, "--format", "txt", "-o", m))
    doc = json.loads(ok(run("convert", m, "--format", "json", "--types", "RRPRRR")))
    Q = _q(dh.n, rng)
    _fk_close(poe2dh.core.dh.fk(from_dict(doc, "x"), Q), poe2dh.core.dh.fk(dh, Q), length_scale(poe2dh.dh_to_poe(dh)))


def test_dh2poe_rejects_non_table(puma, tmp_path):
    assert_input_error(run("dh2poe", puma))
    bad = tmp_path / "bad.json"
    bad.write_text('{"schema": "poe2dh/general-dh/v1", "convention": "standard"}')
    assert_input_error(run("dh2poe", bad))
    bad.write_text("{not json")
    assert_input_error(run("dh2poe", bad))


# ----------------------------------------------------------------------------- bad POE matrices


def _matrix(rows):
    return "\n".join(" ".join(str(x) for x in r) for r in rows) + "\n"


GOOD = [[float(x) for x in line.split()] for line in PUMA_NOMINAL.splitlines()[1:]]


def _bad(kind):
    A = [r[:] for r in GOOD]
    if kind == "five_rows":
        return _matrix(A[:5])
    if kind == "seven_rows":
        return _matrix(A + [A[0]])
    if kind == "one_column":
        return _matrix([r[:1] for r in A])
    if kind == "ragged":
        A[2] = A[2][:-1]
        return _matrix(A)
    if kind == "nan":
        A[3][2] = float("nan")
        return _matrix(A)
    if kind == "inf":
        A[4][1] = float("inf")
        return _matrix(A)
    if kind == "minus_inf":
        A[0][0] = float("-inf")
        return _matrix(A)
    if kind == "zero_twist":
        for r in A:
            r[2] = 0.0
        return _matrix(A)
    if kind == "not_a_number":
        return _matrix(A).replace("250", "2x0", 1)
    if kind == "empty":
        return "# nothing here\n\n"
    raise AssertionError(kind)


@pytest.mark.parametrize("kind", ["five_rows", "seven_rows", "one_column", "ragged", "nan", "inf", "minus_inf",
                                  "zero_twist", "not_a_number", "empty"])
def test_bad_poe_matrix(kind, tmp_path):
    p = tmp_path / "m.txt"
    p.write_text(_bad(kind))
    assert_input_error(run("convert", p))
    assert_input_error(run("verify", p))


@pytest.mark.parametrize("types,fragment", [("RRXRRR", "X"), ("RRRRR", "5"), ("RRRRRRR", "7"), ("RR?RRR", "?")])
def test_bad_types_option(types, fragment, puma):
    assert_input_error(run("convert", puma, "--types", types), fragment)


def test_types_option_mismatch_with_twist(puma):
    # joint 1 is a pure rotation: declaring it prismatic is an error
    assert_input_error(run("convert", puma, "--types", "PRRRRR"))


def test_types_option_on_urdf():
    assert_input_error(run("convert", ROBOTS / "ur5e.urdf", "--types", "RRRRRR"), "--types")


def test_types_option_accepted(puma):
    doc = json.loads(ok(run("convert", puma, "--types", "rrrrrr", "--format", "json")))
    assert [j["type"] for j in doc["joints"]] == ["revolute"] * 6


def test_base_tip_on_matrix(puma):
    assert_input_error(run("convert", puma, "--base", "x"))
