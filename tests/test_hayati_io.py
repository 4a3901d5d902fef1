"""The parallel-safe (hayati) table through every export, its readers and the CLI.

Oracle: Pinocchio's own parse of each source URDF.  Every export of the
hayati table is read back by the format's reader -- poe2dh's for json, csv,
yaml; Pinocchio for urdf; roboticstoolbox-python for rtb; the MATLAB
toolbox's documented rigidBodyTree rules for matlab -- and must have the
source's FK to 1e-12 x reach.  The near-parallel arm (two z-axes 3.6e-4 rad
apart, standard D-H |d| ~ 570 m) is where the hayati table is the point: its
standard table loses ~5e-13 x reach, the hayati one stays at rounding.
"""

from __future__ import annotations

import json
import re
from unittest import mock

import numpy as np
import pytest

from poe2dh import cli
from poe2dh.conversion.hayati import hayati_from_dh, poe_to_hayati
from poe2dh.io import convert
from poe2dh.core import hayati
from poe2dh.core.poe import fk as poe_fk, length_scale
from poe2dh.errors import InputError
import poe2dh.io as registry
from poe2dh.io import hayati_source, load
from test_exporters import (
    PINOCCHIO_READABLE,
    _rtb_python,
    rtb_fkine,
    configurations,
    errors,
    matlab_tree_fk,
    oracle,
    pin_fk_urdf,
)

TOL = 1e-12

NEAR_PARALLEL = """<?xml version="1.0"?>
<robot name="near_parallel">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/><link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.05 0.1 0.2" rpy="1.5708 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.4 0.02 0.01" rpy="0.0003 -0.0002 0.1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j4" type="prismatic"><parent link="l3"/><child link="l4"/>
    <origin xyz="0.3 0.01 0.02" rpy="0.0001 0.0002 0"/><axis xyz="0 0 1"/><limit lower="-0.1" upper="0.1" effort="1" velocity="1"/></joint>
  <joint name="jt" type="fixed"><parent link="l4"/><child link="tool"/>
    <origin xyz="0.01 0.02 0.1" rpy="0.1 0.2 0.3"/></joint>
</robot>
"""


@pytest.fixture(scope="module")
def near_parallel(tmp_path_factory):
    p = tmp_path_factory.mktemp("np") / "near_parallel.urdf"
    p.write_text(NEAR_PARALLEL)
    return p


def _sources(near_parallel):
    return [load(str(p)) for p in PINOCCHIO_READABLE] + [load(str(near_parallel))]


def _read_text(text: str, name: str):
    with mock.patch("poe2dh.textio.files.read_text", lambda p: text):
        return load(name)


def test_near_parallel_robot_is_where_standard_dh_is_ill_conditioned(near_parallel):
    src = load(str(near_parallel))
    conv = convert(src.model, warn=False)
    reach = length_scale(src.model)
    assert np.abs(conv.dh.joints[:, 1]).max() > 100 * reach  # d runs off
    table = poe_to_hayati(src.model)
    assert table.kinds[2:4] == ("hayati", "hayati")
    assert np.abs(table.joints[:, 1]).max() < 2 * reach and table.joints[2, 3] != 0  # a small, beta used


@pytest.mark.parametrize("angles", ["rad", "deg"])
def test_machine_tables_read_back_exactly_and_byte_identically(angles, near_parallel):
    for src in _sources(near_parallel):
        table = hayati_source(src)
        Q = configurations(src, 50)
        T_ref = oracle(src, Q)
        reach = length_scale(src.model)
        for fmt in ("json", "csv", "yaml"):
            text = registry.export(table, fmt, "hayati", angles)
            back = _read_text(text, f"t.{fmt}")
            assert back.dh is None and back.hayati is not None, fmt
            assert back.hayati.kinds == table.kinds and back.hayati.names == src.model.names
            assert (back.hayati.base_link, back.hayati.tip_link, back.model.length_unit) == \
                (src.model.base_link, src.model.tip_link, "m")
            for what, T in (("table", hayati.fk(back.hayati, Q)), ("POE", poe_fk(back.model, Q))):
                dp, rot = errors(T, T_ref, reach)
                assert dp < TOL and rot < TOL, (src.path, fmt, angles, what, dp, rot)
            assert registry.export(hayati_source(back), fmt, "hayati", angles) == text, (src.path, fmt)


