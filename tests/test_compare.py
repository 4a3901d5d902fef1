"""``poe2dh compare A B``: same robot or not, whatever the two files look like.

Expected outcomes come from outside the code under test: a vendor's
published D-H table (UR's UR5e table, typed in here from the published
numbers) against the bundled URDF written from the same table; SPEC
section 5's PUMA matrix (mm) against the bundled PUMA URDF (m); and models
built here by applying a known base/tool transform (so the transform the
comparison must report is known) or a known perturbation.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin

from poe2dh import cli
import poe2dh.io as exporters
from poe2dh.checks.compare import compare_models, compare_sources
from poe2dh.io import convert
from poe2dh.io import load
from test_golden import POE_NOMINAL as _NOMINAL, matrix_text

POE_NOMINAL = matrix_text(_NOMINAL)  # SPEC section 5

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "robots"

# Universal Robots, "DH parameters for calculations of kinematics and dynamics", UR5e (standard D-H).
UR5E_VENDOR = """\
# UR5e, Universal Robots' published D-H parameters
# convention: standard
name,theta [rad],a [m],d [m],alpha [rad]
shoulder_pan,0,0,0.1625,pi/2
shoulder_lift,0,-0.425,0,0
elbow,0,-0.3922,0,0
wrist_1,0,0,0.1333,pi/2
wrist_2,0,0,0.0997,-pi/2
wrist_3,0,0,0.0996,0
"""



def se3(xi):
    """Pinocchio's exp of a twist (w, v): the known transforms of these tests."""
    xi = np.asarray(xi, dtype=float)
    return pin.exp6(pin.Motion(xi[3:].copy(), xi[:3].copy())).homogeneous


def moved(model, X=np.eye(4), Y=np.eye(4)):
    """The model B with T_B(q) = X^-1 T_A(q) Y^-1, by Pinocchio's adjoint (twists move with the base)."""
    Xi = np.linalg.inv(X)
    Ad = pin.SE3(Xi).action  # 6x6 acting on (linear, angular)
    tw = np.array([np.concatenate([(Ad @ np.concatenate([t[3:], t[:3]]))[3:],
                                   (Ad @ np.concatenate([t[3:], t[:3]]))[:3]]) for t in model.twists])
    return replace(model, twists=tw, M=Xi @ model.M @ np.linalg.inv(Y))


def test_vendor_table_against_the_urdf(tmp_path, capsys):
    vendor = tmp_path / "ur5e_vendor.csv"
    vendor.write_text(UR5E_VENDOR)
    assert cli.main(["compare", str(ROBOTS / "ur5e.urdf"), str(vendor)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("SAME robot: ")
    assert "joint names differ" in out


def test_same_robot_in_every_table_format(tmp_path):
    src = load(str(ROBOTS / "panda.urdf"))
    dh = convert(src.model).dh
    for fmt, conv, au in (("json", "modified", "deg"), ("csv", "modified", "deg"), ("yaml", "standard", "rad"),
                          ("urdf", "modified", "rad")):
        p = tmp_path / f"panda_{conv}.{fmt}"
        p.write_text(exporters.export(dh, fmt, conv, au))
        res = compare_sources(src, load(str(p)))
        assert res.same and res.max_position_relative < 1e-13, (fmt, res.verdict())


def test_units_are_converted(tmp_path):
    p = tmp_path / "puma.txt"
    p.write_text(POE_NOMINAL)
    res = compare_sources(load(str(ROBOTS / "puma560.urdf")), load(str(p), unit="mm"))
    assert res.same and "mm" in res.unit_note
    # declared the wrong way round (B said to be in m): 1000 times too big, different
    res = compare_sources(load(str(ROBOTS / "puma560.urdf")), load(str(p), unit="m"))
    assert not res.same


def test_free_base_and_tool_recover_the_applied_transforms():
    A = load(str(ROBOTS / "stanford_arm.urdf")).model
    X = se3([0.3, -0.2, 0.5, 0.1, -0.05, 0.2])
    Y = se3([-0.4, 0.1, 0.2, 0.0, 0.03, -0.07])
    B = moved(A, X, Y)
    assert not compare_models(A, B).same
    assert not compare_models(A, B, free_base=True).same
    assert not compare_models(A, B, free_tool=True).same
    res = compare_models(A, B, free_base=True, free_tool=True)
    assert res.same and res.max_position_relative < 1e-12
    assert np.allclose(res.base, X, atol=1e-9) and np.allclose(res.tool, Y, atol=1e-9)
    only_base = compare_models(A, moved(A, X=X), free_base=True)
    assert only_base.same and np.allclose(only_base.base, X, atol=1e-9) and only_base.tool is None
    only_tool = compare_models(A, moved(A, Y=Y), free_tool=True)
    assert only_tool.same and np.allclose(only_tool.tool, Y, atol=1e-9)


def test_gauge_freedom_does_not_break_the_fit():
    # A SCARA's axes are all parallel to z: base and tool may slide together along z (and turn about it
    # only with the joints), so X, Y are not unique; the comparison must still say "same".
    A = load(str(ROBOTS / "scara.urdf")).model
    B = moved(A, X=se3([0, 0, 0.3, 0, 0, 0.1]), Y=se3([0.2, 0, 0, 0, 0.05, 0]))
    res = compare_models(A, B, free_base=True, free_tool=True)
    assert res.same, res.verdict()


def test_a_perturbed_table_differs_and_the_report_points_at_it(tmp_path, capsys):
    src = load(str(ROBOTS / "ur5e.urdf"))
    dh = convert(src.model).dh
    joints = dh.joints.copy()
    joints[2, 3] += 1e-4  # a_3 longer by 0.1 mm: the elbow-to-wrist link
    p = tmp_path / "ur5e_bad.json"
    p.write_text(exporters.export(replace(dh, joints=joints), "json"))
    code = cli.main(["compare", str(ROBOTS / "ur5e.urdf"), str(p), "--free-base", "--free-tool"])
    out = capsys.readouterr().out
    assert code == 1 and out.startswith("DIFFERENT")
    # the figures: a 0.1 mm link error moves the tool by at most 0.1 mm (and by about that much)
    res = compare_sources(src, load(str(p)))
    assert 0.5e-4 < res.max_position <= 1.0001e-4
    # joints 1-3 unchanged, joint 4's axis moved by the 0.1 mm at q = 0
    table = {j["joint"]: j for j in res.joints}
    assert all(table[k]["distance"] < 1e-12 for k in "123") and abs(table["4"]["distance"] - 1e-4) < 1e-9


def test_different_joint_counts(tmp_path, capsys):
    code = cli.main(["compare", str(ROBOTS / "panda.urdf"), str(ROBOTS / "ur5e.urdf")])
    assert code == 1
    assert capsys.readouterr().out.startswith("DIFFERENT: ")


def test_json_report_and_bad_input(tmp_path, capsys):
    assert cli.main(["compare", str(ROBOTS / "scara.urdf"), str(ROBOTS / "scara.urdf"), "--format", "json",
                     "--samples", "20"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["same"] is True and doc["samples"] == 20 and math.isfinite(doc["max_position"])
    assert cli.main(["compare", str(ROBOTS / "scara.urdf"), str(tmp_path / "missing.urdf")]) == 2
    assert capsys.readouterr().err.startswith("poe2dh: error: ")
