"""URDF/xacro loader: FK of the converted D-H table against Pinocchio's own parse of the same file.

Every bundled robot and a set of example-robot-data arms is loaded with
``poe2dh.formats.urdf.reader.load_chain``, converted, and the D-H forward kinematics is
compared with Pinocchio's ``buildModelFromUrdf`` of the file at 1000 random
configurations within the joint limits: the tip link's placement relative to
the base link.  Structural tests cover joint names, fixed-joint folding,
URDF defaults, axis normalisation, branches, the default tip, Drake's screw
joint and xacro input.
"""

from __future__ import annotations

import math
import os
import textwrap
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import poe2dh
import poe2dh.core.dh
import poe2dh.io
import poe2dh.core.poe
import poe2dh.formats.urdf.reader
import poe2dh.checks.verify
from poe2dh.formats.urdf.reader import InputNote

from conftest import cli_run

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "robots"
SAMPLES = 1000
TOL = 1e-12  # relative to reach (position) and in rad (rotation)

MOVABLE = {"revolute", "continuous", "prismatic", "screw"}
DRAKE = "{http://drake.mit.edu}joint"

#: Bundled robots that Pinocchio can parse (screw_chain.urdf uses Drake's screw joint: own test).
BUNDLED = sorted(p.name for p in ROBOTS.glob("*.urdf") if p.name != "screw_chain.urdf")

#: example-robot-data arms: (id, path below robots/, base link, tip link).
ERD_ARMS = [
    ("ur3", "ur_description/urdf/ur3_robot.urdf", "base_link", "tool0"),
    ("ur5", "ur_description/urdf/ur5_robot.urdf", "base_link", "tool0"),
    ("ur10", "ur_description/urdf/ur10_robot.urdf", "base_link", "tool0"),
    ("panda", "panda_description/urdf/panda.urdf", "panda_link0", "panda_link8"),
    # continuous joints 1, 4 and 6; the arm from its own base link to the end-effector frame
    ("kinova", "kinova_description/robots/kinova.urdf", "j2s6s200_link_base", "j2s6s200_end_effector"),
    # the file's root is arm_left_1_link (arm_left_1_joint is not in it): joints 2-7
    ("talos_left_arm", "talos_data/robots/talos_left_arm.urdf", "arm_left_1_link", "wrist_left_ft_tool_link"),
    ("baxter_left", "baxter_description/urdf/baxter.urdf", "base", "left_gripper"),
    ("baxter_right", "baxter_description/urdf/baxter.urdf", "base", "right_gripper"),
    ("xarm7", "xarm_description/urdf/xarm7.urdf", "link_base", "link_eef"),
    ("z1", "z1_description/urdf/z1.urdf", "link00", "gripperStator"),
    # the five arm joints (the sixth, 'gripper', moves the jaw)
    ("so100", "so_arm_description/urdf/so100.urdf", "base", "gripper"),
    # prismatic torso lift + the 7 arm joints
    ("tiago", "tiago_description/robots/tiago.urdf", "base_link", "arm_tool_link"),
]

#: Measured (see the printed table): where 1e-12 x reach is out of reach for float64
#: D-H FK because of near-parallel axes.  These must warn and stay within error_bound.
#: so100: base z and joint 1 are 6.3e-6 rad apart (rpy rounded), |d| = 7144 m, eps |d| ~ 8e-12 x reach,
#: while snapping them parallel would move the axis by ~1e-6 m.
#: Not kinova: its axes are 2.1e-13 rad off exact (rpy "0 3.14159265359 0"), and a table without snapping
#: them reproduces FK to 2.4e-15 x reach, so 1e-12 x reach is attainable there.
CONDITIONED = {"so100"}


# ----------------------------------------------------------------------------- helpers


def _xml_chain(path, base, tip):
    """Independent raw-XML walk: movable joint names (chain order) from base to tip, and joint types."""
    root = ET.parse(path).getroot()
    joints = root.findall("joint") + root.findall(DRAKE)
    parent_joint = {j.find("child").get("link"): j for j in joints}
    names, link = [], tip
    while link != base:
        j = parent_joint[link]
        if j.get("type") in MOVABLE:
            names.append(j.get("name"))
        link = j.find("parent").get("link")
    names.reverse()
    return names


