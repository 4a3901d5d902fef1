"""SDFormat through every door: every command, batches, standard input, loads, world files and --model, meshes
that are not there, Drake's own example robots, the sdf export's edge cases, and SDF input without Drake.

Oracles: Drake's FK (verify's drake oracle, and Drake's own parse of a written file by path), the URDF twins,
and the files' own numbers.
"""

from __future__ import annotations

import importlib.util
import io
import json
import subprocess
import sys
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import poe2dh
from conftest import cli_run
from poe2dh.core import dh as dh_mod
from poe2dh.core.poe import length_scale
from poe2dh.errors import InputError, MissingDependency
from poe2dh.io import convert, export, load

ROOT = Path(__file__).resolve().parents[1]
SDF = ROOT / "tests" / "data" / "sdf"
ROBOTS = ROOT / "robots"
MISSING = ("poe2dh: error: {}: SDFormat input needs drake, which is not installed: pip install 'poe2dh[sdf]'")


def _block_drake(monkeypatch):
    """import pydrake (and its modules, imported already or not) raises ImportError, as without the extra."""
    for name in [m for m in sys.modules if m == "pydrake" or m.startswith("pydrake.")] + ["pydrake"]:
        monkeypatch.setitem(sys.modules, name, None)


def test_without_drake_sdf_input_is_one_line_naming_the_extra(monkeypatch, tmp_path):
    _block_drake(monkeypatch)
    for cmd in ("convert", "verify", "show"):
        run = cli_run(cmd, SDF / "ur5e.sdf")
        assert run.returncode == 2 and run.stdout == "", run.stderr
        assert run.stderr.splitlines() == [MISSING.format(SDF / "ur5e.sdf")], run.stderr
    with pytest.raises(MissingDependency, match=r"<string>: SDFormat input needs drake.*poe2dh\[sdf\]"):
        poe2dh.loads((SDF / "ur5e.sdf").read_text())
    # writing SDFormat needs no Drake
    out = tmp_path / "u.sdf"
    assert cli_run("convert", ROBOTS / "ur5e.urdf", "-o", out).returncode == 0 and out.read_text().count("<joint") > 6


