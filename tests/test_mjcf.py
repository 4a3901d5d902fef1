"""MJCF reader, MuJoCo oracle and MJCF exporter: checked against MuJoCo, Pinocchio and the URDF twins.

The reader is MuJoCo's own parse and compile (meshes left out); the independent oracles here are
MuJoCo's compile of the file by path (``MjModel.from_xml_path``, where the file compiles as it is),
Pinocchio's MJCF parse and the URDF twins of the bundled robots.
"""

from __future__ import annotations

import math
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from poe2dh.core import dh as dh_mod
from poe2dh.checks.mujoco import mujoco_fk, pinocchio_fk
from poe2dh.formats.mjcf.reader import is_mjcf, load_chain as load_mjcf_chain
from poe2dh.formats.mjcf.writer import mjcf_text
from poe2dh.core import poe
from poe2dh.formats.urdf import reader as urdf
from poe2dh.conversion.standard import poe_to_dh
from poe2dh.core.dh import DHModel
from poe2dh.errors import InputError
from poe2dh.formats.urdf.writer import urdf_limits
from poe2dh.core.poe import length_scale

mujoco = pytest.importorskip("mujoco", reason="mujoco is a test dependency (pip install -e '.[test]')")

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "mjcf"
TWINS = {"ur5e": ROOT / "robots" / "ur5e.urdf", "panda": ROOT / "robots" / "panda.urdf",
         "scara": ROOT / "robots" / "scara.urdf", "leg": DATA / "leg.urdf"}
PINOCCHIO_READS = {"ur5e", "panda", "scara"}  # Pinocchio fails on leg.xml's <include>, drops its <frame>
TOL = 1e-12


def _own(path):
    """MuJoCo's own compile of the file by path (it opens the file and its includes itself): the independent oracle.

    Its warnings (half_cheetah's deprecated settotalmass) are dropped, not appended to a MUJOCO_LOG.TXT here."""
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(lambda msg: None)
    try:
        return mujoco.MjModel.from_xml_path(str(path))
    finally:
        mujoco.set_mju_user_warning(previous)


def _configs(chain, N=100, seed=7):
    rng = np.random.default_rng(seed)
    return chain.lower + (chain.upper - chain.lower) * rng.random((N, chain.model.n))


def _rel(T, T_ref, L):
    return float(np.abs(T - T_ref).max() / L)


def _same_table(a: DHModel, b: DHModel, L: float):
    assert a.types == b.types and a.names == b.names
    ang = [0, 2]
    for x, y in ((a.joints, b.joints), (a.base[None], b.base[None])):
        assert np.abs(x[:, ang] - y[:, ang]).max() <= TOL
        assert np.abs(x[:, [1, 3]] - y[:, [1, 3]]).max() <= TOL * L
    assert abs(a.tool[0] - b.tool[0]) <= TOL and abs(a.tool[1] - b.tool[1]) <= TOL * L


@pytest.mark.parametrize("name", sorted(TWINS))
def test_twin_same_table_and_mujoco_fk(name):
    path = str(DATA / f"{name}.xml")
    ch = load_mjcf_chain(path)
    tw = urdf.load_chain(str(TWINS[name]))
    assert (ch.base_link, ch.tip_link) == (tw.base_link, tw.tip_link)
    assert ch.model.names == tw.model.names and ch.model.types == tw.model.types
    np.testing.assert_allclose(ch.lower, tw.lower, atol=1e-15)
    np.testing.assert_allclose(ch.upper, tw.upper, atol=1e-15)
    L = length_scale(tw.model)
    _same_table(poe_to_dh(ch.model), poe_to_dh(tw.model), L)
    Q = _configs(ch)
    T_mj = mujoco_fk(path, ch.base_link, ch.tip_link, Q)
    assert _rel(poe.fk(ch.model, Q), T_mj, L) <= TOL
    assert _rel(dh_mod.fk(poe_to_dh(ch.model), Q), T_mj, L) <= TOL
    if name in PINOCCHIO_READS:
        T_pin = pinocchio_fk(path, ch.base_link, ch.tip_link, ch.model.names, Q)
        assert _rel(T_pin, T_mj, L) <= TOL