def _pinocchio_fk(path, base, tip, names, rng, samples=SAMPLES):
    """(Q (samples, n), T (samples, 4, 4), limits) from Pinocchio's own parse of the URDF.

    Q is drawn within Pinocchio's joint limits ([-pi, pi] for continuous joints,
    which Pinocchio stores as (cos, sin) pairs, nq = 2).
    """
    pm = pin.buildModelFromUrdf(str(path))
    data = pm.createData()
    for link in (base, tip):
        assert pm.existFrame(link, pin.FrameType.BODY), link
    fb = pm.getFrameId(base, pin.FrameType.BODY)
    ft = pm.getFrameId(tip, pin.FrameType.BODY)
    slots, lo, up, cont = [], [], [], []
    for name in names:
        assert pm.existJointName(name), name
        jm = pm.joints[pm.getJointId(name)]
        assert jm.nq in (1, 2)
        slots.append((jm.idx_q, jm.nq))
        cont.append(jm.nq == 2)
        if jm.nq == 2:
            lo.append(-math.pi)
            up.append(math.pi)
        else:
            lo.append(float(pm.lowerPositionLimit[jm.idx_q]))
            up.append(float(pm.upperPositionLimit[jm.idx_q]))
    lo, up = np.array(lo), np.array(up)
    Q = lo + (up - lo) * rng.random((samples, len(names)))
    T = np.empty((samples, 4, 4))
    q0 = pin.neutral(pm)
    for k in range(samples):
        q = q0.copy()
        for (iq, nq), x in zip(slots, Q[k]):
            if nq == 2:
                q[iq], q[iq + 1] = math.cos(x), math.sin(x)
            else:
                q[iq] = x
        pin.framesForwardKinematics(pm, data, q)
        T[k] = data.oMf[fb].actInv(data.oMf[ft]).homogeneous
    return Q, T, (lo, up, tuple(cont))


def _errors(T, T_ref):
    """(max position error, max rotation error [rad])."""
    dp = np.linalg.norm(T[:, :3, 3] - T_ref[:, :3, 3], axis=1).max()
    rot = max(float(np.linalg.norm(pin.log3(Rr.T @ R))) for R, Rr in zip(T[:, :3, :3], T_ref[:, :3, :3]))
    return float(dp), rot


def _convert(model):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        conv = poe2dh.convert(model)
    return conv, [w for w in caught if issubclass(w.category, poe2dh.ConditioningWarning)]


def _check_against_pinocchio(label, path, base, tip, rng):
    chain = poe2dh.formats.urdf.reader.load_chain(str(path), base=base, tip=tip)
    if base is not None:
        assert chain.base_link == base
    if tip is not None:
        assert chain.tip_link == tip
    names = _xml_chain(path, chain.base_link, chain.tip_link)
    conv, warned = _convert(chain.model)
    dh = conv.dh

    # joint names travel, in chain order; base/tip links are recorded
    assert list(chain.model.names) == names
    assert list(dh.names) == names
    assert (dh.base_link, dh.tip_link) == (chain.base_link, chain.tip_link)
    assert (chain.model.base_link, chain.model.tip_link) == (chain.base_link, chain.tip_link)

    Q, T_ref, (lo, up, cont) = _pinocchio_fk(path, chain.base_link, chain.tip_link, names, rng)
    assert chain.continuous == cont
    limited = ~np.array(cont)
    np.testing.assert_array_equal(chain.lower[limited], lo[limited])
    np.testing.assert_array_equal(chain.upper[limited], up[limited])

    reach = poe2dh.core.poe.length_scale(chain.model)
    ep, er = _errors(poe2dh.core.dh.fk(dh, Q), T_ref)
    ep_poe, er_poe = _errors(poe2dh.core.poe.fk(chain.model, Q), T_ref)
    bound = poe2dh.error_bound(conv)
    print(f"\nFK {label}: {chain.base_link} -> {chain.tip_link} ({''.join(dh.types)}), reach {reach:.6g} m: "
          f"D-H max pos {ep / reach:.3g} x reach, rot {er:.3g} rad; POE {ep_poe / reach:.3g} x reach, "
          f"{er_poe:.3g} rad; error_bound {bound / reach:.3g} x reach; ConditioningWarning: {len(warned)}")
    for w in warned:
        print(f"    warning: {w.message}")

    # the POE model itself (our reading of the URDF) is exact to rounding
    assert ep_poe <= TOL * reach and er_poe <= TOL
    # the documented bound holds everywhere
    assert ep <= bound, f"{label}: D-H FK error {ep:.3g} m exceeds error_bound {bound:.3g} m"
    if label in CONDITIONED:
        assert warned, f"{label}: FK error {ep / reach:.3g} x reach but no ConditioningWarning"
        assert ep <= bound, f"{label}: D-H FK error {ep:.3g} m exceeds error_bound {bound:.3g} m"
        assert er <= max(TOL, bound / reach), f"{label}: rotation error {er:.3g} rad"
    else:
        assert ep <= TOL * reach, f"{label}: D-H FK error {ep / reach:.3g} x reach"
        assert er <= TOL, f"{label}: D-H rotation error {er:.3g} rad"
    return chain, conv


