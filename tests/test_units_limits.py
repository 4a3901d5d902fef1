"""Length units (conversion of measurements and tables) and joint limits and names in every export that holds them.

Expected values come from the robot files themselves (the URDF's <limit> numbers, the exact decimal
factors between units) and from independent tools (roboticstoolbox-python runs the rtb script), never
from the code under test.
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess

import numpy as np
import pytest

from conftest import ROBOTS
from test_exporters import _rtb_python
from poe2dh import cli
from poe2dh.calibration.fit import calibrate
from poe2dh.calibration.measurements import (Measurements, measurements_csv, parse_measurements, perturb,
                                             simulate)
from poe2dh.core import dh as dhmod, poe
from poe2dh.core.units import METRES_PER, length_factor
from poe2dh.errors import InputError, ModelError
from poe2dh.formats.dh_csv import dh_from_csv
from poe2dh.formats.dh_json import from_dict
from poe2dh.formats.dh_yaml import load_yaml
from poe2dh.io import convert, export, load
from poe2dh.formats.urdf.reader import load_chain

UR5E, STANFORD, SCARA = (str(ROBOTS / f) for f in ("ur5e.urdf", "stanford_arm.urdf", "scara.urdf"))
TWO_PI = 6.283185307179586  # the UR5e URDF's limits, as written in the file


def run(argv, capsys):
    code = cli.main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def table(path):
    src = load(path)
    return src, convert(src).dh


# ------------------------------------------------------------------ one table of units

def test_one_table_of_units():
    from poe2dh.checks import compare

    assert not hasattr(compare, "UNIT_METRES")  # compare uses core.units.METRES_PER, not a copy
    assert (METRES_PER["mm"], METRES_PER["cm"], METRES_PER["in"]) == (1e-3, 1e-2, 0.0254)
    assert length_factor("m", "mm") == 1000.0 and length_factor("in", "mm") == pytest.approx(25.4, rel=1e-15)
    with pytest.raises(InputError, match="pass --unit"):
        length_factor("", "mm", "robot.txt")
    with pytest.raises(InputError, match="unknown length unit 'furlong'"):
        length_factor("m", "furlong")


# ------------------------------------------------------------------ convert --length-unit

@pytest.mark.parametrize("path", [UR5E, STANFORD, SCARA])
@pytest.mark.parametrize("unit, per_m", [("mm", 1000.0), ("cm", 100.0), ("in", 1 / 0.0254)])
def test_convert_length_unit_scales_fk_and_limits(path, unit, per_m, tmp_path, capsys):
    out = tmp_path / f"t_{unit}.json"
    code, _, err = run(["convert", path, "--format", "json", "--length-unit", unit, "-o", str(out)], capsys)
    assert code == 0 and f"lengths converted from m to {unit}" in err and len(err.strip().splitlines()) == 1
    t = from_dict(json.loads(out.read_text()), str(out))
    assert t.length_unit == unit
    src = load(path)
    Q = poe.sample_configurations(src.model, 200, np.random.default_rng(1), *src.limits)
    T_m, T_u = poe.fk(src.model, Q), dhmod.fk(t, Q_scaled := _q_in(Q, src.model.types, per_m))
    L = poe.length_scale(src.model) * per_m
    assert np.abs(T_u[:, :3, 3] - per_m * T_m[:, :3, 3]).max() <= 1e-13 * L
    assert np.abs(T_u[:, :3, :3] - T_m[:, :3, :3]).max() <= 1e-13
    # limits in q's unit: radians unchanged, prismatic limits in the new unit (from the URDF's numbers)
    chain = load_chain(path)
    for i, ty in enumerate(t.types):
        k = per_m if ty == "P" else 1.0
        assert t.lower[i] == pytest.approx(chain.lower[i] * k, rel=1e-15, abs=0)
        assert t.upper[i] == pytest.approx(chain.upper[i] * k, rel=1e-15, abs=0)
    assert np.all(Q_scaled >= t.lower) and np.all(Q_scaled <= t.upper)


def _q_in(Q, types, k):
    Q = Q.copy()
    Q[:, [i for i, t in enumerate(types) if t == "P"]] *= k
    return Q


def test_length_unit_urdf_output_is_metres_again(tmp_path, capsys):
    """A table in mm written as URDF: lengths and prismatic limits back in metres, the same robot."""
    out = tmp_path / "stanford_dh.urdf"
    code, _, _ = run(["convert", STANFORD, "--format", "urdf", "--length-unit", "mm", "-o", str(out)], capsys)
    assert code == 0
    back, orig = load_chain(str(out)), load_chain(STANFORD)
    np.testing.assert_array_equal(back.lower, orig.lower)
    np.testing.assert_array_equal(back.upper, orig.upper)
    Q = poe.sample_configurations(orig.model, 200, np.random.default_rng(2), orig.lower, orig.upper)
    dp = np.abs(poe.fk(back.model, Q) - poe.fk(orig.model, Q))[:, :3, 3].max()
    assert dp <= 1e-13 * poe.length_scale(orig.model)
    assert back.model.names == orig.model.names


def test_length_unit_needs_a_known_unit(tmp_path, capsys):
    m = tmp_path / "arm.txt"
    m.write_text((ROBOTS / "puma560_nominal_poe.txt").read_text().replace("length_unit", "note"))
    code, out, err = run(["convert", str(m), "--types", "RRRRRR", "--length-unit", "mm"], capsys)
    assert code == 2 and not out and "pass --unit" in err and len(err.splitlines()) == 1
    code, out, _ = run(["convert", str(m), "--types", "RRRRRR", "--unit", "m", "--length-unit", "mm",
                        "--format", "json"], capsys)
    assert code == 0 and json.loads(out)["length_unit"] == "mm"
    code, out, err = run(["convert", UR5E, "--length-unit", "furlong"], capsys)
    assert code == 2 and not out and "unknown length unit 'furlong'" in err


# ------------------------------------------------------------------ calibration: measurements in another unit

@pytest.mark.parametrize("path, seed", [(UR5E, 0), (STANFORD, 4)])
def test_calibration_in_mm_equals_calibration_in_m(path, seed):
    """The same data written in mm against the metre URDF: the same actual table (1e-9 relative)."""
    chain = load_chain(path)
    g = np.random.default_rng(seed)
    truth = perturb(chain.model, 1e-2, g)
    Q = poe.sample_configurations(chain.model, 120, g, chain.lower, chain.upper)
    L = poe.length_scale(chain.model)
    meas_m = simulate(truth, Q, 1e-5 * L, rng=g)
    lines = ["q" + str(i + 1) for i in range(chain.model.n)] + ["x [mm]", "y [mm]", "z [mm]", "qw", "qx", "qy", "qz"]
    from poe2dh.calibration.measurements import matrix_to_quaternion

    qmm = _q_in(meas_m.q, chain.model.types, 1000.0)
    rows = np.hstack([qmm, meas_m.p * 1000.0, matrix_to_quaternion(meas_m.R)])
    text = ",".join(lines) + "\n" + "\n".join(",".join(repr(float(v)) for v in r) for r in rows) + "\n"
    meas_mm = parse_measurements(text, "poses_mm.csv", chain.model.n)
    meas_m = parse_measurements(measurements_csv(meas_m), "poses_m.csv", chain.model.n)  # the same rotations
    assert meas_mm.length_unit == "mm" and meas_m.length_unit == "m"
    a, b = calibrate(chain.model, meas_m), calibrate(chain.model, meas_mm)
    assert a.converged and b.converged and b.actual.length_unit == "m"
    for x, y in ((a.dh.joints, b.dh.joints), (a.dh.base, b.dh.base), (a.dh.tool, b.dh.tool)):
        assert np.abs(x - y).max() <= 1e-9 * max(1.0, np.abs(x).max())
    assert np.abs(a.actual.twists - b.actual.twists).max() <= 1e-9
    assert np.abs(a.actual.M - b.actual.M).max() <= 1e-9 * L
    assert "lengths converted from mm to m" in b.to_text() and not a.unit_note
    assert b.to_dict()["measurement_unit_note"] == b.unit_note
    assert b.after.position_rms == pytest.approx(a.after.position_rms, rel=1e-6)  # reported in the model's m


def test_calibration_unknown_measurement_unit_is_refused():
    chain = load_chain(UR5E)
    m = Measurements(np.zeros((40, 6)), np.zeros((40, 3)), None, "furlong", "m.csv")
    with pytest.raises(InputError, match=r"m\.csv: unknown length unit 'furlong'"):
        calibrate(chain.model, m)


# ------------------------------------------------------------------ limits in the table files

@pytest.mark.parametrize("fmt, reader", [
    ("json", lambda s, w: from_dict(json.loads(s), w)),
    ("yaml", lambda s, w: from_dict(load_yaml(s, w), w)),
    ("csv", dh_from_csv),
])
@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize("angles", ["rad", "deg"])
def test_table_limits_read_back(fmt, reader, convention, angles):
    for path in (UR5E, STANFORD):
        chain = load_chain(path)
        _, dh = table(path)
        text = export(dh, fmt, convention, angles)
        back = reader(text, f"t.{fmt}")
        np.testing.assert_allclose(back.lower, chain.lower, rtol=1e-15, atol=0)
        np.testing.assert_allclose(back.upper, chain.upper, rtol=1e-15, atol=0)
        if angles == "rad":
            np.testing.assert_array_equal(back.lower, chain.lower)
        assert back.names == chain.model.names
        assert export(back, fmt, convention, angles) == text  # a second write is byte-identical


def test_json_limits_in_the_joint_variable_unit():
    _, dh = table(STANFORD)
    doc = json.loads(export(dh, "json", angle_unit="deg"))
    j1, j3 = doc["joints"][0], doc["joints"][2]
    assert j1["upper"] == pytest.approx(170.0, rel=1e-14)  # 2.967... rad in the URDF is 170 deg
    assert (j3["lower"], j3["upper"]) == (0.0, 0.5)  # prismatic: metres, never degrees


def test_limits_optional_and_partial():
    _, dh = table(UR5E)
    doc = json.loads(export(dh, "json"))
    for j in doc["joints"]:
        del j["lower"], j["upper"]
    assert from_dict(doc, "old.json").lower is None  # files without limits read as before
    doc["joints"][1]["upper"] = 1.0
    t = from_dict(doc, "partial.json")
    assert t.lower[1] == -math.inf and t.upper[1] == 1.0 and t.upper[0] == math.inf
    again = json.loads(export(t, "json"))
    assert "lower" not in again["joints"][1] and again["joints"][1]["upper"] == 1.0
    assert "upper" not in again["joints"][0]
    doc["joints"][1]["lower"] = 2.0
    with pytest.raises(ModelError, match=r"bad\.json: .*joint 2 has limits \[2\.0, 1\.0\]"):
        from_dict(doc, "bad.json")
    doc["joints"][1]["lower"] = "low"
    with pytest.raises(InputError, match=r"joints\[1\]: field 'lower' must be a number"):
        from_dict(doc, "bad.json")


def test_csv_limit_columns():
    _, dh = table(STANFORD)
    text = export(dh, "csv")
    header = next(l for l in text.splitlines() if not l.startswith("#"))
    assert header.endswith(",lower,upper")
    assert ",0.0,0.5" in text.splitlines()[[l.startswith("3,") for l in text.splitlines()].index(True)]
    plain = export(convert(load(STANFORD).model).dh, "csv")  # no limits: the columns are not written
    assert "lower" not in plain


# ------------------------------------------------------------------ MATLAB and URDF writers

def test_matlab_position_limits_and_names():
    for angles in ("rad", "deg"):
        _, dh = table(STANFORD)
        text = export(dh, "matlab", angle_unit=angles)
        lims = re.findall(r"joint\.PositionLimits = \[(\S+) (\S+)\];", text)
        assert len(lims) == 6
        if angles == "rad":
            assert lims[2] == ("0", "0.5") or [float(x) for x in lims[2]] == [0.0, 0.5]
            assert [float(x) for x in lims[4]] == [-math.pi / 2, math.pi / 2]
        else:
            assert lims[4] == ("deg2rad(-90)", "deg2rad(90)") or lims[4][0].startswith("deg2rad(")
            assert [float(x) for x in lims[2]] == [0.0, 0.5]  # a length is never in degrees
        names = re.findall(r"rigidBodyJoint\('([^']*)', '(?:revolute|prismatic)'\)", text)
        assert names == list(load_chain(STANFORD).model.names)
        # the limits line belongs to the movable joint just above it
        blocks = text.split("joint = rigidBodyJoint(")[1:]
        assert all(("PositionLimits" in b) == ("'fixed'" not in b.split("\n")[0]) for b in blocks)


def test_urdf_limits_come_from_the_table():
    """A D-H JSON with limits written as URDF keeps them (no URDF source dictionary needed)."""
    _, dh = table(SCARA)
    t = from_dict(json.loads(export(dh, "json")), "scara.json")
    chain = load_chain(SCARA)
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        p = os.path.join(d, "scara_dh.urdf")
        with open(p, "w") as f:
            f.write(export(t, "urdf"))
        back = load_chain(p)
    np.testing.assert_array_equal(back.lower, chain.lower)
    np.testing.assert_array_equal(back.upper, chain.upper)


# ------------------------------------------------------------------ rtb: checked with roboticstoolbox itself

RTB_CHECK = r"""
import json, runpy, sys
import numpy as np
out = []
for script, q0 in json.load(open(sys.argv[1])):
    robot = runpy.run_path(script)['robot']
    np.random.seed(0)
    qs = [robot.random_q() for _ in range(50)]
    inside = all(bool(np.all(robot.qlim[0] <= q) and np.all(q <= robot.qlim[1])) for q in qs)
    target = np.array(qs[0])
    T = robot.fkine(target)
    sol = robot.ikine_LM(T, q0=np.array(q0), tol=1e-14, ilimit=100, slimit=50, seed=0)
    err = float(np.abs(robot.fkine(sol.q).A - T.A).max())
    out.append(dict(qlim=robot.qlim.tolist(), names=[l.name for l in robot.links], inside=inside,
                    success=bool(sol.success), err=err, q_in=bool(np.all(robot.qlim[0] - 1e-12 <= sol.q)
                    and np.all(sol.q <= robot.qlim[1] + 1e-12))))