def test_pinocchio_disagreements_on_leg(tmp_path):
    """Pinocchio (4.x) cannot read <include>, and drops the bodies inside a <frame>: both reported, not hidden."""
    from poe2dh.errors import VerificationError

    with pytest.raises(InputError, match="Pinocchio cannot parse"):
        pinocchio_fk(str(DATA / "leg.xml"), "pelvis", "foot", ("hip_yaw",), np.zeros((1, 1)))
    defaults = (DATA / "leg_defaults.xml").read_text()
    inner = defaults[defaults.index("<mujoco>") + len("<mujoco>"):defaults.index("</mujoco>")]
    text = (DATA / "leg.xml").read_text().replace('<include file="leg_defaults.xml"/>', inner)
    p = tmp_path / "leg_inlined.xml"
    p.write_text(text)
    ch = load_mjcf_chain(str(p))
    Q = _configs(ch, 5)
    assert _rel(poe.fk(ch.model, Q), mujoco_fk(_own(p), "pelvis", "foot", Q), length_scale(ch.model)) <= TOL
    with pytest.raises(VerificationError, match="no unique frame for link 'foot'"):
        pinocchio_fk(str(p), "pelvis", "foot", ch.model.names, Q)


def test_ref_is_qpos0_and_degrees_by_default(tmp_path):
    # Independent of our reader: MuJoCo's own qpos0 is the ref, read in degrees by default ...
    p = tmp_path / "one.xml"
    p.write_text('<mujoco><worldbody><body name="a" pos="1 0 0"><joint name="j" ref="30" range="-90 90"/>'
                 '<geom size="0.1"/><body name="b" pos="1 0 0"/></body></worldbody></mujoco>')
    m = mujoco.MjModel.from_xml_path(str(p))
    assert m.qpos0[0] == pytest.approx(math.radians(30))
    ch = load_mjcf_chain(str(p))
    assert ch.base_link == "world" and ch.tip_link == "b"
    np.testing.assert_allclose(ch.lower, [-math.pi / 2], atol=1e-15)
    # ... and our q = qpos: at q = 0 the second body is turned -30 deg from the XML pose.
    T0 = poe.fk(ch.model, np.zeros(1))
    np.testing.assert_allclose(T0[:3, 3], [1 + math.cos(math.radians(-30)), math.sin(math.radians(-30)), 0],
                               atol=1e-15)
    Q = np.linspace(-1.5, 1.5, 7)[:, None]
    assert _rel(poe.fk(ch.model, Q), mujoco_fk(m, "world", "b", Q), 2.0) <= TOL


def test_meshes_are_left_out_of_the_compile(tmp_path):
    """scara.xml names a mesh file that is not shipped: MuJoCo refuses the file as it is, the reader compiles it
    without meshes; its chain is MuJoCo's own compile of the same file with the mesh written in as a sphere."""
    path = DATA / "scara.xml"
    with pytest.raises(ValueError):
        _own(path)  # the mesh file is not shipped
    ch = load_mjcf_chain(str(path))
    text = path.read_text()
    edited = re.sub(r'<mesh [^>]*/>', "", text)
    edited = re.sub(r'type="mesh" mesh="[^"]*"', 'type="sphere" size="0.01"', edited)
    assert edited != text and "mesh" not in edited.split("<worldbody>")[1]
    p = tmp_path / "scara_spheres.xml"
    p.write_text(edited)
    Q = _configs(ch, 10)
    assert _rel(poe.fk(ch.model, Q), mujoco_fk(_own(p), "base_link", "tool0", Q), length_scale(ch.model)) <= TOL