def test_step_column_in_every_table_for_people(near_parallel):
    src = load(str(near_parallel))
    table = hayati_source(src)
    want = list(table.kinds)  # base, j1..j4
    for fmt, sep in (("text", None), ("markdown", "|"), ("latex", "&"), ("csv", ",")):
        text = registry.export(table, fmt, "hayati")
        lines = [ln for ln in text.splitlines() if re.match(r"^\|? ?(base|[1-4])\b", ln.strip(" |"))]
        got = []
        for ln in lines[:5]:
            cells = ln.split() if sep is None else [c.strip() for c in ln.strip("|").split(sep)]
            got.append(next(c for c in cells if c in ("dh", "hayati")))
        assert got == want, (fmt, got)
        assert "step" in text and ("beta" in text.lower() or "β" in text)


def test_urdf_export_parsed_by_pinocchio(near_parallel):
    for src in _sources(near_parallel):
        Q = configurations(src, 50)
        text = registry.export(hayati_source(src), "urdf", "hayati")
        T = pin_fk_urdf(text, src.model.base_link, src.model.tip_link, src.model.names, Q)
        dp, rot = errors(T, oracle(src, Q), length_scale(src.model))
        assert dp < TOL and rot < TOL, (src.path, dp, rot)
        # every origin is an exact rpy of the form (alpha, 0, theta) or (0, beta, 0)
        for rpy in re.findall(r'rpy="([^"]*)"', text):
            r, p, y = map(float, rpy.split())
            assert p == 0 or (r == 0 and y == 0), rpy


@pytest.mark.parametrize("angles", ["rad", "deg"])
def test_matlab_script_by_the_documented_toolbox_rules(angles, near_parallel):
    for src in _sources(near_parallel):
        script = registry.export(hayati_source(src), "matlab", "hayati", angles)
        Q = configurations(src, 50)
        T = matlab_tree_fk(script, src.model.tip_link, Q)
        dp, rot = errors(T, oracle(src, Q), length_scale(src.model))
        assert dp < TOL and rot < TOL, (src.path, dp, rot)
        assert re.findall(r"rigidBodyJoint\('([^']*)', '(?:revolute|prismatic)'\)", script) == list(src.model.names)


def test_rtb_script_executed_by_roboticstoolbox(near_parallel, tmp_path):
    exe = _rtb_python()
    if exe is None:
        pytest.fail("roboticstoolbox-python is a test dependency (pip install -e '.[test]', or set POE2DH_RTB_PYTHON "
                    "to a python that has it)")
    jobs = []
    for k, src in enumerate(_sources(near_parallel)):
        for angles in ("rad", "deg"):
            script = tmp_path / f"r{k}_{angles}.py"
            script.write_text(registry.export(hayati_source(src), "rtb", "hayati", angles))
            jobs.append((src, configurations(src, 20), script))
    for (src, Q, script), T in zip(jobs, rtb_fkine(exe, [(s, Q) for _, Q, s in jobs], tmp_path)):
        dp, rot = errors(T, oracle(src, Q), length_scale(src.model))
        assert dp < TOL and rot < TOL, (script.name, dp, rot)


def test_export_of_a_dh_table_in_hayati_is_the_canonical_table(near_parallel):
    ur = load(str(PINOCCHIO_READABLE[-1]))
    dh = convert(ur.model).dh
    assert registry.export(dh, "json", "hayati") == registry.export(hayati_from_dh(dh), "json", "hayati")
    # and a HayatiModel written in a D-H convention is its standard table
    text = registry.export(hayati_source(ur), "json", "standard")
    assert json.loads(text)["convention"] == "standard"