def test_without_drake_in_a_fresh_process(tmp_path):
    """The same in a subprocess whose pydrake cannot be imported (a finder that refuses it, as a venv without it)."""
    code = ("import sys, importlib.abc\n"
            "class NoDrake(importlib.abc.MetaPathFinder):\n"
            "    def find_spec(self, name, path=None, target=None):\n"
            "        if name == 'pydrake' or name.startswith('pydrake.'):\n"
            "            raise ModuleNotFoundError(f'No module named {name!r}', name=name)\n"
            "sys.meta_path.insert(0, NoDrake())\n"
            "from poe2dh import cli\n"
            "sys.exit(cli.main(sys.argv[1:]))\n")
    p = subprocess.run([sys.executable, "-c", code, "verify", str(SDF / "panda.sdf")], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 2 and p.stdout == "" and p.stderr.splitlines() == [MISSING.format(SDF / "panda.sdf")], \
        p.stderr


#: Every test below the missing-extra ones reads SDF with Drake (a test dependency: pip install -e '.[test]').
drake = pytest.mark.skipif(importlib.util.find_spec("pydrake") is None, reason="drake is a test dependency")


def _drake_by_path(path, base: str, tip: str, Q):
    from test_sdf import _drake_by_path as by_path

    return by_path(path, base, tip, Q)


@drake
def test_every_model_command_reads_sdf(tmp_path):
    scara = SDF / "scara.sdf"
    run = cli_run("show", scara)
    assert run.returncode == 0 and "SDFormat joint frames" in run.stdout, run.stderr
    run = cli_run("identifiability", scara, "--samples", "30", "--format", "json")
    assert run.returncode == 0 and json.loads(run.stdout), run.stderr
    meas, table = tmp_path / "m.csv", tmp_path / "t.json"
    run = cli_run("simulate", scara, "--samples", "40", "--perturb", "1e-3", "--noise", "1e-5", "-o", meas)
    assert run.returncode == 0, run.stderr
    run = cli_run("calibrate", scara, "--measurements", meas, "-o", table)
    assert run.returncode == 0 and table.exists(), run.stderr
    run = cli_run("calibrate", scara, "--measurements", meas, "-o", tmp_path / "u.json", "--urdf-output",
                  tmp_path / "u.urdf", "--fix-scale")
    assert run.returncode == 2 and "needs a URDF" in run.stderr
    pytest.importorskip("matplotlib")
    run = cli_run("plot", scara, "-o", tmp_path / "p.png")
    assert run.returncode == 0 and (tmp_path / "p.png").stat().st_size > 1000, run.stderr
    run = cli_run("convert", scara, "--types", "RRPR")
    assert run.returncode == 2 and "--types" in run.stderr


@drake
def test_a_batch_of_sdf_files_with_glob(tmp_path):
    folder = tmp_path / "robots"
    folder.mkdir()
    for name in ("ur5e", "panda"):
        (folder / f"{name}.sdf").write_bytes((SDF / f"{name}.sdf").read_bytes())
    (folder / "skip.urdf").write_bytes((ROBOTS / "scara.urdf").read_bytes())
    out = tmp_path / "out"
    run = cli_run("convert", folder, "--glob", "*.sdf", "--format", "json", "-o", f"{out}/", "-q")
    assert run.returncode == 0, run.stderr
    assert sorted(p.name for p in out.iterdir()) == ["panda.json", "ur5e.json"]
    assert (out / "ur5e.json").read_text() == cli_run("convert", SDF / "ur5e.sdf", "--format", "json").stdout


@drake
def test_standard_input_loads_and_input_format(monkeypatch, tmp_path):
    text = (SDF / "ur5e.sdf").read_text()
    expect = cli_run("convert", SDF / "ur5e.sdf", "--format", "json").stdout
    for extra in ([], ["--input-format", "sdf"]):
        monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(text.encode())))
        run = cli_run("convert", "-", "--format", "json", *extra)
        assert run.returncode == 0 and run.stdout == expect, run.stderr
    src = poe2dh.loads(text, format="sdf")
    assert src.kind == "sdf" and np.array_equal(src.model.twists, load(str(SDF / "ur5e.sdf")).model.twists)
    assert poe2dh.loads(text).kind == "sdf"  # sniffed by its root element
    odd = tmp_path / "ur5e.xml"  # an SDF named .xml: read with --input-format, else told what it is
    odd.write_text(text)
    assert cli_run("convert", odd, "--input-format", "sdf").returncode == 0
    run = cli_run("convert", odd)
    assert run.returncode == 2 and "SDFormat as .sdf" in run.stderr, run.stderr


@drake
def test_a_world_and_its_models(capsys):
    """A world: one model read by default, several named by --model (its pose in the world is not the chain's)."""
    world = SDF / "world.sdf"
    run = cli_run("convert", world)
    assert run.returncode == 2 and "several models (ur5e, table); pass --model NAME" in run.stderr, run.stderr
    run = cli_run("compare", world, SDF / "ur5e.sdf", "--model", "ur5e")
    assert run.returncode == 0 and run.stdout.startswith("SAME robot"), run.stdout + run.stderr
    run = cli_run("verify", world, "--model", "ur5e", "--samples", "30")
    assert run.returncode == 0 and "oracle: drake" in run.stdout, run.stderr
    run = cli_run("convert", world, "--model", "nope")
    assert run.returncode == 2 and "--model 'nope' is not a model of this file (its models: ur5e, table)" in run.stderr
    run = cli_run("convert", ROBOTS / "ur5e.urdf", "--model", "ur5e")
    assert run.returncode == 2 and "--model applies to SDFormat input only" in run.stderr
    with pytest.raises(InputError, match="model must be a string"):
        load(str(world), model=3)


@drake
def test_base_and_tip_name_links_or_frames():
    run = cli_run("verify", SDF / "ur5e.sdf", "--tip", "flange", "--samples", "30", "--format", "json")
    rep = json.loads(run.stdout)
    assert run.returncode == 0 and rep["tip_link"] == "flange" and rep["ok"], run.stderr
    # tool0 hangs from the flange frame with an identity joint: the same chain
    a, b = (load(str(SDF / "ur5e.sdf"), tip=t).model.M for t in ("flange", "tool0"))
    assert np.abs(a - b).max() < 1e-15
    run = cli_run("convert", SDF / "scara.sdf", "--base", "link2", "--tip", "quill::link4", "--format", "json")
    assert run.returncode == 0 and [j["name"] for j in json.loads(run.stdout)["joints"]] == ["joint3", "joint4"]
    run = cli_run("convert", SDF / "scara.sdf", "--tip", "nope")
    assert run.returncode == 2 and "--tip 'nope' is not a link or frame of model 'scara'" in run.stderr
    run = cli_run("convert", SDF / "scara.sdf", "--base", "quill::link4", "--tip", "link1")
    assert run.returncode == 2 and "is not below base" in run.stderr


