"""SDFormat input and the sdf export: read by Drake's parser, checked against Drake's FK and the URDF twins.

* Acceptance 1: the SDF twins of the bundled robots (tests/data/sdf, written from the URDFs' numbers by
  make_twins.py, not by our writer) -- joints on <frame>s placed relative_to their parents, axes
  expressed_in the model frame, a nested model, SDFormat 1.6's and 1.9's pose defaults, a screw joint --
  give the same D-H table as their URDF twins to 1e-15 of the reach, and Drake's own FK of each file
  (CalcRelativeTransform at random q) agrees with the table to 1e-13.
* Acceptance 2: the exports of an SDF read back as the same robot in every machine format (compare SAME),
  the sdf export loads in Drake (its own parser, by path) with the table's FK, reads back as the same table
  digit for digit and writes again byte for byte.
* Acceptance 3: without Drake, SDF input is one line naming the extra (in-process and in a subprocess).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from conftest import cli_run
from poe2dh.core import dh as dh_mod
from poe2dh.core.poe import length_scale
from poe2dh.conversion.standard import poe_to_dh
from poe2dh.io import EXTENSIONS, convert, load, loads

pydrake = pytest.importorskip("pydrake", reason="drake is a test dependency (pip install -e '.[test]')")

from poe2dh.checks.drake import drake_fk  # noqa: E402  (needs pydrake)
from poe2dh.formats.urdf import reader as urdf  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "robots"
SDF = ROOT / "tests" / "data" / "sdf"
TWINS = ("panda", "puma560", "scara", "screw_chain", "stanford_arm", "ur5e")
#: The construct each twin is written in (make_twins.py), checked to be in the file, so no twin silently loses it.
CONSTRUCTS = {"ur5e": ('<frame name="flange" attached_to=', '<pose relative_to="shoulder_pan_joint_origin"/>'),
              "panda": ('expressed_in="__model__"', '<sdf version="1.9">'),
              "puma560": ('<sdf version="1.6">', "<link name=\"link3\"><pose>"),
              "stanford_arm": ('<sdf version="1.6">', "<use_parent_model_frame>true</use_parent_model_frame>"),
              "scara": ('<model name="quill">', "<child>quill::link3</child>"),
              "screw_chain": ('type="screw"', "<screw_thread_pitch>0.01</screw_thread_pitch>")}
EXACT = 1e-15  # the table against its URDF twin's, x reach (lengths) and rad (angles)
TOL = 1e-13  # Drake's FK against the table, x reach


def _drake_by_path(path, base: str, tip: str, Q) -> np.ndarray:
    """Drake's own parse of the file by path (it opens the file itself) -> FK of frame tip in frame base at each q,
    the joints taken in the chain's order from Drake's tree."""
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    plant = MultibodyPlant(0.0)
    Parser(plant).AddModels(str(path))
    plant.Finalize()
    fb, ft = plant.GetFrameByName(base), plant.GetFrameByName(tip)
    joints, body = [], ft.body()
    while body.index() != fb.body().index():
        j = next(plant.get_joint(i) for i in plant.GetJointIndices() if plant.get_joint(i).child_body().index()
                 == body.index())
        if j.num_positions():
            joints.insert(0, j.position_start())
        body = j.parent_body()
    ctx = plant.CreateDefaultContext()
    out = []
    for q in Q:
        x = plant.GetPositions(ctx)
        x[joints] = q
        plant.SetPositions(ctx, x)
        out.append(plant.CalcRelativeTransform(ctx, fb, ft).GetAsMatrix4())
    return np.array(out)


def _configs(src, N=50, seed=3):
    lo, up = src.limits
    return lo + (up - lo) * np.random.default_rng(seed).random((N, src.model.n))


@pytest.fixture(scope="module")
def twins():
    return {name: (load(str(SDF / f"{name}.sdf")), urdf.load_chain(str(ROBOTS / f"{name}.urdf"))) for name in TWINS}


def test_the_twins_use_the_constructs_they_stand_for():
    for name, needles in CONSTRUCTS.items():
        text = (SDF / f"{name}.sdf").read_text()
        assert all(n in text for n in needles), name


@pytest.mark.parametrize("name", TWINS)
def test_twin_gives_the_urdfs_table_and_drakes_fk(twins, name):
    src, tw = twins[name]
    ch = src.chain
    assert src.kind == "sdf" and ch.base_link == tw.base_link
    assert ch.tip_link == ("quill::tool0" if name == "scara" else tw.tip_link)  # the nested model's link
    assert ch.model.names == tw.model.names and ch.model.types == tw.model.types
    # Drake reads no limits for a screw joint (its joint is unbounded, sampled over a turn), every other one's
    bounded = [t != "H" for t in tw.model.types]
    assert list(ch.limited) == bounded
    np.testing.assert_array_equal(ch.lower[bounded], tw.lower[bounded])
    np.testing.assert_array_equal(ch.upper[bounded], tw.upper[bounded])
    L = length_scale(tw.model)
    a, b = poe_to_dh(ch.model), poe_to_dh(tw.model)
    for x, y in ((a.joints, b.joints), (a.base[None], b.base[None]), (a.tool[None], b.tool[None])):
        assert np.abs(x[:, ::2] - y[:, ::2]).max() <= EXACT  # theta, alpha
        assert np.abs(x[:, 1::2] - y[:, 1::2]).max() <= EXACT * L  # d, a
    assert np.abs(a.pitch - b.pitch).max() <= EXACT * L and np.array_equal(a.scale, b.scale)
    Q = _configs(src)
    T = dh_mod.fk(a, Q)
    assert np.abs(drake_fk(ch, Q) - T).max() <= TOL * L
    assert np.abs(_drake_by_path(SDF / f"{name}.sdf", ch.base_link.split("::")[-1], ch.tip_link.split("::")[-1], Q)
                  - T).max() <= TOL * L


def test_a_construct_read_wrong_is_another_robot(twins, tmp_path):
    """Each construct matters: the same numbers without it are a different robot (so the twins test the reader)."""
    for name, old, new in (("panda", ' expressed_in="__model__"', ""),
                           ("stanford_arm", "<use_parent_model_frame>true</use_parent_model_frame>", ""),
                           ("scara", '<pose relative_to="joint3_origin"/>\n      <link name="link3"/>',
                            '<link name="link3"/>'),
                           ("ur5e", '<frame name="flange" attached_to="wrist_3_link"><pose>',
                            '<frame name="flange" attached_to="wrist_3_link"><pose relative_to="__model__">')):
        p = tmp_path / f"{name}.sdf"
        p.write_text((SDF / f"{name}.sdf").read_text().replace(old, new))
        assert p.read_text() != (SDF / f"{name}.sdf").read_text()
        run = cli_run("compare", p, ROBOTS / f"{name}.urdf")
        assert run.returncode == 1 and "DIFFERENT" in run.stdout, (name, run.stdout, run.stderr)


def test_verify_names_drake_and_catches_a_misread_axis(capsys, monkeypatch):
    run = cli_run("verify", SDF / "ur5e.sdf", "--samples", "100", "--tolerance", "1e-12", "--format", "json")
    rep = json.loads(run.stdout)
    assert run.returncode == 0 and rep["ok"] and rep["oracle"].startswith("drake (Drake's own parse"), run.stderr
    from poe2dh.formats.sdf import reader

    real = reader._joint_twist

    def flipped(plant, joint, where):  # a reader that reads one axis with the wrong sign
        t = real(plant, joint, where)
        return -t if joint.name() == "elbow_joint" else t

    monkeypatch.setattr(reader, "_joint_twist", flipped)
    run = cli_run("verify", SDF / "ur5e.sdf", "--samples", "50", "--format", "json")
    rep = json.loads(run.stdout)
    assert run.returncode == 1
    assert rep["dh"]["max_position_relative"] > 1e-3 and rep["poe"]["max_position_relative"] > 1e-3


def test_compare_with_the_urdf_twin_through_the_cli():
    for name in ("panda", "scara", "screw_chain"):
        run = cli_run("compare", SDF / f"{name}.sdf", ROBOTS / f"{name}.urdf", "--samples", "100")
        assert run.returncode == 0 and run.stdout.startswith("SAME robot"), (name, run.stdout, run.stderr)


@pytest.mark.parametrize("name", ["ur5e", "screw_chain", "scara"])
def test_exports_of_an_sdf_read_back_as_the_same_robot(tmp_path, twins, name):
    src = twins[name][0]
    for fmt in ("json", "csv", "yaml", "urdf", "mjcf", "sdf"):
        if fmt == "mjcf" and name == "screw_chain":
            continue  # MJCF has no helical joint (refused, tested with the MJCF export)
        out = tmp_path / f"{name}{EXTENSIONS[fmt]}"
        run = cli_run("convert", SDF / f"{name}.sdf", "-o", out)  # the extension picks the format
        assert run.returncode == 0, run.stderr
        back = cli_run("compare", SDF / f"{name}.sdf", out, "--samples", "100")
        assert back.returncode == 0 and back.stdout.startswith("SAME robot"), (fmt, back.stdout, back.stderr)
    # the sdf export: Drake loads it by path with the table's FK; it reads back as the table, limits included,
    # and a second read and write is byte-identical
    out, again = tmp_path / f"{name}.sdf", tmp_path / "again.sdf"
    dh = convert(src, warn=False).dh
    Q = _configs(src)
    L = length_scale(src.model)
    assert np.abs(_drake_by_path(out, dh.base_link, dh.tip_link.split("::")[-1], Q) - dh_mod.fk(dh, Q)).max() <= TOL * L
    back = load(str(out))
    assert np.array_equal(back.dh.joints, dh.joints) and np.array_equal(back.dh.base, dh.base)
    assert np.array_equal(back.dh.tool, dh.tool) and np.array_equal(back.dh.pitch, dh.pitch)
    assert back.dh.names == dh.names and (back.dh.base_link, back.dh.tip_link) == (dh.base_link, dh.tip_link)
    np.testing.assert_array_equal(back.chain.lower, src.chain.lower)
    np.testing.assert_array_equal(back.chain.upper, src.chain.upper)
    assert dict(back.chain.joint_limits) == dict(src.chain.joint_limits)  # efforts and velocities too
    assert cli_run("convert", out, "-o", again).returncode == 0
    assert again.read_bytes() == out.read_bytes()


# --------------------------------------------------------------------------- property tests over random chains


def _rpy_matrix(r, p, y):
    """Rz(y) Ry(p) Rx(r), SDFormat's roll-pitch-yaw (written here, not poe2dh's)."""
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], [-sp, cp * sr, cp * cr]])


coords = st.floats(-0.5, 0.5, allow_nan=False, allow_infinity=False)
angles = st.floats(-math.pi, math.pi, allow_nan=False, allow_infinity=False)
#: SDFormat refuses a subnormal number as out of range (tested with the hostile numbers); the readers' inputs have none
normal_coords = st.floats(-0.5, 0.5, allow_nan=False, allow_infinity=False, allow_subnormal=False)
normal_angles = st.floats(-math.pi, math.pi, allow_nan=False, allow_infinity=False, allow_subnormal=False)


@st.composite
def random_sdf(draw):
    """A random serial chain as SDFormat, in one of two spellings of the same numbers: URDF-like (each joint posed
    relative_to its parent link, each link relative_to its joint, axes in the joint frame), or every link posed in
    the model frame (composed here) with the axes expressed_in the model frame."""
    n = draw(st.integers(1, 6))
    style = draw(st.sampled_from(["relative", "model"]))
    joints, X = [], np.eye(4)
    for i in range(n):
        xyz, rpy = [draw(normal_coords) for _ in range(3)], [draw(normal_angles) for _ in range(3)]
        axis = np.array([draw(normal_coords) for _ in range(3)])
        if np.linalg.norm(axis) < 0.1:
            axis = np.array([0.0, 0.0, 1.0])
        kind = draw(st.sampled_from(["revolute", "revolute", "prismatic"]))
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = _rpy_matrix(*rpy), xyz
        X = X @ T
        joints.append((kind, xyz, rpy, axis, X.copy()))
    lines = ['<sdf version="1.9"><model name="rand"><link name="l0"/>']
    for i, (kind, xyz, rpy, axis, Xi) in enumerate(joints, 1):
        if style == "relative":
            pose, link = f'<pose relative_to="l{i - 1}">{" ".join(map(repr, xyz + rpy))}</pose>', \
                f'<link name="l{i}"><pose relative_to="j{i}"/></link>'
            ax = f"<xyz>{' '.join(map(repr, axis.tolist()))}</xyz>"
        else:
            R = Xi[:3, :3]
            r, p, y = (math.atan2(R[2, 1], R[2, 2]), math.atan2(-R[2, 0], math.hypot(R[2, 1], R[2, 2])),
                       math.atan2(R[1, 0], R[0, 0]))
            numbers = " ".join(map(repr, [*Xi[:3, 3].tolist(), r, p, y]))
            pose, link = "", f'<link name="l{i}"><pose>{numbers}</pose></link>'
            ax = f'<xyz expressed_in="__model__">{" ".join(map(repr, (R @ axis).tolist()))}</xyz>'
        lines.append(f'<joint name="j{i}" type="{kind}">{pose}<parent>l{i - 1}</parent><child>l{i}</child>'
                     f"<axis>{ax}<limit><lower>-2</lower><upper>2</upper></limit></axis></joint>{link}")
    return "".join(lines) + "</model></sdf>", n


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_sdf(), st.integers(0, 2**32 - 1))
def test_random_chains_read_as_drakes_fk_says(case, seed):
    text, n = case
    src = loads(text, "sdf")
    conv = convert(src, warn=False)
    Q = np.random.default_rng(seed).uniform(-2, 2, (8, n))
    T = drake_fk(src.chain, Q)
    L = length_scale(src.model)
    from poe2dh.conversion.standard import error_bound
    from poe2dh.core.poe import fk as poe_fk

    assert np.abs(poe_fk(src.model, Q) - T).max() <= 1e-12 * L
    assert np.abs(dh_mod.fk(conv.dh, Q) - T).max() <= max(1e-12 * L, 2 * error_bound(conv))


@st.composite
def random_tables(draw):
    from poe2dh.core.dh import DHModel

    n = draw(st.integers(1, 6))
    row = lambda: [draw(angles), draw(coords), draw(angles), draw(coords)]  # noqa: E731
    types = tuple(draw(st.sampled_from(["R", "P", "H"])) for _ in range(n))
    pitch = np.array([draw(st.floats(-0.1, 0.1)) if t == "H" else 0.0 for t in types])
    lo = np.array([-1.5 if t != "P" else -0.2 for t in types])
    return DHModel(np.array(row()), np.array([row() for _ in range(n)]), np.array([draw(angles), draw(coords)]),
                   types, pitch=pitch, names=tuple(f"q{i}" for i in range(n)), robot="r", base_link="b",
                   tip_link="t", length_unit="m", lower=lo, upper=-lo)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_tables(), st.sampled_from(["standard", "modified"]))
def test_random_tables_written_as_sdf_load_in_drake_and_read_back(tmp_path_factory, table, convention):
    from poe2dh.io import export

    p = tmp_path_factory.mktemp("t") / "t.sdf"
    text = export(table, "sdf", convention)
    p.write_text(text)
    Q = np.random.default_rng(1).uniform(-1, 1, (8, table.n))
    L = max(1.0, float(np.abs(table.joints[:, [1, 3]]).sum()))
    assert np.abs(_drake_by_path(p, "b", "t", Q) - dh_mod.fk(table, Q)).max() <= 1e-12 * L
    back = load(str(p))
    assert np.array_equal(back.dh.joints, table.joints) and np.array_equal(back.dh.pitch, table.pitch)
    np.testing.assert_array_equal(back.chain.lower[np.array(table.types) != "H"],
                                  table.lower[np.array(table.types) != "H"])
    assert export(back.dh, "sdf", convention) == text