def test_cli_round_trip_hayati_standard_hayati_is_the_same_robot(near_parallel, tmp_path, capsys):
    h1, std, h2 = (str(tmp_path / n) for n in ("h1.json", "std.json", "h2.json"))
    assert cli.main(["convert", str(near_parallel), "--convention", "hayati", "--format", "json", "-o", h1,
                     "--verify"]) == 0
    again = tmp_path / "again.json"
    assert cli.main(["convert", h1, "--convention", "hayati", "--format", "json", "-o", str(again)]) == 0
    assert again.read_bytes() == open(h1, "rb").read()  # json -> json keeps the table as read
    assert cli.main(["convert", h1, "--format", "json", "-o", std]) == 0
    assert json.loads(open(std).read())["convention"] == "standard"
    assert cli.main(["convert", std, "--convention", "hayati", "--format", "json", "-o", h2]) == 0
    capsys.readouterr()
    assert cli.main(["compare", h1, h2]) == 0
    assert capsys.readouterr().out.startswith("SAME")
    assert cli.main(["compare", str(near_parallel), h1]) == 0
    assert capsys.readouterr().out.startswith("SAME")


def test_length_unit_scales_every_length_of_a_hayati_table(near_parallel, tmp_path):
    """convert --convention hayati --length-unit mm: a Hayati step's crossing point (x, y) is a length too.
    The table written in mm, read back, has the FK of the metre model times 1000 (oracle: the POE model)."""
    out = tmp_path / "mm.json"
    assert cli.main(["convert", str(near_parallel), "--convention", "hayati", "--length-unit", "mm", "--format",
                     "json", "-o", str(out)]) == 0
    m, mm = load(str(near_parallel)), load(str(out))
    assert "hayati" in mm.hayati.kinds and mm.model.length_unit == "mm"
    Q = np.random.default_rng(3).uniform(-3, 3, (50, m.model.n))
    Q[:, 3] *= 0.1 / 3  # the prismatic joint moves in m: in mm its variable is 1000 times larger
    Qmm = Q.copy()
    Qmm[:, 3] *= 1000.0
    T, Tmm = poe_fk(m.model, Q), hayati.fk(mm.hayati, Qmm)
    assert np.abs(Tmm[:, :3, 3] - 1000.0 * T[:, :3, 3]).max() < TOL * 1000.0 * length_scale(m.model)
    assert np.abs(Tmm[:, :3, :3] - T[:, :3, :3]).max() < TOL