@drake
def test_a_mimic_joint_ends_the_default_chain_and_is_refused_on_one(tmp_path):
    """As for URDF: every joint of a table has its own variable, so a joint that mimics another (SDFormat's <mimic>)
    ends the default chain, and a chain named through it is refused."""
    p = tmp_path / "m.sdf"
    p.write_text('<sdf version="1.11"><model name="m"><link name="a"/><link name="b"><pose relative_to="j"/></link>'
                 '<link name="c"><pose relative_to="k"/></link><joint name="j" type="revolute"><pose relative_to="a"/>'
                 "<parent>a</parent><child>b</child><axis><xyz>0 0 1</xyz></axis></joint><joint name=\"k\" "
                 'type="revolute"><pose relative_to="b">1 0 0 0 0 0</pose><parent>b</parent><child>c</child><axis>'
                 '<xyz>0 0 1</xyz><mimic joint="j"><multiplier>2</multiplier><offset>0</offset></mimic></axis>'
                 "</joint></model></sdf>")
    run = cli_run("convert", p, "--format", "json")
    assert run.returncode == 0 and [j["name"] for j in json.loads(run.stdout)["joints"]] == ["j"], run.stderr
    run = cli_run("convert", p, "--tip", "c")
    assert run.returncode == 2 and "joint 'k' on the chain a -> c mimics another" in run.stderr
    assert "pass --tip b" in run.stderr


@drake
def test_missing_meshes_and_drakes_notes(tmp_path):
    """Geometry is never read (no SceneGraph): a mesh that is not there changes nothing; Drake's warnings are notes."""
    text = (SDF / "ur5e.sdf").read_text().replace(
        '<link name="base_link"/>',
        '<link name="base_link"><visual name="v"><geometry><mesh><uri>package://nowhere/base.dae</uri></mesh>'
        '</geometry></visual><collision name="c"><geometry><mesh><uri>meshes/missing.stl</uri></mesh></geometry>'
        '</collision><sensor name="cam" type="camera"/></link>').replace(
        "</model>", '<plugin filename="libgz-sim-joint-state-publisher-system.so" name="x"><joint_name>2nd_joint'
        "</joint_name><rate>10Hz</rate><gain>0.5 1e-3</gain></plugin></model>")  # words that start as numbers
    p = tmp_path / "meshes.sdf"
    p.write_text(text)
    run = cli_run("verify", p, "--samples", "30")
    assert run.returncode == 0 and "tolerance 1e-09 x reach (and rad): OK" in run.stdout, run.stderr
    notes = run.stderr.splitlines()
    assert notes and all(n.startswith(f"poe2dh: warning: {p}: Drake: ") for n in notes), notes
    assert any("plugin" in n for n in notes)
    assert cli_run("convert", p, "--format", "json").stdout == cli_run("convert", SDF / "ur5e.sdf", "--format",
                                                                       "json").stdout


def _drake_examples() -> Path:
    import pydrake

    return Path(pydrake.__file__).parent / "share" / "drake" / "examples"


@drake
def test_drakes_own_example_robots_verify(capsys):
    """Third-party SDFs: Drake's acrobot, cart-pole (a chain from the world) and a desk with a drawer; each verified
    against Drake's FK, and read the same through its sdf export."""
    ex = _drake_examples()
    for path, chain in ((ex / "acrobot" / "Acrobot.sdf", ("base_link", "lower_link")),
                        (ex / "multibody" / "cart_pole" / "cart_pole.sdf", ("world", "Pole")),
                        (ex / "planar_gripper" / "planar_gripper.sdf", ("finger1_base", "finger1_tip_link"))):
        if not path.exists():
            pytest.skip(f"this Drake has no {path.name}")
        extra = ["--base", chain[0]] if "gripper" in path.name else []
        run = cli_run("verify", path, *extra, "--samples", "100", "--tolerance", "1e-12", "--format", "json")
        rep = json.loads(run.stdout)
        assert run.returncode == 0 and (rep["base_link"], rep["tip_link"]) == chain, (path.name, run.stderr)
    run = cli_run("convert", ex / "planar_gripper" / "planar_gripper.sdf")
    assert run.returncode == 2 and "several root links (finger1_base, finger2_base, finger3_base); pass --base" \
        in run.stderr, run.stderr