def _check_verify_oracle(path, base, tip):
    """The oracle the CLI uses (poe2dh.checks.verify.verify_source, Pinocchio's parse of the URDF) agrees."""
    src = poe2dh.io.load(str(path), base=base, tip=tip)
    assert src.kind == "urdf"
    report = poe2dh.checks.verify.verify_source(src, poe2dh.convert(src.model, warn=False))
    assert report.oracle.startswith("pinocchio-urdf")
    assert report.samples == SAMPLES
    assert report.ok, report.summary()


# ----------------------------------------------------------------------------- FK vs Pinocchio


@pytest.mark.parametrize("name", BUNDLED)
def test_bundled_robot_fk_matches_pinocchio(name, rng):
    _check_against_pinocchio(name, ROBOTS / name, None, None, rng)


@pytest.mark.parametrize("label,rel,base,tip", ERD_ARMS, ids=[a[0] for a in ERD_ARMS])
def test_erd_arm_fk_matches_pinocchio(label, rel, base, tip, erd, rng):
    chain, conv = _check_against_pinocchio(label, erd / rel, base, tip, rng)
    if label == "kinova":
        assert chain.continuous == (True, False, False, True, False, True)
    if label == "tiago":
        assert conv.dh.types[0] == "P" and chain.model.names[0] == "torso_lift_joint"
        assert set(conv.dh.types[1:]) == {"R"}


@pytest.mark.parametrize("name", BUNDLED)
def test_bundled_robot_verify_oracle(name):
    _check_verify_oracle(ROBOTS / name, None, None)


@pytest.mark.parametrize("label,rel,base,tip", ERD_ARMS, ids=[a[0] for a in ERD_ARMS])
def test_erd_arm_verify_oracle(label, rel, base, tip, erd):
    _check_verify_oracle(erd / rel, base, tip)


def test_verify_oracle_link_and_joint_with_the_same_name(tmp_path):
    # legal URDF (joint and link names live in different namespaces); Pinocchio then has two frames 'tip'
    text = _robot(_links("b", "tip") + "\n" + _joint("tip", "revolute", "b", "tip", "0.1 0 0.2", "0 0.3 0"))
    _check_verify_oracle(_write(tmp_path, text), None, None)


def test_bundled_robot_list():
    # every bundled robot is covered: the Pinocchio-parsable ones above, screw_chain below
    assert {p.name for p in ROBOTS.glob("*.urdf")} == set(BUNDLED) | {"screw_chain.urdf"}
    assert len(BUNDLED) >= 5


# ----------------------------------------------------------------------------- structure

def _robot(body: str, name: str = "t") -> str:
    return f'<?xml version="1.0"?>\n<robot name="{name}">\n{textwrap.dedent(body)}\n</robot>\n'


def _write(tmp_path, text, name="r.urdf"):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def _links(*names):
    return "\n".join(f'<link name="{n}"/>' for n in names)


def _joint(name, jtype, parent, child, xyz=None, rpy=None, axis="0 0 1", limit=True, extra=""):
    origin = ""
    if xyz is not None or rpy is not None:
        attrs = (f' xyz="{xyz}"' if xyz is not None else "") + (f' rpy="{rpy}"' if rpy is not None else "")
        origin = f"<origin{attrs}/>"
    ax = f'<axis xyz="{axis}"/>' if axis is not None and jtype != "fixed" else ""
    lim = ('<limit lower="-2" upper="2" effort="1" velocity="1"/>'
           if limit and jtype in ("revolute", "prismatic") else "")
    return (f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/><child link="{child}"/>'
            f"{origin}{ax}{lim}{extra}</joint>")


def _T(xyz, rpy):
    return pin.SE3(pin.rpy.rpyToMatrix(np.array(rpy, dtype=float)), np.array(xyz, dtype=float)).homogeneous


def test_ur5e_names_links_and_default_tip():
    chain = poe2dh.formats.urdf.reader.load_chain(str(ROBOTS / "ur5e.urdf"))
    assert chain.robot == "ur5e"
    assert chain.base_link == "base_link"
    assert chain.tip_link == "tool0"  # wrist_3_link + a unique fixed joint to tool0
    dh = poe2dh.convert(chain.model).dh
    assert dh.names == ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                        "wrist_1_joint", "wrist_2_joint", "wrist_3_joint")
    assert (dh.base_link, dh.tip_link, dh.robot, dh.length_unit) == ("base_link", "tool0", "ur5e", "m")


