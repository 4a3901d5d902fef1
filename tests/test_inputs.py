"""How a model reaches the readers, through the CLI: --root, xacro arguments, standard input, packages found on
the ROS paths, a mobile base, a .urdf that is xacro; and poe2dh.loads / poe2dh.load in the library.

Oracles: Pinocchio's parse of the URDF that xacro made (verify's pinocchio-urdf), the same model read
from its file, and the file's own numbers.  The URDF ``<axis>`` rule is urdfdom's, checked against
Pinocchio's parse of the same text.
"""

from __future__ import annotations

import io
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import poe2dh
from conftest import cli_run
from poe2dh.checks.verify import quiet_stderr
from poe2dh.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
ARM = DATA / "xacro_pkg" / "demo_description" / "urdf" / "arm.urdf.xacro"
UR5E = ROOT / "robots" / "ur5e.urdf"

pytest.importorskip("xacrodoc", reason="xacro input is a test dependency (pip install -e '.[test,xacro]')")


def _names(run) -> list[str]:
    assert run.returncode == 0, run.stderr
    return [j["name"] for j in json.loads(run.stdout)["joints"]]


# --------------------------------------------------------------------------- xacro arguments


def test_xacro_arguments_on_the_command_line():
    """prefix:=l_ with_wrist:=false, anywhere among the arguments, as xacro takes them; verify holds the table to
    Pinocchio's parse of the URDF xacro made with them."""
    assert _names(cli_run("convert", ARM, "--format", "json")) == ["demo_j1", "demo_j2", "demo_j3", "demo_j4"]
    assert _names(cli_run("convert", "prefix:=l_", ARM, "with_wrist:=false", "--format", "json")) == \
        ["l_j1", "l_j2", "l_j3"]
    run = cli_run("verify", ARM, "prefix:=l_", "--samples", "30", "--format", "json")
    rep = json.loads(run.stdout)
    assert run.returncode == 0 and rep["oracle"].startswith("pinocchio-urdf") and rep["tip_link"] == "l_flange"
    run = cli_run("compare", ARM, ARM, "prefix:=l_", "--samples", "10")  # both sides get the arguments
    assert run.returncode == 0 and "SAME" in run.stdout, run.stderr
    run = cli_run("convert", UR5E, "prefix:=l_")  # a plain URDF: said, not an error
    assert run.returncode == 0 and "xacro arguments (prefix:=l_) ignored: not a xacro model" in run.stderr


def test_a_urdf_that_is_xacro_is_read_as_xacro(tmp_path):
    """A .urdf whose <robot> declares the xacro namespace and uses it: expanded, with a note (else 'not numbers')."""
    f = tmp_path / "r.urdf"
    f.write_text('<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:property name="L" value="0.5"/>'
                 '<link name="b"/><link name="l"/><joint name="j" type="revolute"><parent link="b"/><child link="l"/>'
                 '<origin xyz="0 0 ${L}"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>'
                 "</joint></robot>")
    run = cli_run("convert", f, "--format", "json")
    assert run.returncode == 0 and "declares the xacro namespace: read as xacro" in run.stderr, run.stderr
    assert json.loads(run.stdout)["joints"][0]["d"] == 0.5
    # a compiled URDF that only kept the declaration (many do) is plain URDF: no note
    run = cli_run("convert", ROOT / "robots" / "panda.urdf", "--format", "json")
    assert run.returncode == 0 and run.stderr == ""


# --------------------------------------------------------------------------- --root and the ROS paths


def _ros_package(folder: Path, name="other_pkg") -> Path:
    pkg = folder / name
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "package.xml").write_text(f"<package format='3'><name>{name}</name></package>")
    (pkg / "urdf" / "tool.xacro").write_text(
        '<robot xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:macro name="tool" params="parent">'
        '<link name="tool0"/><joint name="tool_fixed" type="fixed"><parent link="${parent}"/><child link="tool0"/>'
        '<origin xyz="0 0 0.25"/></joint></xacro:macro></robot>')
    return pkg


def _main_xacro(folder: Path, include: str) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    f = folder / "robot.xacro"
    f.write_text('<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">'
                 f'<xacro:include filename="{include}"/><link name="b"/><link name="l"/>'
                 '<joint name="j" type="revolute"><parent link="b"/><child link="l"/><origin xyz="0 0 0.5"/>'
                 '<axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
                 '<xacro:tool parent="l"/></robot>')
    return f