def test_oracle_catches_a_perturbed_quaternion(tmp_path):
    src = (DATA / "ur5e.xml").read_text()
    bad = src.replace('quat="0.5 0.5 -0.5 -0.5"', 'quat="0.5 0.5 -0.5 -0.501"')
    assert bad != src
    p = tmp_path / "ur5e_bad.xml"
    p.write_text(bad)
    ch = load_mjcf_chain(str(DATA / "ur5e.xml"))
    Q = _configs(ch, 20)
    L = length_scale(ch.model)
    assert _rel(poe.fk(ch.model, Q), mujoco_fk(_own(p), "base_link", "tool0", Q), L) > 1e-5
    # and our reader sees the perturbation the same way MuJoCo does
    ch_bad = load_mjcf_chain(str(p))
    assert _rel(poe.fk(ch_bad.model, Q), mujoco_fk(_own(p), "base_link", "tool0", Q), L) <= TOL


_SPECS = ["xyz", "XYZ", "zyx", "ZYX", "xYz", "zxz", "ZXZ", "yzy", "XyX"]


def test_every_orientation_spec_matches_mujoco(tmp_path, rng):
    """Random bodies, each with one orientation spec, in degree and radian models: body poses vs MuJoCo's."""
    for seq in _SPECS:
        for angle in ("degree", "radian"):
            k = 180 / math.pi if angle == "degree" else 1.0
            bodies = []
            specs = []
            for i in range(12):
                kind = ["quat", "axisangle", "euler", "xyaxes", "zaxis", "zaxis_flip"][i % 6]
                if kind == "quat":
                    v = " ".join(repr(float(x)) for x in rng.normal(size=4))
                elif kind == "axisangle":
                    v = " ".join(repr(float(x)) for x in list(rng.normal(size=3)) + [rng.uniform(-3, 3) * k])
                elif kind == "euler":
                    v = " ".join(repr(float(x)) for x in rng.uniform(-3, 3, 3) * k)
                elif kind == "xyaxes":
                    v = " ".join(repr(float(x)) for x in rng.normal(size=6))
                elif kind == "zaxis":
                    v = " ".join(repr(float(x)) for x in rng.normal(size=3))
                else:
                    kind, v = "zaxis", ["0 0 -1", "0 0 1", "1e-9 0 -1", "0 1 0"][i % 4]
                pos = " ".join(repr(float(x)) for x in rng.normal(size=3))
                bodies.append(f'<body name="b{i}" pos="{pos}" {kind}="{v}"><joint/><geom size="0.1"/></body>')
                specs.append(kind)
            p = tmp_path / f"spec_{seq}_{angle}.xml"
            p.write_text(f'<mujoco><compiler angle="{angle}" eulerseq="{seq}"/><worldbody>{"".join(bodies)}'
                         "</worldbody></mujoco>")
            m = mujoco.MjModel.from_xml_path(str(p))
            d = mujoco.MjData(m)
            mujoco.mj_kinematics(m, d)
            for i in range(12):
                ch = load_mjcf_chain(str(p), tip=f"b{i}")
                T = ch.local.H[0]
                bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"b{i}")
                assert np.abs(T[:3, :3] - d.xmat[bid].reshape(3, 3)).max() <= 1e-14, (seq, angle, specs[i])
                assert np.abs(T[:3, 3] - d.xpos[bid]).max() <= 1e-14