def test_default_tip_stops_at_a_branch_of_fixed_joints(erd):
    # ur5_robot.urdf: wrist_3_link has two fixed children (ee_link, tool0): not a unique run
    chain = poe2dh.formats.urdf.reader.load_chain(str(erd / "ur_description/urdf/ur5_robot.urdf"), base="base_link")
    assert chain.tip_link == "wrist_3_link"
    # default base: the single root link
    assert poe2dh.formats.urdf.reader.load_chain(str(erd / "ur_description/urdf/ur5_robot.urdf")).base_link == "world"


def test_default_tip_follows_a_chain_of_fixed_joints(tmp_path):
    p = _write(tmp_path, _robot(_links("b", "l1", "f1", "f2", "f3") + "\n" + "\n".join([
        _joint("j1", "revolute", "b", "l1"),
        _joint("x1", "fixed", "l1", "f1", xyz="0 0 0.1"),
        _joint("x2", "fixed", "f1", "f2", xyz="0 0.1 0"),
        _joint("x3", "fixed", "f2", "f3", xyz="0.1 0 0"),
    ])))
    chain = poe2dh.formats.urdf.reader.load_chain(p)
    assert chain.tip_link == "f3"
    np.testing.assert_allclose(chain.model.M[:3, 3], [0.1, 0.1, 0.1], atol=1e-15)


def test_fixed_joints_are_folded(tmp_path, rng):
    o = {
        "a": ("0.1 0.2 0.3", "0.3 -0.2 0.1"),
        "j1": ("0.05 0 0.4", "0 0.5 0"),
        "c": ("0 0.3 0", "1.2 0 0"),
        "d": ("0.02 0.01 0", "0 0 0.7"),
        "j2": ("0.3 0 0", "0.1 0.2 0.3"),
        "t": ("0 0 0.1", "-0.4 0.3 2.0"),
    }
    body = _links("base", "A", "B", "C", "D", "E", "tip") + "\n" + "\n".join([
        _joint("a", "fixed", "base", "A", *o["a"]),
        _joint("j1", "revolute", "A", "B", *o["j1"], axis="0 1 0"),
        _joint("c", "fixed", "B", "C", *o["c"]),
        _joint("d", "fixed", "C", "D", *o["d"]),
        _joint("j2", "prismatic", "D", "E", *o["j2"], axis="1 0 0"),
        _joint("t", "fixed", "E", "tip", *o["t"]),
    ])
    p = _write(tmp_path, _robot(body))
    chain = poe2dh.formats.urdf.reader.load_chain(p, base="base", tip="tip")
    T = {k: _T([float(x) for x in v[0].split()], [float(x) for x in v[1].split()]) for k, v in o.items()}
    assert chain.model.names == ("j1", "j2")
    assert chain.model.types == ("R", "P")
    np.testing.assert_allclose(chain.local.H[0], T["a"] @ T["j1"], atol=1e-15)
    np.testing.assert_allclose(chain.local.H[1], T["c"] @ T["d"] @ T["j2"], atol=1e-15)
    np.testing.assert_allclose(chain.local.H[2], T["t"], atol=1e-15)
    np.testing.assert_allclose(chain.local.twists, [[0, 1, 0, 0, 0, 0], [0, 0, 0, 1, 0, 0]], atol=0)
    # and FK agrees with Pinocchio
    names = ["j1", "j2"]
    Q, T_ref, _ = _pinocchio_fk(p, "base", "tip", names, rng, samples=200)
    dh = poe2dh.convert(chain.model).dh
    ep, er = _errors(poe2dh.core.dh.fk(dh, Q), T_ref)
    reach = poe2dh.core.poe.length_scale(chain.model)
    assert ep <= TOL * reach and er <= TOL


def test_missing_origin_is_identity(tmp_path):
    def make(origin_attrs):
        return _robot(_links("b", "l1", "l2") + f"""
<joint name="j1" type="revolute"><parent link="b"/><child link="l1"/>{origin_attrs}<axis xyz="0 0 1"/>
  <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
  <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>""")

    missing = poe2dh.formats.urdf.reader.load_chain(_write(tmp_path, make(""), "a.urdf"))
    explicit = poe2dh.formats.urdf.reader.load_chain(_write(tmp_path, make('<origin xyz="0 0 0" rpy="0 0 0"/>'), "b.urdf"))
    empty = poe2dh.formats.urdf.reader.load_chain(_write(tmp_path, make("<origin/>"), "c.urdf"))
    np.testing.assert_array_equal(missing.local.H[0], np.eye(4))
    for other in (explicit, empty):
        np.testing.assert_array_equal(missing.local.H, other.local.H)
        np.testing.assert_array_equal(missing.model.twists, other.model.twists)
        np.testing.assert_array_equal(missing.model.M, other.model.M)
    # an <origin> with only xyz has no rotation
    np.testing.assert_array_equal(missing.local.H[1], _T([0.3, 0, 0], [0, 0, 0]))