def test_verify_reports_both_tables_on_a_near_parallel_robot(near_parallel, capsys):
    assert cli.main(["verify", str(near_parallel), "--samples", "200"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"^hayati\s", out, re.M), out
    assert re.search(r"^standard D-H limited to \S+ x reach by joints 2, 3; hayati exact", out, re.M), out
    assert cli.main(["verify", str(near_parallel), "--samples", "200", "--format", "json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["hayati"]["max_position_relative"] < TOL and rep["near_parallel"] == ["joints 2, 3"]
    assert rep["dh"]["max_position_relative"] > 100 * rep["hayati"]["max_position_relative"]
    assert rep["tables"].startswith("standard D-H limited to")


def test_verify_of_a_well_conditioned_robot_has_no_tables_line(capsys):
    assert cli.main(["verify", str(PINOCCHIO_READABLE[0]), "--samples", "50"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"^hayati\s", out, re.M) and "limited to" not in out


def _doc(**rows):
    doc = {"schema": "poe2dh/general-dh/v1", "convention": "hayati", "length_unit": "m", "angle_unit": "rad",
           "base": {"x": 0.0, "y": 0.0, "alpha": 0.0, "beta": 0.0},
           "joints": [{"name": "j1", "type": "revolute", "x": 0.5, "y": 0.3, "alpha": 0.1, "beta": 0.2}],
           "tool": {"theta": 0.0, "d": 0.1}}
    doc.update(rows)
    return json.dumps(doc)


def test_json_row_kind_follows_beta():
    t = _read_text(_doc(), "t.json").hayati
    assert t.kinds == ("hayati", "hayati")
    t = _read_text(_doc(base={"theta": 0.0, "d": 0.2, "alpha": 0.0, "a": 0.0}), "t.json").hayati
    assert t.kinds == ("dh", "hayati") and t.base[1] == 0.2
    T = hayati.fk(t, np.zeros(1))
    # Tz(0.2) Tx(0.5) Ty(0.3) Rx(0.1) Ry(0.2) Tz(0.1): by hand
    c, s = np.cos(0.1), np.sin(0.1)
    z = np.array([np.sin(0.2), -s * np.cos(0.2), c * np.cos(0.2)])
    assert np.allclose(T[:3, 3], np.array([0.5, 0.3, 0.2]) + 0.1 * z, atol=1e-15)


@pytest.mark.parametrize("bad,match", [
    (dict(joints=[{"name": "j1", "type": "revolute", "theta": 0.0, "d": 0.1, "a": 0.5, "alpha": 0.1, "beta": 0.2}]),
     r"joints\[0\]: a hayati step .* has no 'd'"),
    (dict(joints=[{"name": "j1", "type": "revolute", "theta": 0.0, "a": 0.5, "alpha": 0.1}]),
     r"joints\[0\]: .*'d'"),
    (dict(joints=[{"name": "j1", "type": "revolute", "x": 0.5, "y": 0.0, "alpha": 0.1}]),
     r"joints\[0\]: a row with x, y is a hayati step and needs 'beta'"),
    (dict(joints=[{"name": "j1", "type": "revolute", "x": 0.5, "alpha": 0.1, "beta": 0.2}]),
     r"joints\[0\]: .*'y'"),
    (dict(base={"x": 0.0, "y": 0.0, "theta": 0.0, "alpha": 0.0, "beta": 0.0}),
     r"base: a hayati step has x, y \(its crossing point\) or Hayati's polar theta, a, not both"),
    (dict(convention="hayat"), r"unknown convention 'hayat'"),
])
def test_bad_json_rows_name_the_row(bad, match):
    with pytest.raises(InputError, match=match):
        _read_text(_doc(**bad), "t.json")


def test_bad_csv_rows_name_the_line(near_parallel):
    text = registry.export(hayati_source(load(str(near_parallel))), "csv", "hayati")
    lines = text.splitlines()
    k = next(i for i, ln in enumerate(lines) if ln.startswith("2,"))
    cells = lines[k].split(",")
    bad = list(cells)
    bad[6] = "0.3"  # a d in a hayati row
    with pytest.raises(InputError, match=rf"t.csv:{k + 1}: a hayati step has no d"):
        _read_text("\n".join(lines[:k] + [",".join(bad)] + lines[k + 1:]) + "\n", "t.csv")
    bad = list(cells)
    bad[5] = "0.1"  # a theta beside x, y: polar or Cartesian is then unknown
    with pytest.raises(InputError, match=rf"t.csv:{k + 1}: a hayati step has x, y .* or Hayati's polar theta, a, "
                                         "not both"):
        _read_text("\n".join(lines[:k] + [",".join(bad)] + lines[k + 1:]) + "\n", "t.csv")
    j = next(i for i, ln in enumerate(lines) if ln.startswith("1,"))
    assert lines[j].split(",")[4] == "dh"
    bad = lines[j].split(",")
    bad[9] = "0.2"  # an x in a dh row
    with pytest.raises(InputError, match=rf"t.csv:{j + 1}: a dh step has no x"):
        _read_text("\n".join(lines[:j] + [",".join(bad)] + lines[j + 1:]) + "\n", "t.csv")
    bad = list(cells)
    bad[4] = "hayat"
    with pytest.raises(InputError, match=rf"t.csv:{k + 1}: unknown step 'hayat'"):
        _read_text("\n".join(lines[:k] + [",".join(bad)] + lines[k + 1:]) + "\n", "t.csv")
    std = registry.export(convert(load(str(near_parallel)).model, warn=False).dh, "csv").replace(
        "variable,", "variable,step,").replace("standard", "standard", 1)
    with pytest.raises(InputError, match="has no step column"):
        _read_text(std, "t.csv")


def test_cli_hayati_with_like_is_one_line_exit_2(near_parallel, tmp_path, capsys):
    like = tmp_path / "like.json"
    like.write_text(registry.export(convert(load(str(near_parallel)).model, warn=False).dh, "json"))
    assert cli.main(["convert", str(near_parallel), "--convention", "hayati", "--like", str(like)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--like" in err