def test_several_joints_in_one_body_and_defaults(tmp_path):
    p = tmp_path / "multi.xml"
    p.write_text("""<mujoco><default><joint axis="1 0 0"/><default class="s"><joint type="slide" axis="0 1 1"/>
      </default></default><worldbody><body name="base"><body name="a" pos="0.1 0.2 0.3" euler="10 20 30"
      childclass="s"><joint name="j1" class="main" pos="0.1 0 0"/><joint name="j2"/><joint name="j3" class="main"
      axis="0 0 1" pos="0 0.2 0" ref="15"/><geom size="0.05"/><body name="tip" pos="0.3 0 0"/></body></body>
      </worldbody></mujoco>""")
    ch = load_mjcf_chain(str(p))  # MuJoCo normalises the slide's axis (0 1 1)
    assert ch.base_link == "base" and ch.model.types == ("R", "P", "R") and ch.model.names == ("j1", "j2", "j3")
    assert ch.local.twists[1, 4] == pytest.approx(ch.local.twists[1, 5], abs=1e-15) and ch.local.twists[1, 5] == pytest.approx(math.sqrt(0.5), abs=1e-15)
    rng = np.random.default_rng(3)
    Q = rng.uniform(-1, 1, (50, 3))
    assert _rel(poe.fk(ch.model, Q), mujoco_fk(_own(p), "base", "tip", Q), length_scale(ch.model)) <= TOL


def test_gymnasium_robots_match_mujoco():
    """Third-party MJCF: the models gymnasium ships (hinge/slide chains, multi-joint bodies, defaults)."""
    gym = pytest.importorskip("gymnasium")
    assets = Path(gym.__file__).parent / "envs" / "mujoco" / "assets"
    tips = {"ant.xml": [("torso", "body#4")], "half_cheetah.xml": [(None, "bfoot"), (None, "ffoot")],
            "humanoid.xml": [("torso", "left_shin"), ("torso", "right_lower_arm")],
            "humanoidstandup.xml": [("torso", "right_shin")], "reacher.xml": [(None, "fingertip")],
            "walker2d.xml": [(None, "foot_left")], "walker2d_v5.xml": [(None, "foot")]}
    files = sorted(assets.glob("*.xml"))
    assert len(files) >= 10
    count = 0
    for f in files:
        for base, tip in tips.get(f.name, [(None, None)]):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                ch = load_mjcf_chain(str(f), base, tip)
            Q = _configs(ch, 30)
            L = length_scale(ch.model)
            T_mj = mujoco_fk(_own(f), ch.base_link, ch.tip_link, Q)
            assert _rel(poe.fk(ch.model, Q), T_mj, L) <= TOL, f.name
            assert _rel(dh_mod.fk(poe_to_dh(ch.model), Q), T_mj, L) <= TOL, f.name
            if not ch.tip_link.startswith("body#"):
                T_pin = pinocchio_fk(str(f), ch.base_link, ch.tip_link, ch.model.names, Q)
                assert _rel(T_pin, T_mj, L) <= TOL, f.name
            count += 1
    assert count >= 15


@pytest.mark.parametrize("name", sorted(TWINS))
@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_export_round_trip(tmp_path, name, convention):
    tw = urdf.load_chain(str(TWINS[name]))
    dh = poe_to_dh(tw.model)
    text = mjcf_text(dh, convention, limits=urdf_limits(tw.urdf_text))
    p = tmp_path / f"{name}.xml"
    p.write_text(text)
    Q = _configs(tw)
    L = length_scale(tw.model)
    assert _rel(mujoco_fk(_own(p), dh.base_link, dh.tip_link, Q), dh_mod.fk(dh, Q), L) <= TOL
    back = load_mjcf_chain(str(p))
    assert (back.base_link, back.tip_link) == (dh.base_link, dh.tip_link)
    np.testing.assert_allclose(back.lower, tw.lower, atol=0)
    np.testing.assert_allclose(back.upper, tw.upper, atol=0)
    dh2 = poe_to_dh(back.model)
    _same_table(dh2, dh, L)


def test_export_refuses_helical_and_scale():
    h = DHModel(np.zeros(4), np.array([[0, 0, 0, 1.0]]), np.zeros(2), ("H",), pitch=np.array([0.1]),
                names=("screw",))
    with pytest.raises(InputError, match="screw.*helical"):
        mjcf_text(h)
    s = DHModel(np.zeros(4), np.array([[0, 0, 0, 1.0]]), np.zeros(2), ("R",), scale=np.array([2.0]), names=("j",))
    with pytest.raises(InputError, match="scale"):
        mjcf_text(s)