def test_missing_axis_defaults_to_x(tmp_path):
    p = _write(tmp_path, _robot(_links("b", "l1") + "\n" + _joint("j1", "revolute", "b", "l1", axis=None)))
    chain = poe2dh.formats.urdf.reader.load_chain(p)
    np.testing.assert_array_equal(chain.local.twists[0], [1, 0, 0, 0, 0, 0])


def test_non_unit_axis_is_normalised_with_a_note(tmp_path):
    def make(axis):
        return _robot(_links("b", "l1", "l2") + "\n" + "\n".join([
            _joint("j1", "revolute", "b", "l1", "0 0 0.2", "0 0 0", axis=axis),
            _joint("j2", "prismatic", "l1", "l2", "0.3 0 0", "0 0 0", axis="0 0 3"),
        ]))

    with pytest.warns(InputNote) as rec:
        scaled = poe2dh.formats.urdf.reader.load_chain(_write(tmp_path, make("0 0 2"), "a.urdf"))
    notes = [str(w.message) for w in rec if issubclass(w.category, InputNote)]
    assert len(notes) == 2 and "'j1'" in notes[0] and "'j2'" in notes[1]
    np.testing.assert_allclose(scaled.local.twists, [[0, 0, 1, 0, 0, 0], [0, 0, 0, 0, 0, 1]], atol=0)
    # scale stays 1: URDF joint variables are not rescaled by the axis length
    dh = poe2dh.convert(scaled.model).dh
    np.testing.assert_array_equal(dh.scale, [1.0, 1.0])

    with pytest.warns(InputNote):
        oblique = poe2dh.formats.urdf.reader.load_chain(_write(tmp_path, make("1 1 0"), "c.urdf"))
    np.testing.assert_allclose(oblique.local.twists[0, :3], [math.sqrt(0.5), math.sqrt(0.5), 0], atol=1e-16)


def test_unit_axis_gives_no_note(tmp_path):
    p = _write(tmp_path, _robot(_links("b", "l1") + "\n" + _joint("j1", "revolute", "b", "l1", axis="0.6 0 0.8")))
    with warnings.catch_warnings():
        warnings.simplefilter("error", InputNote)
        poe2dh.formats.urdf.reader.load_chain(p)


def test_joints_off_the_chain_are_ignored(tmp_path, rng):
    chain_only = _links("b", "l1", "l2", "tip") + "\n" + "\n".join([
        _joint("j1", "revolute", "b", "l1", "0 0 0.3", "0 0 0"),
        _joint("j2", "continuous", "l1", "l2", "0.2 0 0", "1.5707963267948966 0 0"),
        _joint("tipj", "fixed", "l2", "tip", "0.1 0 0", "0 0 0"),
    ])
    branches = _links("f", "p", "m1", "m2", "c") + "\n" + "\n".join([
        _joint("float_off", "floating", "b", "f", axis=None),
        _joint("planar_off", "planar", "l1", "p", axis="0 0 1"),
        _joint("drive_off", "revolute", "l1", "m1"),
        _joint("mimic_off", "revolute", "m1", "m2", extra='<mimic joint="drive_off" multiplier="2"/>'),
        _joint("cont_off", "continuous", "l2", "c", axis="1 0 0"),
    ])
    a = poe2dh.formats.urdf.reader.load_chain(_write(tmp_path, _robot(chain_only), "a.urdf"), tip="tip")
    b = poe2dh.formats.urdf.reader.load_chain(_write(tmp_path, _robot(chain_only + "\n" + branches), "b.urdf"), tip="tip")
    assert a.model.names == b.model.names == ("j1", "j2")
    np.testing.assert_array_equal(a.local.H, b.local.H)
    np.testing.assert_array_equal(a.model.twists, b.model.twists)
    np.testing.assert_array_equal(a.model.M, b.model.M)
    assert b.continuous == (False, True)
    # Pinocchio agrees on the branched file
    Q, T_ref, _ = _pinocchio_fk(tmp_path / "b.urdf", "b", "tip", ["j1", "j2"], rng, samples=200)
    ep, er = _errors(poe2dh.core.dh.fk(poe2dh.convert(b.model).dh, Q), T_ref)
    assert ep <= TOL * poe2dh.core.poe.length_scale(b.model) and er <= TOL