json.dump(out, sys.stdout)
"""


def test_rtb_qlim_random_q_ikine(tmp_path):
    exe = _rtb_python()
    if exe is None:
        pytest.skip("roboticstoolbox-python is not installed (set POE2DH_RTB_PYTHON)")
    jobs, chains = [], []
    for path in (STANFORD, UR5E):
        for convention in ("standard", "modified"):
            for angles in ("rad", "deg"):
                _, dh = table(path)
                script = tmp_path / f"{os.path.basename(path)}_{convention}_{angles}.py"
                script.write_text(export(dh, "rtb", convention, angles))
                chain = load_chain(path)
                jobs.append([str(script), (0.5 * (chain.lower + chain.upper) + 0.1).tolist()])
                chains.append(chain)
    spec = tmp_path / "jobs.json"
    spec.write_text(json.dumps(jobs))
    runner = tmp_path / "check.py"
    runner.write_text(RTB_CHECK)
    res = subprocess.run([exe, str(runner), str(spec)], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    for chain, r, (script, _) in zip(chains, json.loads(res.stdout), jobs):
        np.testing.assert_allclose(r["qlim"], [chain.lower, chain.upper], rtol=1e-14, atol=0, err_msg=script)
        assert r["names"] == list(chain.model.names), script
        assert r["inside"] and r["success"] and r["q_in"], (script, r)
        assert r["err"] < 1e-6, (script, r["err"])  # FK of the solution vs the target (LM stops near 1e-9)
    ur = json.loads(res.stdout)[-1]
    assert ur["qlim"][1] == pytest.approx([TWO_PI] * 6, rel=1e-14)  # +-2 pi stays +-2 pi (rtb's default is +-pi)
