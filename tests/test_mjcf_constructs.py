"""MJCF constructs MuJoCo's parser defines (tests/data/mjcf/constructs), and the guards in front of it.

Each construct file converts, and verifies against MuJoCo at 1e-12 of the reach through the CLI.  The
independent oracle is MuJoCo's own compile of the file by path (``MjModel.from_xml_path``, opening the
file and its includes itself, with no part of poe2dh's reader): the table has the joints MuJoCo's body
tree has from the base to the tip, and its FK is MuJoCo's there.  Merged top-level defaults, attach
(a prefixed model with its own include), replicate (a copy's pose), two worldbodies, frames with
childclass and a joint inside a frame, and ``<compiler angle="radian" eulerseq="ZYX">``.

Guards: an include or attached model is read only from the model's folder or a --root, after symlinks;
a FIFO include or model is refused unopened and a FIFO mesh is never opened; a nested replicate is
refused before MuJoCo spends its quadratic time on it; without MuJoCo, MJCF input is one line naming
the extra.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import cli_run
from poe2dh.core import dh as dh_mod
from poe2dh.core.poe import length_scale
from poe2dh.io import load, read_table

mujoco = pytest.importorskip("mujoco", reason="mujoco is a test dependency (pip install -e '.[test]')")

from poe2dh.checks.mujoco import mujoco_fk  # noqa: E402  (needs mujoco)

ROOT = Path(__file__).resolve().parents[1]
CONSTRUCTS = ROOT / "tests" / "data" / "mjcf" / "constructs"
TOL = 1e-12

#: file -> (--tip, expected chain: base body, joint names)
CASES = {
    "merged_defaults.xml": (None, "base", ("j1", "j2", "j3")),
    "attach.xml": (None, "world", ("turret", "left_shoulder", "left_elbow", "left_wrist")),
    "replicate.xml": ("tip2", "world", ("spin", "lift2", "curl2")),
    "two_worldbodies.xml": (None, "world", ("j1", "j2", "j3")),
    "frames_childclass.xml": (None, "world", ("yaw", "shoulder", "elbow", "twist")),
    "compiler_angle_eulerseq.xml": (None, "world", ("j1", "j2", "j3", "j4")),
}


def _mujoco_chain(m, base: str, tip: str) -> tuple:
    """Joint names from base to tip in MuJoCo's own compiled body tree."""
    ib = 0 if base == "world" else mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, base)
    b, bodies = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, tip), []
    while b != ib:
        bodies.append(b)
        b = int(m.body_parentid[b])
    return tuple(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for b in reversed(bodies)
                 for j in range(m.body_jntadr[b], m.body_jntadr[b] + m.body_jntnum[b]))


def test_constructs_are_documented():
    listed = {line.split("`")[1] for line in (CONSTRUCTS / "README.md").read_text().splitlines()
              if line.startswith("| `")}
    assert listed == {p.name for p in CONSTRUCTS.glob("*.xml")} == set(CASES)


@pytest.mark.parametrize("name", sorted(CASES))
def test_construct_converts_and_verifies_against_mujoco(tmp_path, name):
    tip, base, joints = CASES[name]
    path = CONSTRUCTS / name
    chain = ["--tip", tip] if tip else []
    out = tmp_path / "table.json"
    run = cli_run("convert", path, *chain, "--format", "json", "-o", out)
    assert run.returncode == 0, run.stderr
    table = read_table(str(out))
    assert table.names == joints and table.base_link == base
    run = cli_run("verify", path, *chain, "--samples", "200", "--tolerance", f"{TOL:g}", "--format", "json")
    rep = json.loads(run.stdout)
    assert run.returncode == 0 and rep["ok"] and rep["oracle"].startswith("mujoco"), run.stderr
    # MuJoCo's own compile of the file: the same joints from base to tip, and the table's FK.
    m = mujoco.MjModel.from_xml_path(str(path))
    assert _mujoco_chain(m, base, table.tip_link) == joints
    src = load(str(path), tip=tip)
    rng = np.random.default_rng(11)
    Q = src.chain.lower + (src.chain.upper - src.chain.lower) * rng.random((100, len(joints)))
    L = length_scale(src.model)
    T = mujoco_fk(m, base, table.tip_link, Q)
    assert np.abs(dh_mod.fk(table, Q) - T).max() <= TOL * L