def test_default_tip_unique_longest_chain(erd):
    # so100: one chain, the gripper joint moves the jaw: default tip is the jaw
    chain = poe2dh.formats.urdf.reader.load_chain(str(erd / "so_arm_description/urdf/so100.urdf"))
    assert (chain.base_link, chain.tip_link) == ("base", "jaw")
    assert chain.model.n == 6
    # xarm7: world -> link_base (fixed) ... link7 -> link_eef (unique fixed joint)
    chain = poe2dh.formats.urdf.reader.load_chain(str(erd / "xarm_description/urdf/xarm7.urdf"))
    assert (chain.base_link, chain.tip_link) == ("world", "link_eef")


# ----------------------------------------------------------------------------- Drake screw joint


def test_screw_chain_helical_joint_and_fk(rng):
    path = ROBOTS / "screw_chain.urdf"
    chain = poe2dh.formats.urdf.reader.load_chain(str(path))
    assert (chain.base_link, chain.tip_link) == ("base_link", "tool0")
    assert chain.model.names == ("joint1", "joint2", "joint3", "joint4")
    assert chain.model.types == ("R", "H", "R", "P")
    conv = poe2dh.convert(chain.model)
    dh = conv.dh
    assert dh.types == ("R", "H", "R", "P")
    h = 0.01 / (2 * math.pi)  # drake:screw_thread_pitch 0.01 m/rev -> m/rad
    assert dh.pitch[1] == pytest.approx(h, rel=1e-14)
    assert dh.pitch[0] == dh.pitch[2] == dh.pitch[3] == 0.0
    np.testing.assert_array_equal(dh.scale, np.ones(4))
    np.testing.assert_allclose(chain.lower, [-math.pi, -4 * math.pi, -math.pi / 2, 0.0], rtol=1e-15)
    np.testing.assert_allclose(chain.upper, [math.pi, 4 * math.pi, math.pi / 2, 0.25], rtol=1e-15)

    # independent FK: the XML numbers typed in by hand, joint motions from pinocchio.exp6
    def exp(v, w, x):
        return pin.exp6(pin.Motion(np.array(v, float) * x, np.array(w, float) * x))

    H = [pin.SE3(np.eye(3), np.array([0, 0, 0.3])),
         pin.SE3(np.eye(3), np.array([0.2, 0.05, 0.1])),
         pin.SE3(pin.rpy.rpyToMatrix(math.pi / 2, 0, 0), np.array([0.15, 0, -0.04])),
         pin.SE3(np.eye(3), np.array([0, 0.2, 0])),
         pin.SE3(np.eye(3), np.array([0.05, 0, 0]))]
    lo, up = chain.lower, chain.upper
    Q = lo + (up - lo) * rng.random((SAMPLES, 4))
    T_ref = np.empty((SAMPLES, 4, 4))
    for k, q in enumerate(Q):
        T = (H[0] * exp([0, 0, 0], [0, 0, 1], q[0]) * H[1] * exp([h, 0, 0], [1, 0, 0], q[1])
             * H[2] * exp([0, 0, 0], [0, 0, 1], q[2]) * H[3] * exp([1, 0, 0], [0, 0, 0], q[3]) * H[4])
        T_ref[k] = T.homogeneous
    reach = poe2dh.core.poe.length_scale(chain.model)
    ep, er = _errors(poe2dh.core.dh.fk(dh, Q), T_ref)
    ep_poe, er_poe = _errors(poe2dh.core.poe.fk(chain.model, Q), T_ref)
    print(f"\nFK screw_chain: D-H max pos {ep / reach:.3g} x reach, rot {er:.3g} rad; "
          f"POE {ep_poe / reach:.3g} x reach; warnings {len(conv.warnings())}")
    assert ep <= TOL * reach and er <= TOL
    assert ep_poe <= TOL * reach and er_poe <= TOL

    # the CLI's oracle (built from the POE twists: Pinocchio cannot parse the screw joint)
    src = poe2dh.io.load(str(path))
    report = poe2dh.checks.verify.verify_source(src, conv)
    assert report.oracle.startswith("pinocchio-from-poe")
    assert report.ok, report.summary()


