"""Malformed or unsupported URDF/xacro input through the CLI: exit 2, one line on stderr, no traceback."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import cli_run

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "robots"

LIMIT = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'


def run(*args, env=None, cwd=None):
    """In-process (conftest.cli_run) unless a test needs another environment (a subprocess then)."""
    if env is None:
        return cli_run(*args, cwd=cwd)
    return subprocess.run([sys.executable, "-m", "poe2dh.cli", *map(str, args)], capture_output=True,
                          text=True, env=env, cwd=cwd, timeout=120)


def assert_input_error(res, *fragments):
    """Exit 2, exactly one line on stderr (poe2dh: error: ...), no traceback, nothing on stdout."""
    assert res.returncode == 2, (res.returncode, res.stdout, res.stderr)
    lines = res.stderr.splitlines()
    assert len(lines) == 1, res.stderr
    assert "Traceback" not in res.stderr and "Traceback" not in res.stdout
    assert lines[0].startswith("poe2dh: error: "), lines[0]
    assert res.stdout == ""
    for f in fragments:
        assert f in lines[0], (f, lines[0])
    return lines[0]


def robot(body: str, name="t", ns="") -> str:
    return f'<?xml version="1.0"?>\n<robot name="{name}"{ns}>\n{body}\n</robot>\n'


def links(*names):
    return "\n".join(f'<link name="{n}"/>' for n in names)


def joint(name, jtype, parent, child, axis="0 0 1", origin='<origin xyz="0 0 0.1" rpy="0 0 0"/>', extra=""):
    ax = f'<axis xyz="{axis}"/>' if axis is not None else ""
    lim = LIMIT if jtype in ("revolute", "prismatic") else ""
    return (f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/><child link="{child}"/>'
            f"{origin}{ax}{lim}{extra}</joint>")


def write(tmp_path, text, name="r.urdf"):
    p = tmp_path / name
    p.write_text(text)
    return p


def two_joint(extra_links=(), extra_joints=(), j2type="revolute", j2extra=""):
    return robot(links("b", "l1", "l2", *extra_links) + "\n" + "\n".join(
        [joint("j1", "revolute", "b", "l1"), joint("j2", j2type, "l1", "l2", extra=j2extra), *extra_joints]))


# ----------------------------------------------------------------------------- chain selection


def test_unknown_base():
    assert_input_error(run("convert", ROBOTS / "ur5e.urdf", "--base", "no_such_link"), "no_such_link")


def test_unknown_tip():
    assert_input_error(run("convert", ROBOTS / "ur5e.urdf", "--tip", "no_such_link"), "no_such_link")


def test_tip_not_below_base():
    assert_input_error(run("convert", ROBOTS / "ur5e.urdf", "--base", "tool0", "--tip", "base_link"),
                       "not below")


def test_tip_in_a_sibling_branch(erd):
    # baxter: right_gripper is not below left_arm_mount
    path = erd / "baxter_description/urdf/baxter.urdf"
    assert_input_error(run("convert", path, "--base", "left_arm_mount", "--tip", "right_gripper"), "not below")


def test_ambiguous_default_tip(erd):
    # example-robot-data's centauro: two 7-joint arms (panda's second finger is a mimic joint,
    # so its unique longest chain ends at panda_leftfinger)
    line = assert_input_error(run("convert", erd / "centauro_description/urdf/centauro.urdf"), "--tip")
    assert "arm1_6" in line and "arm2_6" in line


def test_several_roots_without_base(tmp_path):
    text = robot(links("b", "l1", "c", "l2") + "\n" + joint("j1", "revolute", "b", "l1") + "\n"
                 + joint("j2", "revolute", "c", "l2"))
    assert_input_error(run("convert", write(tmp_path, text)), "--base")


# ----------------------------------------------------------------------------- joints on the chain


def test_floating_joint_on_the_chain(tmp_path):
    p = write(tmp_path, two_joint(j2type="floating"))
    assert_input_error(run("convert", p, "--tip", "l2"), "floating")


def test_planar_joint_on_the_chain(tmp_path):
    p = write(tmp_path, two_joint(j2type="planar"))
    assert_input_error(run("convert", p, "--tip", "l2"), "planar")


def test_mimic_joint_on_the_chain(tmp_path):
    p = write(tmp_path, two_joint(j2extra='<mimic joint="j1" multiplier="1" offset="0"/>'))
    assert_input_error(run("convert", p, "--tip", "l2"), "mimic")


def test_no_movable_joints(tmp_path):
    text = robot(links("b", "l1", "l2") + "\n" + joint("f1", "fixed", "b", "l1", axis=None) + "\n"
                 + joint("f2", "fixed", "l1", "l2", axis=None))
    p = write(tmp_path, text)
    assert_input_error(run("convert", p), "no movable joint")
    assert_input_error(run("convert", p, "--tip", "l2"), "no movable joint")


def test_no_joints_at_all(tmp_path):
    assert_input_error(run("convert", write(tmp_path, robot(links("b")))))


# ----------------------------------------------------------------------------- file and XML level


def test_missing_file(tmp_path):
    assert_input_error(run("convert", tmp_path / "absent.urdf"), "absent.urdf")
    assert_input_error(run("verify", tmp_path / "absent.urdf"), "absent.urdf")


def test_a_directory(tmp_path):
    d = tmp_path / "dir.urdf"
    d.mkdir()
    assert_input_error(run("convert", d), "directory")
    assert_input_error(run("convert", tmp_path), "directory")


def test_not_xml(tmp_path):
    assert_input_error(run("convert", write(tmp_path, "this is not a robot\n")), "XML")


def test_empty_file(tmp_path):
    assert_input_error(run("convert", write(tmp_path, "")), "empty")


def test_malformed_xml(tmp_path):
    assert_input_error(run("convert", write(tmp_path, '<robot name="x"><link name="a"></robot>\n')), "XML")


def test_wrong_root_element(tmp_path):
    assert_input_error(run("convert", write(tmp_path, '<sdf><model name="m"/></sdf>\n')), "robot")


def test_binary_file(tmp_path):
    p = tmp_path / "r.urdf"
    p.write_bytes(b"<robot>\x00\x01\x02</robot>")
    assert_input_error(run("convert", p))


def test_not_utf8(tmp_path):
    p = tmp_path / "r.urdf"
    p.write_bytes('<robot name="caf\u00e9"/>'.encode("latin-1"))
    assert_input_error(run("convert", p))


def test_joint_references_missing_link(tmp_path):
    text = robot(links("b", "l1") + "\n" + joint("j1", "revolute", "b", "l1") + "\n"
                 + joint("j2", "revolute", "l1", "ghost"))
    assert_input_error(run("convert", write(tmp_path, text)), "ghost")


def test_link_with_two_parents(tmp_path):
    text = robot(links("b", "a", "c") + "\n" + joint("j1", "revolute", "b", "a") + "\n"
                 + joint("j2", "revolute", "b", "c") + "\n" + joint("j3", "revolute", "a", "c"))
    assert_input_error(run("convert", write(tmp_path, text)), "two parents")


def test_cycle_without_root(tmp_path):
    text = robot(links("a", "b") + "\n" + joint("j1", "revolute", "a", "b") + "\n"
                 + joint("j2", "revolute", "b", "a"))
    assert_input_error(run("convert", write(tmp_path, text)), "cycle")


def test_cycle_away_from_the_root(tmp_path):
    text = robot(links("r", "a", "b", "c") + "\n" + joint("j0", "revolute", "r", "a") + "\n"
                 + joint("j1", "revolute", "b", "c") + "\n" + joint("j2", "revolute", "c", "b"))
    assert_input_error(run("convert", write(tmp_path, text)), "cycle")


def test_duplicate_joint_names(tmp_path):
    text = robot(links("b", "l1", "l2") + "\n" + joint("j1", "revolute", "b", "l1") + "\n"
                 + joint("j1", "revolute", "l1", "l2"))
    assert_input_error(run("convert", write(tmp_path, text)), "duplicate")


def test_duplicate_link_names(tmp_path):
    text = robot(links("b", "l1", "l1") + "\n" + joint("j1", "revolute", "b", "l1"))
    assert_input_error(run("convert", write(tmp_path, text)), "duplicate")


def test_unknown_joint_type(tmp_path):
    assert_input_error(run("convert", write(tmp_path, two_joint(j2type="ballsocket"))), "ballsocket")


def test_zero_axis(tmp_path):
    text = robot(links("b", "l1") + "\n" + joint("j1", "revolute", "b", "l1", axis="0 0 0"))
    assert_input_error(run("convert", write(tmp_path, text)), "axis")


@pytest.mark.parametrize("xyz", ["0 nan 0.1", "0 0 NaN", "inf 0 0"])
def test_nan_in_origin(tmp_path, xyz):
    text = robot(links("b", "l1") + "\n" + joint("j1", "revolute", "b", "l1",
                                                  origin=f'<origin xyz="{xyz}" rpy="0 0 0"/>'))
    assert_input_error(run("convert", write(tmp_path, text)), "j1")


def test_nan_in_rpy_and_axis(tmp_path):
    t1 = robot(links("b", "l1") + "\n" + joint("j1", "revolute", "b", "l1", origin='<origin rpy="0 nan 0"/>'))
    assert_input_error(run("convert", write(tmp_path, t1, "a.urdf")), "j1")
    t2 = robot(links("b", "l1") + "\n" + joint("j1", "revolute", "b", "l1", axis="0 nan 1"))
    assert_input_error(run("convert", write(tmp_path, t2, "b.urdf")), "j1")


def test_bad_origin_numbers(tmp_path):
    t1 = robot(links("b", "l1") + "\n" + joint("j1", "revolute", "b", "l1", origin='<origin xyz="0 0"/>'))
    assert_input_error(run("convert", write(tmp_path, t1, "a.urdf")), "j1")
    t2 = robot(links("b", "l1") + "\n" + joint("j1", "revolute", "b", "l1", origin='<origin xyz="0 zero 0"/>'))
    assert_input_error(run("convert", write(tmp_path, t2, "b.urdf")), "j1")


def test_screw_joint_without_pitch(tmp_path):
    text = robot(links("b", "l1") + '\n<drake:joint name="s" type="screw"><parent link="b"/><child link="l1"/>'
                 '<axis xyz="0 0 1"/></drake:joint>', ns=' xmlns:drake="http://drake.mit.edu"')
    assert_input_error(run("convert", write(tmp_path, text)), "screw_thread_pitch")


# ----------------------------------------------------------------------------- xacro without the extra


def test_xacro_without_xacrodoc(tmp_path):
    fake = tmp_path / "fake"
    fake.mkdir()
    (fake / "xacrodoc.py").write_text('raise ImportError("simulated: xacrodoc is not installed")\n')
    x = write(tmp_path, '<?xml version="1.0"?>\n<robot name="x" xmlns:xacro="http://www.ros.org/wiki/xacro">\n'
              + links("b", "l1") + "\n" + joint("j1", "revolute", "b", "l1") + "\n</robot>\n", "r.xacro")
    env = dict(os.environ)
    env["PYTHONPATH"] = str(fake) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    # the fake module really shadows the installed one
    chk = subprocess.run([sys.executable, "-c", "import xacrodoc"], env=env, capture_output=True, text=True)
    assert chk.returncode != 0 and "simulated" in chk.stderr
    line = assert_input_error(run("convert", x, env=env), "xacrodoc")
    assert "pip install" in line
    # a plain URDF still works in the same environment
    assert run("convert", ROBOTS / "ur5e.urdf", env=env).returncode == 0


def test_xacro_compile_error(tmp_path):
    x = write(tmp_path, '<?xml version="1.0"?>\n<robot name="x" xmlns:xacro="http://www.ros.org/wiki/xacro">\n'
              '<link name="${undefined_property}"/>\n</robot>\n', "r.xacro")
    assert_input_error(run("convert", x), "xacro")


# ----------------------------------------------------------------------------- entities


ENTITY_URDF = """<?xml version="1.0"?>
<!DOCTYPE robot [
  <!ENTITY len "0.1">
]>
<robot name="e">
  <link name="b"/><link name="l1"/>
  <joint name="j1" type="revolute"><parent link="b"/><child link="l1"/>
    <origin xyz="0 0 &len;"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""


@pytest.mark.parametrize("command", ["convert", "verify"])
def test_doctype_with_entity(tmp_path, command):
    p = write(tmp_path, ENTITY_URDF)
    out = tmp_path / "out.json"
    args = ["--format", "json"] + (["-o", out] if command == "convert" else [])
    assert_input_error(run(command, p, *args), "DOCTYPE")
    assert not out.exists()
    assert [f.name for f in tmp_path.iterdir()] == ["r.urdf"]  # no temporary file left either


def test_doctype_with_external_entity(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("0.1")
    text = ENTITY_URDF.replace('<!ENTITY len "0.1">', f'<!ENTITY len SYSTEM "file://{secret}">')
    assert_input_error(run("convert", write(tmp_path, text), "-o", tmp_path / "o.txt"), "DOCTYPE")
    assert not (tmp_path / "o.txt").exists()


def test_entity_in_xacro(tmp_path):
    text = ENTITY_URDF.replace('<robot name="e">',
                               '<robot name="e" xmlns:xacro="http://www.ros.org/wiki/xacro">')
    assert_input_error(run("convert", write(tmp_path, text, "r.xacro")), "DOCTYPE")