def test_construct_details_are_mujocos():
    """What the old own-parser reader got wrong, one number each: the merged defaults' range, the attached
    model's ref (degrees), the replica's pose, the radian ranges."""
    merged = load(str(CONSTRUCTS / "merged_defaults.xml")).chain
    np.testing.assert_allclose(merged.lower, [-math.pi / 2] * 3, rtol=0, atol=1e-15)
    attach = load(str(CONSTRUCTS / "attach.xml")).chain
    m = mujoco.MjModel.from_xml_path(str(CONSTRUCTS / "attach.xml"))
    assert m.qpos0[m.joint("left_elbow").qposadr[0]] == pytest.approx(math.radians(20), abs=1e-15)
    assert attach.limited == (False, True, True, False)
    rep = load(str(CONSTRUCTS / "replicate.xml"), tip="tip2")
    T0 = rep.model.M  # copy 2: turned 180 degrees about the hub and raised 2 x 5 cm
    assert T0[2, 3] == pytest.approx(0.5 + 0.1, abs=1e-15) and T0[0, 3] < -0.2
    angles = load(str(CONSTRUCTS / "compiler_angle_eulerseq.xml")).chain
    np.testing.assert_array_equal(angles.lower[:3], [-2.0, -1.5, -0.1])


# --------------------------------------------------------------------------- guards in front of MuJoCo


ARM = ('<worldbody><body name="a"><joint name="j"/><geom size="0.1"/><body name="b" pos="1 0 0"/></body>'
       '</worldbody>')


def _model(folder: Path, body: str, name="m.xml") -> Path:
    p = folder / name
    p.write_text(f"<mujoco>{body}</mujoco>")
    return p


def test_root_allows_an_include_outside_the_folder(tmp_path):
    """A benchmark's <include file="../scene/basic_scene.xml">: refused naming the include and --root; allowed
    with --root (the folder of the scene); the table is MuJoCo's."""
    (tmp_path / "scene").mkdir()
    (tmp_path / "scene" / "basic_scene.xml").write_text('<mujoco><default><joint axis="0 1 0"/></default></mujoco>')
    (tmp_path / "robot").mkdir()
    p = _model(tmp_path / "robot", '<include file="../scene/basic_scene.xml"/>' + ARM)
    run = cli_run("convert", p, "--format", "json")
    assert run.returncode == 2 and "<include file='../scene/basic_scene.xml'>" in run.stderr, run.stderr
    assert "outside the model's folder" in run.stderr and "--root" in run.stderr
    run = cli_run("convert", p, "--format", "json", "--root", tmp_path / "scene")
    assert run.returncode == 0, run.stderr
    assert abs(json.loads(run.stdout)["joints"][0]["alpha"]) == pytest.approx(math.pi / 2, abs=1e-15)  # the y axis
    run = cli_run("verify", p, "--root", tmp_path / "scene", "--samples", "20")
    assert run.returncode == 0, run.stderr


def test_a_symlinked_include_does_not_lead_out_of_the_folder(tmp_path):
    """The link lies inside the model's folder, its target outside: refused (realpath), naming the link's target."""
    (tmp_path / "outside").mkdir()
    (tmp_path / "outside" / "defaults.xml").write_text('<mujoco><default><joint axis="0 1 0"/></default></mujoco>')
    (tmp_path / "robot").mkdir()
    (tmp_path / "robot" / "defaults.xml").symlink_to(tmp_path / "outside" / "defaults.xml")
    p = _model(tmp_path / "robot", '<include file="defaults.xml"/>' + ARM)
    run = cli_run("convert", p)
    assert run.returncode == 2 and "a link to" in run.stderr and "--root" in run.stderr, run.stderr
    assert cli_run("convert", p, "--root", tmp_path / "outside").returncode == 0