def test_screw_joint_negative_pitch_and_non_unit_axis(tmp_path):
    text = """<?xml version="1.0"?>
<robot name="s" xmlns:drake="http://drake.mit.edu">
  <link name="b"/><link name="l1"/>
  <drake:joint name="s1" type="screw">
    <parent link="b"/><child link="l1"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 2"/>
    <drake:screw_thread_pitch value="-0.02"/>
  </drake:joint>
</robot>
"""
    with pytest.warns(InputNote):
        chain = poe2dh.formats.urdf.reader.load_chain(_write(tmp_path, text))
    assert chain.model.types == ("H",)
    dh = poe2dh.convert(chain.model).dh
    assert dh.pitch[0] == pytest.approx(-0.02 / (2 * math.pi), rel=1e-14)
    # one revolution of q advances -0.02 m along +z
    T = poe2dh.core.dh.fk(dh, [2 * math.pi])
    np.testing.assert_allclose(T[:3, 3], [0.1, 0, -0.02], atol=1e-15)
    np.testing.assert_allclose(T[:3, :3], np.eye(3), atol=1e-15)


# ----------------------------------------------------------------------------- xacro

_ARM_XACRO = """<?xml version="1.0"?>
<robot name="xarm2" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="upper" value="0.425"/>
  <xacro:property name="fore" value="0.39225"/>
  <xacro:macro name="seg" params="i parent xyz rpy axis:='0 0 1'">
    <link name="l${i}"/>
    <joint name="j${i}" type="revolute">
      <parent link="${parent}"/>
      <child link="l${i}"/>
      <origin xyz="${xyz}" rpy="${rpy}"/>
      <axis xyz="${axis}"/>
      <limit lower="${-pi}" upper="${pi}" effort="1" velocity="1"/>
    </joint>
  </xacro:macro>
  <link name="base"/>
  <xacro:seg i="1" parent="base" xyz="0 0 0.089" rpy="0 0 0"/>
  <xacro:seg i="2" parent="l1" xyz="0 0.136 0" rpy="0 ${pi/2} 0" axis="0 1 0"/>
  <xacro:seg i="3" parent="l2" xyz="0 -0.12 ${upper}" rpy="0 0 0" axis="0 1 0"/>
  <link name="tool"/>
  <joint name="tool_joint" type="fixed">
    <parent link="l3"/><child link="tool"/><origin xyz="0 0 ${fore}" rpy="0 0 0"/>
  </joint>
</robot>
"""

_ARM_URDF = f"""<?xml version="1.0"?>
<robot name="xarm2">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.089" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="{-math.pi!r}" upper="{math.pi!r}" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0.136 0" rpy="0 {math.pi / 2!r} 0"/><axis xyz="0 1 0"/>
    <limit lower="{-math.pi!r}" upper="{math.pi!r}" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0 -0.12 0.425" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="{-math.pi!r}" upper="{math.pi!r}" effort="1" velocity="1"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="l3"/><child link="tool"/>
    <origin xyz="0 0 0.39225" rpy="0 0 0"/></joint>
</robot>
"""


def _same_chain(a, b, atol=1e-15):
    assert a.model.names == b.model.names
    assert a.model.types == b.model.types
    assert (a.base_link, a.tip_link, a.robot) == (b.base_link, b.tip_link, b.robot)
    np.testing.assert_allclose(a.local.H, b.local.H, rtol=0, atol=atol)
    np.testing.assert_allclose(a.model.twists, b.model.twists, rtol=0, atol=atol)
    np.testing.assert_allclose(a.model.M, b.model.M, rtol=0, atol=atol)
    np.testing.assert_allclose(a.lower, b.lower, rtol=0, atol=atol)
    np.testing.assert_allclose(a.upper, b.upper, rtol=0, atol=atol)


def test_xacro_loads_like_the_equivalent_urdf(tmp_path):
    x = poe2dh.formats.urdf.reader.load_chain(_write(tmp_path, _ARM_XACRO, "arm.xacro"))
    u = poe2dh.formats.urdf.reader.load_chain(_write(tmp_path, _ARM_URDF, "arm.urdf"))
    assert x.tip_link == "tool"
    _same_chain(x, u)
    src = poe2dh.io.load(str(tmp_path / "arm.xacro"))
    assert src.kind == "xacro"
    dx = poe2dh.convert(x.model).dh
    du = poe2dh.convert(u.model).dh
    np.testing.assert_allclose(dx.joints, du.joints, atol=1e-15)
    # the compiled text is what Pinocchio checks
    report = poe2dh.checks.verify.verify_source(src, poe2dh.convert(src.model))
    assert report.ok, report.summary()