def test_root_allows_a_xacro_include_outside_the_folder(tmp_path):
    pkg = _ros_package(tmp_path / "shared")
    f = _main_xacro(tmp_path / "robot", "../shared/other_pkg/urdf/tool.xacro")
    run = cli_run("convert", f)
    assert run.returncode == 2 and "include of '../shared/other_pkg/urdf/tool.xacro'" in run.stderr
    assert "outside the model's folder" in run.stderr and "--root" in run.stderr, run.stderr
    run = cli_run("verify", f, "--root", pkg, "--samples", "20", "--format", "json")
    assert run.returncode == 0 and json.loads(run.stdout)["tip_link"] == "tool0", run.stderr


@pytest.mark.parametrize("variable", ["ROS_PACKAGE_PATH", "AMENT_PREFIX_PATH"])
def test_find_through_the_ros_paths(tmp_path, monkeypatch, variable):
    """$(find other_pkg) through the user's ROS set-up: a note says which variable found it; its files are read
    only inside a --root (the refusal says so); --package comes first."""
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    if variable == "ROS_PACKAGE_PATH":
        pkg = _ros_package(tmp_path / "ws" / "src")
        monkeypatch.setenv(variable, str(tmp_path / "ws" / "src"))
    else:  # an ament prefix: PREFIX/share/NAME, marked in PREFIX/share/ament_index/resource_index/packages
        pkg = _ros_package(tmp_path / "install" / "share")
        marker = tmp_path / "install" / "share" / "ament_index" / "resource_index" / "packages"
        marker.mkdir(parents=True)
        (marker / "other_pkg").write_text("")
        monkeypatch.setenv(variable, str(tmp_path / "install"))
    f = _main_xacro(tmp_path / "robot", "$(find other_pkg)/urdf/tool.xacro")
    run = cli_run("convert", f)
    assert run.returncode == 2 and "--root" in run.stderr, run.stderr
    run = cli_run("convert", f, "--root", pkg, "--format", "json")
    assert run.returncode == 0, run.stderr
    assert f"$(find other_pkg) is {pkg} (found through {variable})" in run.stderr
    assert json.loads(run.stdout)["tool"]["d"] == 0.25
    elsewhere = _ros_package(tmp_path / "mine")
    run = cli_run("convert", f, "--package", f"other_pkg={elsewhere}", "--format", "json")
    assert run.returncode == 0 and "found through" not in run.stderr, run.stderr
    monkeypatch.delenv(variable)
    run = cli_run("convert", f)
    assert run.returncode == 2 and "Package not found: other_pkg" in run.stderr
    assert "pass --package other_pkg=DIR" in run.stderr and "ROS_PACKAGE_PATH" in run.stderr, run.stderr


# --------------------------------------------------------------------------- standard input, loads, load


@pytest.fixture
def stdin(monkeypatch):
    def feed(data: bytes):
        monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(data)))
    return feed


@pytest.mark.parametrize("path,fmt", [(UR5E, None), (DATA / "mjcf" / "ur5e.xml", None), (ARM, None),
                                      (DATA / "vendor" / "ur5e_dh.csv", None), (UR5E, "urdf"),
                                      (ROOT / "robots" / "puma560_nominal_poe.txt", "txt")])
def test_stdin_reads_as_the_file_does(stdin, path, fmt):
    """convert - reads the model from standard input, its kind sniffed from the content (or --input-format):
    the table is the file's, byte for byte (relative includes from the current folder)."""
    if path.suffix == ".xml":
        pytest.importorskip("mujoco")
    expect = cli_run("convert", path, "--format", "json", cwd=path.parent)
    stdin(path.read_bytes())
    got = cli_run("convert", "-", "--format", "json", *(["--input-format", fmt] if fmt else []), cwd=path.parent)
    assert expect.returncode == got.returncode == 0, got.stderr
    strip = lambda t: {k: v for k, v in json.loads(t).items() if k != "robot"}  # noqa: E731  (a POE matrix's robot is its file name)
    assert strip(got.stdout) == strip(expect.stdout)


def test_stdin_through_a_pipe():
    p = subprocess.run([sys.executable, "-m", "poe2dh", "convert", "-", "--format", "json"], input=UR5E.read_bytes(),
                       capture_output=True, timeout=120)
    assert p.returncode == 0 and p.stdout.decode() == cli_run("convert", UR5E, "--format", "json").stdout, p.stderr