def _write(tmp_path, body, name="m.xml", head=""):
    p = tmp_path / name
    p.write_text(f"{head}<mujoco>{body}</mujoco>")
    return str(p)


def test_hostile_and_malformed(tmp_path):
    def err(text, match, name="m.xml", head="", **kw):
        with pytest.raises(InputError, match=match):
            load_mjcf_chain(_write(tmp_path, text, name, head), **kw)

    arm = '<worldbody><body name="a"><joint name="j"/><body name="b" pos="1 0 0"/></body></worldbody>'
    err(arm, "DOCTYPE", head='<!DOCTYPE m [<!ENTITY x "1">]>')
    err('<worldbody><body name="a" pos="nan 0 0"><joint/></body></worldbody>', "<body> 'a': NaN or inf in pos")
    err('<worldbody><body name="a" quat="1 0 0 0" euler="0 0 0"><joint/></body></worldbody>',
        "MuJoCo cannot read this model: multiple orientation specifiers")
    err('<worldbody><body name="a" quat="0 0 0 0"><joint/></body></worldbody>', "zero quaternion")
    err('<worldbody><body name="a"><freejoint/><body name="b"><joint name="j"/></body></body></worldbody>',
        "body 'a'.*free joint", base="world", tip="b")
    err('<worldbody><body name="a"><joint type="ball"/><body name="b"><joint/></body></body></worldbody>',
        "body 'a'.*ball", tip="b")
    err('<worldbody><body name="a"><joint/><body name="b"><joint/></body><body name="c"><joint/></body>'
        "</body></worldbody>", "ending at b, c")
    err(arm, "not a body", tip="nope")
    err('<worldbody><body name="a"><joint class="x"/></body></worldbody>', "unknown default class name 'x'")
    err('<default class="foo"><joint axis="1 0 0"/></default>' + arm, "top-level default class")  # MuJoCo refuses it
    err('<compiler coordinate="global"/>' + arm, "global coordinates")
    err('<worldbody><body name="a"><joint type="spring"/></body></worldbody>', "invalid keyword: 'spring'")
    (tmp_path / "loop.xml").write_text('<mujoco><include file="loop.xml"/></mujoco>')
    err('<include file="loop.xml"/>', "loop")
    err('<include file="../outside.xml"/>', "outside the model's folder .*pass --root DIR")
    err('<include file="missing.xml"/>', "no such file")
    (tmp_path / "ent.xml").write_text('<!DOCTYPE m [<!ENTITY x "1">]><mujoco/>')
    err('<include file="ent.xml"/>' + arm, "DOCTYPE")
    with pytest.raises(InputError, match="expected <mujoco>"):
        p = tmp_path / "r.xml"
        p.write_text("<robot/>")
        load_mjcf_chain(str(p))


def test_include_resolves_like_mujoco(tmp_path):
    """Nested includes are relative to the top-level file's folder, as MuJoCo resolves them."""
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "a.xml").write_text(
        '<mujoco><worldbody><body name="a"><joint name="j"/><geom size="0.1"/><include file="b.xml"/>'
        "</body></worldbody></mujoco>")
    (tmp_path / "b.xml").write_text('<mujoco><body name="tip" pos="3 0 0"/></mujoco>')
    (tmp_path / "sub" / "b.xml").write_text('<mujoco><body name="tip" pos="2 0 0"/></mujoco>')
    p = _write(tmp_path, '<include file="sub/a.xml"/>')
    ch = load_mjcf_chain(p)
    Q = np.array([[0.0], [0.7]])
    T = mujoco_fk(_own(p), "world", "tip", Q)
    assert T[0, 0, 3] == 3.0
    assert _rel(poe.fk(ch.model, Q), T, 3.0) <= TOL


def test_is_mjcf():
    assert is_mjcf('<?xml version="1.0"?>\n<!-- c --><mujoco model="x"/>')
    assert not is_mjcf("<robot name='x'/>") and not is_mjcf("<mujocox/>")