@drake
def test_a_robot_with_a_loop_says_how_to_go_on(erd):
    cassie = erd / "cassie_description" / "robots" / "cassie_v2.sdf"
    run = cli_run("convert", cassie)
    assert run.returncode == 2 and run.stderr.count("\n") == 1, run.stderr
    assert "joints form a loop" in run.stderr and "remove the joint that closes the loop" in run.stderr


# --------------------------------------------------------------------------- the sdf export's edge cases


@drake
def test_export_with_a_world_base_and_escaped_names(tmp_path):
    """A base named 'world' is SDFormat's world frame (the frames before the first joint are <frame>s); names with
    XML's specials and non-printables read back as they were, in Drake's parse too."""
    dh = convert(load(str(ROBOTS / "panda.urdf")), warn=False).dh
    names = tuple(f'j{i} <&">\u00e9\u2028\u202ex' if i == 3 else n for i, n in enumerate(dh.names, 1))
    dh = replace(dh, base_link="world", names=names, robot='r&d "panda"')
    text = export(dh, "sdf")
    p = tmp_path / "w.sdf"
    p.write_text(text)
    back = load(str(p))
    assert (back.chain.base_link, back.chain.tip_link) == ("world", dh.tip_link) and back.model.names == names
    assert back.model.robot == dh.robot and np.array_equal(back.dh.joints, dh.joints) and export(back.dh, "sdf") == text
    Q = np.random.default_rng(2).uniform(-2, 2, (20, 7))
    T = _drake_by_path(p, "world", dh.tip_link, Q)
    assert np.abs(T - dh_mod.fk(dh, Q)).max() <= 1e-13 * length_scale(back.model)


@drake
def test_export_refusals_say_what_to_do():
    dh = convert(load(str(ROBOTS / "ur5e.urdf")), warn=False).dh
    for bad, what in ((replace(dh, tip_link="__tool"), "start with '__'"), (replace(dh, tip_link=" t"), "space"),
                      (replace(dh, names=("tool0",) + dh.names[1:]), "one namespace"),
                      (replace(dh, names=("a\tb",) + dh.names[1:]), "as one space")):
        with pytest.raises(InputError, match=what) as e:
            export(bad, "sdf")
        assert "export to urdf or mjcf" in str(e.value)
    with pytest.raises(InputError, match="always in radians"):
        export(dh, "sdf", angle_unit="deg")
    with pytest.raises(InputError, match="standard or modified"):
        export(dh, "sdf", "hayati")


@drake
def test_a_rounded_export_carries_no_table_and_reads_back_to_rounding(tmp_path):
    out = tmp_path / "r.sdf"
    assert cli_run("convert", ROBOTS / "stanford_arm.urdf", "--precision", "8", "-o", out).returncode == 0
    assert "poe2dh_dh_table" not in out.read_text()
    back = load(str(out))
    assert back.dh is None
    run = cli_run("compare", out, ROBOTS / "stanford_arm.urdf", "--tolerance", "1e-6")
    assert run.returncode == 0, run.stdout
    # an edited file is converted from its links, with a note, not from the table it carries
    full = tmp_path / "f.sdf"
    assert cli_run("convert", ROBOTS / "stanford_arm.urdf", "-o", full).returncode == 0
    edited = tmp_path / "e.sdf"
    text = full.read_text()
    edited.write_text(text.replace('<pose relative_to="dh_frame_0">0.0 0.0 0.412', '<pose relative_to="dh_frame_0">'
                                   '0.0 0.0 0.25', 1))
    assert edited.read_text() != text
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        src = load(str(edited))
    assert src.dh is None and any("differs from the bodies" in str(w.message) for w in caught)