def test_loads_and_load_of_text():
    text = UR5E.read_text()
    src, ref = poe2dh.loads(text), poe2dh.load(UR5E)
    assert src.kind == "urdf" and np.array_equal(src.model.twists, ref.model.twists) and src.path == "<string>"
    assert np.array_equal(poe2dh.loads(text, "urdf", tip="wrist_2_link").model.twists, ref.model.twists[:5])
    with pytest.raises(InputError, match=r"<string>: XML, but neither a URDF .* nor an SDFormat"):
        poe2dh.loads("<world/>")
    with pytest.raises(InputError) as e:
        poe2dh.load(text)  # text where a path belongs
    msg = str(e.value)
    assert "poe2dh.loads" in msg and len(msg) < 200 and "no such file" not in msg, msg


# --------------------------------------------------------------------------- mobile bases


def _mobile(tmp_path: Path, kind: str) -> Path:
    f = tmp_path / f"{kind}.urdf"
    f.write_text(f'<robot name="mobile"><link name="world"/><link name="base_footprint"/><link name="base_link"/>'
                 '<link name="l1"/><link name="l2"/>'
                 f'<joint name="base_joint" type="{kind}"><parent link="world"/><child link="base_footprint"/>'
                 '<axis xyz="0 0 1"/></joint>'
                 '<joint name="mount" type="fixed"><parent link="base_footprint"/><child link="base_link"/>'
                 '<origin xyz="0.1 0 0.3"/></joint>'
                 '<joint name="j1" type="revolute"><parent link="base_link"/><child link="l1"/><origin xyz="0 0 0.2"/>'
                 '<axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>'
                 '<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.4 0 0"/>'
                 '<axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint></robot>')
    return f


@pytest.mark.parametrize("kind", ["planar", "floating"])
def test_a_mobile_base_starts_the_default_chain_at_its_child(tmp_path, kind):
    f = _mobile(tmp_path, kind)
    run = cli_run("verify", f, "--samples", "30", "--format", "json")
    rep = json.loads(run.stdout)
    assert run.returncode == 0 and rep["base_link"] == "base_footprint" and rep["tip_link"] == "l2", run.stderr
    assert f"joint 'base_joint' is {kind} (a mobile base): the chain starts at its child 'base_footprint'" in run.stderr
    assert "--base" in run.stderr
    run = cli_run("convert", f, "--base", "world")
    assert run.returncode == 2 and f"is {kind}" in run.stderr and "pass --base base_footprint" in run.stderr


# --------------------------------------------------------------------------- the <axis> rule


def _one_joint(axis: str) -> str:
    return ('<robot name="a"><link name="b"/><link name="l"/><link name="t"/><joint name="j" type="revolute">'
            f'<parent link="b"/><child link="l"/><origin xyz="0 0 0.5"/>{axis}'
            '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint><joint name="f" type="fixed">'
            '<parent link="l"/><child link="t"/><origin xyz="0.6 0 0"/></joint></robot>')


def _pinocchio_tip(text: str, q: float) -> np.ndarray:
    with quiet_stderr():
        m = pin.buildModelFromXML(text)
    d = m.createData()
    pin.framesForwardKinematics(m, d, np.array([q]))
    return d.oMf[m.getFrameId("t")].homogeneous


def test_axis_without_xyz_is_urdfdoms_zero_axis_refused(tmp_path):
    """<axis/>: urdfdom (Pinocchio) reads a zero axis, so its joint turns about no line: the tip at q = 0.7 is not
    where any rotation about x (yourdfpy's reading, and once ours) puts it.  Refused, with what to write."""
    f = tmp_path / "a.urdf"
    f.write_text(_one_joint("<axis/>"))
    T = _pinocchio_tip(f.read_text(), 0.7)
    assert not np.allclose(T[:3, 3], [0.6, 0.0, 0.5], atol=1e-3)  # x-axis rotation leaves the tip where it is
    import yourdfpy

    yj = yourdfpy.URDF.load(str(f), build_scene_graph=False, load_meshes=False).joint_map["j"]
    assert np.array_equal(yj.axis, [1.0, 0.0, 0.0])  # yourdfpy's reading differs: the two parsers disagree
    run = cli_run("convert", f)
    assert run.returncode == 2 and "<axis> has no xyz attribute" in run.stderr and "zero" in run.stderr, run.stderr
    # No <axis> at all is the x axis to urdfdom too: our table is Pinocchio's robot.
    f.write_text(_one_joint(""))
    src = poe2dh.load(f)
    for q in (0.0, 0.7, -0.9):
        assert np.abs(poe2dh.core.poe.fk(src.model, np.array([q])) - _pinocchio_tip(f.read_text(), q)).max() < 1e-15
    assert cli_run("verify", f, "--samples", "20").returncode == 0
    assert math.isclose(src.model.twists[0, 0], 1.0)