def test_an_attached_model_outside_the_folder_is_refused(tmp_path):
    (tmp_path / "arms").mkdir()
    (tmp_path / "arms" / "arm.xml").write_text(f"<mujoco>{ARM}</mujoco>")
    (tmp_path / "robot").mkdir()
    p = _model(tmp_path / "robot", '<asset><model name="arm" file="../arms/arm.xml"/></asset><worldbody>'
               '<body name="m"><joint name="t"/><geom size="0.1"/><attach model="arm" body="a" prefix="x_"/></body>'
               '</worldbody>')
    run = cli_run("convert", p)
    assert run.returncode == 2 and "<model file='../arms/arm.xml'>" in run.stderr and "--root" in run.stderr
    run = cli_run("convert", p, "--root", tmp_path / "arms", "--format", "json")
    assert run.returncode == 0 and [j["name"] for j in json.loads(run.stdout)["joints"]] == ["t", "x_j"]


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="FIFOs are POSIX")
def test_fifos_are_never_opened(tmp_path):
    """A FIFO as include or attached model is refused unopened; a FIFO as mesh file is never opened: convert and
    verify finish (a reader that opened it would wait forever)."""
    os.mkfifo(tmp_path / "fifo.xml")
    os.mkfifo(tmp_path / "fifo.stl")
    for body in ('<include file="fifo.xml"/>' + ARM, '<asset><model name="x" file="fifo.xml"/></asset>' + ARM):
        t0 = time.monotonic()
        run = cli_run("convert", _model(tmp_path, body))
        assert run.returncode == 2 and "not a regular file" in run.stderr, run.stderr
        assert time.monotonic() - t0 < 10
    p = _model(tmp_path, '<asset><mesh name="m" file="fifo.stl"/></asset><worldbody><body name="a"><joint name="j"/>'
               '<geom type="mesh" mesh="m"/><body name="b" pos="1 0 0"/></body></worldbody>')
    assert cli_run("convert", p).returncode == 0
    run = cli_run("verify", p, "--samples", "20")
    assert run.returncode == 0, run.stderr


def test_replicate_and_size_are_bounded_before_mujoco(tmp_path):
    """A nested replicate (27 000 copies: minutes in MuJoCo) is refused at once, naming the bound."""
    nest = '<replicate count="30">' * 3 + '<body><joint/><geom size="0.01"/></body>' + "</replicate>" * 3
    t0 = time.monotonic()
    run = cli_run("convert", _model(tmp_path, f"<worldbody>{nest}</worldbody>"))
    assert run.returncode == 2 and "<replicate> would make" in run.stderr, run.stderr
    assert time.monotonic() - t0 < 5
    flat = "".join(f'<body name="b{i}"><joint/><geom size="0.01"/></body>' for i in range(8000))
    run = cli_run("convert", _model(tmp_path, f"<worldbody>{flat}</worldbody>", "flat.xml"))
    assert run.returncode == 2 and "expands to" in run.stderr, run.stderr


def test_without_mujoco_mjcf_is_one_line_naming_the_extra(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco raises ImportError
    for cmd in ("convert", "verify"):
        run = cli_run(cmd, ROOT / "tests" / "data" / "mjcf" / "ur5e.xml")
        assert run.returncode == 2 and run.stdout == "", run.stderr
        assert run.stderr.splitlines() == [f"poe2dh: error: {ROOT / 'tests' / 'data' / 'mjcf' / 'ur5e.xml'}: MJCF input "
                                           "needs mujoco, which is not installed: pip install 'poe2dh[mjcf]'"], run.stderr


def test_a_floating_robot_among_other_bodies_starts_at_its_free_body(tmp_path):
    """Several top-level bodies (a table, a floating robot): the default chain starts at the body of the free
    joint, with a note naming --base; an explicit base below the world through that joint is refused naming --base."""
    p = _model(tmp_path, '<worldbody><body name="table"><geom size="0.2"/></body><body name="robot" pos="1 0 0">'
               '<freejoint name="float"/><geom size="0.1"/><body name="l1" pos="0 0 0.2"><joint name="j1"/>'
               '<geom size="0.05"/><body name="l2" pos="0.3 0 0"><joint name="j2" axis="0 1 0"/><geom size="0.05"/>'
               '</body></body></body></worldbody>')
    run = cli_run("verify", p, "--samples", "20", "--format", "json")
    rep = json.loads(run.stdout)
    assert run.returncode == 0 and (rep["base_link"], rep["tip_link"]) == ("robot", "l2"), run.stderr
    assert "body 'robot' moves on a free joint (a floating base)" in run.stderr and "--base" in run.stderr
    run = cli_run("convert", p, "--base", "world", "--tip", "l2")
    assert run.returncode == 2 and "free joint ('float')" in run.stderr and "--base robot" in run.stderr, run.stderr