def _package(tmp_path, pkg):
    """A folder (no package.xml needed) holding urdf/seg.xacro with the macro; the main xacro uses $(find pkg)."""
    d = tmp_path / "pkgs" / pkg
    (d / "urdf").mkdir(parents=True)
    macro = _ARM_XACRO.split("<link name=\"base\"/>")[0].split("\n", 2)[2]  # properties + macro
    (d / "urdf" / "seg.xacro").write_text(
        '<?xml version="1.0"?>\n<robot xmlns:xacro="http://www.ros.org/wiki/xacro">\n' + macro + "</robot>\n")
    body = _ARM_XACRO.split("<link name=\"base\"/>")[1]
    main = (f'<?xml version="1.0"?>\n<robot name="xarm2" xmlns:xacro="http://www.ros.org/wiki/xacro">\n'
            f'  <xacro:include filename="$(find {pkg})/urdf/seg.xacro"/>\n  <link name="base"/>{body}')
    p = tmp_path / "main.xacro"
    p.write_text(main)
    return str(p), str(d)


def test_xacro_package_resolution_in_process(tmp_path):
    pkg = "poe2dh_test_pkg_inproc"
    main, d = _package(tmp_path, pkg)
    x = poe2dh.formats.urdf.reader.load_chain(main, packages={pkg: d})
    u = poe2dh.formats.urdf.reader.load_chain(_write(tmp_path, _ARM_URDF, "arm.urdf"))
    _same_chain(x, u)


def _cli(*args, cwd=None):
    return cli_run(*args, cwd=cwd)


def test_xacro_package_option_on_the_cli(tmp_path):
    pkg = "poe2dh_test_pkg_cli"
    main, d = _package(tmp_path, pkg)
    res = _cli("convert", main, "--format", "json", "--package", f"{pkg}={d}")
    assert res.returncode == 0, res.stderr
    ref = _cli("convert", _write(tmp_path, _ARM_URDF, "arm.urdf"), "--format", "json")
    assert ref.returncode == 0, ref.stderr
    import json

    a, b = json.loads(res.stdout), json.loads(ref.stdout)
    assert [j["name"] for j in a["joints"]] == ["j1", "j2", "j3"]
    for ja, jb in zip(a["joints"], b["joints"]):
        for k in ("theta", "d", "alpha", "a"):
            assert ja[k] == pytest.approx(jb[k], abs=1e-15)
    # a relative DIR works too (resolved against the working directory)
    rel = _cli("convert", main, "--package", f"{pkg}={os.path.relpath(d, tmp_path)}", cwd=str(tmp_path))
    assert rel.returncode == 0, rel.stderr
    # without --package: one-line error, exit 2
    res = _cli("convert", main)
    assert res.returncode == 2
    assert len(res.stderr.splitlines()) == 1 and "Traceback" not in res.stderr
    assert pkg in res.stderr


def test_xacro_relative_include_is_relative_to_the_file(tmp_path):
    # xacro resolves a relative <xacro:include filename> against the including file's folder
    main, d = _package(tmp_path, "unused_pkg")
    text = Path(main).read_text().replace("$(find unused_pkg)/urdf/seg.xacro", "pkgs/unused_pkg/urdf/seg.xacro")
    sub = tmp_path / "sub"
    sub.mkdir()
    p = tmp_path / "rel.xacro"
    p.write_text(text)
    # run from another folder: the include must not depend on the working directory
    res = _cli("convert", str(p), cwd=str(sub))
    assert res.returncode == 0, res.stderr


def test_xacro_mesh_in_an_unknown_package_does_not_matter(tmp_path):
    # kinematics never depends on meshes: a plain URDF with this mesh loads, so must the xacro
    mesh = ('<visual><geometry><mesh filename="package://poe2dh_absent_pkg/meshes/base.stl"/>'
            '</geometry></visual>')
    text = _ARM_URDF.replace('<link name="base"/>', f'<link name="base">{mesh}</link>')
    u = poe2dh.formats.urdf.reader.load_chain(_write(tmp_path, text, "mesh.urdf"))
    x = poe2dh.formats.urdf.reader.load_chain(_write(tmp_path, text, "mesh.xacro"))
    _same_chain(x, u)


def test_package_folders_do_not_outlive_the_read(tmp_path):
    """xacrodoc's package finder is process-wide: a --package given to one read must not serve the next."""
    pkg = "poe2dh_test_pkg_state"
    main, d = _package(tmp_path, pkg)
    assert poe2dh.io.load(main, packages={pkg: d}).model.n == 3
    with pytest.raises(poe2dh.InputError, match=pkg):
        poe2dh.io.load(main)
