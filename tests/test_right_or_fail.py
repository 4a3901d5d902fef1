"""Exit 0 means the result is right: every everyday workflow gives the right file, or stops saying how to go on.

Through the command line (``conftest.cli_run``), each case with its message checked:

* ``-o`` picks the format from its extension; a ``--format`` it contradicts, an extension naming what the
  command does not write, a batch's ``-o`` that is no folder and ``-o ''`` are one error line each;
* refusals say how to go on: a scaled or helical model for an export without scales (``--unit-scale``,
  ``calibrate --fix-scale``, ``--as-revolute``); poe2dh's own export-only files given as input;
  ``poe2dh`` alone prints its usage;
* a missing optional package is one line naming the extra that installs it (exit 2, never 70);
* a batch's JSON on stdout is JSON Lines;
* compare holds a D-H table to the documented bound wherever verify does, and names the hayati table;
* a helical robot under ``--length-unit`` has its pitch rescaled.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import ROBOTS, cli_run

DATA = Path(__file__).resolve().parent / "data"


def error_lines(err: str) -> list[str]:
    return [ln for ln in err.splitlines() if not ln.startswith("poe2dh: warning: ") and not ln.startswith("poe2dh: note: ")]


def refused(r, *words) -> str:
    """The one error line of a refusal (exit 2) holding every word; fails the test otherwise."""
    lines = error_lines(r.stderr)
    assert r.returncode == 2 and len(lines) == 1 and lines[0].startswith("poe2dh: error: "), r.stderr
    assert "Traceback" not in r.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


# -- output formats ---------------------------------------------------------------------------------------

#: Every extension convert infers, and the --format it means (documented in docs/commands.md).
CONVERT_EXTENSIONS = {".json": "json", ".csv": "csv", ".yaml": "yaml", ".yml": "yaml", ".urdf": "urdf",
                      ".xml": "mjcf", ".md": "markdown", ".tex": "latex", ".m": "matlab", ".py": "rtb",
                      ".txt": "text"}


def test_o_extension_picks_the_format_of_every_table_and_model(tmp_path):
    src = ROBOTS / "ur5e.urdf"
    for ext, fmt in CONVERT_EXTENSIONS.items():
        out = tmp_path / f"ur5e{ext}"
        r = cli_run("convert", src, "-o", out)
        assert r.returncode == 0 and r.stdout == "", r.stderr
        # what the file holds is exactly what --format writes
        assert out.read_text() == cli_run("convert", src, "--format", fmt).stdout, ext
    # the case: the JSON written by -o ur5e.json is read by the next command
    r = cli_run("convert", tmp_path / "ur5e.json", "--format", "json")
    assert r.returncode == 0 and json.loads(r.stdout)["schema"] == "poe2dh/general-dh/v1", r.stderr
    # dh2poe: .json the POE document, .txt the 6 x (n+1) matrix; verify and identifiability: .json reports
    table = tmp_path / "ur5e.json"
    for ext, fmt in ((".json", "json"), (".txt", "txt")):
        assert cli_run("dh2poe", table, "-o", tmp_path / f"poe{ext}").returncode == 0
        assert (tmp_path / f"poe{ext}").read_text() == cli_run("dh2poe", table, "--format", fmt).stdout
    r = cli_run("verify", src, "--samples", "5", "-o", tmp_path / "v.json")
    assert r.returncode == 0 and json.loads((tmp_path / "v.json").read_text())["ok"] is True
    # an unknown extension keeps --format's default (text), or --format
    assert cli_run("convert", src, "-o", tmp_path / "t.out").returncode == 0
    assert (tmp_path / "t.out").read_text().startswith("# ur5e: base_link -> tool0")
    # simulate --truth: the table in the format its name says (CSV here: read back as a D-H CSV table)
    r = cli_run("simulate", src, "--perturb", "1e-3", "--noise", "0", "--samples", "3", "-o", tmp_path / "m.csv",
                "--truth", tmp_path / "truth.csv")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "truth.csv").read_text().startswith("# schema: poe2dh/general-dh/v1")
    assert cli_run("convert", tmp_path / "truth.csv", "--format", "json").returncode == 0


def test_o_and_format_that_disagree_or_name_another_kind_are_one_line(tmp_path):
    src = ROBOTS / "ur5e.urdf"
    refused(cli_run("convert", src, "-o", tmp_path / "x.json", "--format", "csv"),
            "-o", "x.json", "names a json file", "--format is csv", "name the file .csv")
    refused(cli_run("verify", src, "-o", tmp_path / "r.txt", "--format", "json"), "names a text file")
    line = refused(cli_run("dh2poe", DATA / "scale_ulp.csv", "-o", tmp_path / "p.urdf"), "does not write a URDF")
    assert "json (.json)" in line and "txt (.txt)" in line and "poe2dh convert TABLE --format urdf" in line
    refused(cli_run("verify", src, "-o", tmp_path / "r.csv"), "verify does not write CSV")
    refused(cli_run("simulate", src, "--perturb", "1e-3", "--noise", "0", "-o", tmp_path / "m.csv", "--truth",
                    tmp_path / "t.urdf"), "--truth", "not a URDF", "convert TABLE --format urdf")
    refused(cli_run("calibrate", src, "--measurements", tmp_path / "none.csv", "-o", tmp_path / "a.json",
                    "--poe-output", tmp_path / "p.urdf"), "--poe-output", "not a URDF")
    refused(cli_run("convert", src, "-o", ""), "-o ''", "empty")
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # every refusal came before any file


def test_a_batch_writes_into_a_folder_only(tmp_path):
    two = (ROBOTS / "ur5e.urdf", ROBOTS / "scara.urdf")
    line = refused(cli_run("convert", *two, "-o", tmp_path / "out.json"), "several inputs", "folder")
    assert f"-o {tmp_path / 'out.json'}/" in line  # says how: end the new folder's name with /
    assert not (tmp_path / "out.json").exists()
    refused(cli_run("convert", ROBOTS, "-o", tmp_path / "tables"), "end a new one's name with /")
    r = cli_run("convert", *two, "--format", "json", "-o", f"{tmp_path / 'tables'}/")
    assert r.returncode == 0 and sorted(p.name for p in (tmp_path / "tables").iterdir()) == ["scara.json", "ur5e.json"]
    (tmp_path / "existing").mkdir()
    assert cli_run("verify", *two, "--samples", "5", "-o", tmp_path / "existing").returncode == 0
    assert sorted(p.name for p in (tmp_path / "existing").iterdir()) == ["scara.txt", "ur5e.txt"]
    (tmp_path / "file.txt").write_text("x\n")
    refused(cli_run("convert", *two, "-o", tmp_path / "file.txt"), "this is a file")
    # and one input writes one file: a folder name is refused, not taken as a file's name
    refused(cli_run("convert", two[0], "-o", f"{tmp_path / 'one'}/"), "names a folder", "name the file")
    refused(cli_run("simulate", two[0], "--perturb", "0", "--noise", "0", "-o", f"{tmp_path / 'one'}/"),
            "names a folder")
    assert not (tmp_path / "one").exists()


# -- refusals that say how to go on -------------------------------------------------------------------------

def test_a_scaled_or_helical_model_for_an_export_without_either_says_how_to_go_on(tmp_path):
    actual = ROBOTS / "puma560_actual_poe.txt"  # joints 1-6 scaled (|w| != 1), joints 3-6 helical
    for fmt in ("urdf", "rtb", "matlab", "mjcf"):
        line = refused(cli_run("convert", actual, "--format", fmt))
        assert ("has scale" in line and "--unit-scale" in line and "calibrate with --fix-scale" in line) or \
               ("is helical" in line and "--as-revolute" in line), line
    line = refused(cli_run("convert", actual, "--as-revolute", "--format", "urdf"), "has scale", "--unit-scale",
                   "calibrate with --fix-scale", "JSON, CSV or YAML")
    # the way it names works: the nearest unit-scale revolute model exports, its FK change reported
    r = cli_run("convert", actual, "--as-revolute", "--unit-scale", "--format", "urdf", "-o", tmp_path / "a.urdf")
    assert r.returncode == 0 and "changes FK by" in r.stderr, r.stderr


EXPORTS = {"text": "text export", "markdown": "markdown export", "latex": "LaTeX export",
           "matlab": "MATLAB export", "rtb": "rtb export"}


def test_export_only_files_given_as_input_are_refused_as_what_they_are(tmp_path):
    for fmt, what in EXPORTS.items():
        for name in (f"e_{fmt}.txt", f"e_{fmt}.csv"):  # by what the file holds, not by its name
            path = tmp_path / name
            path.write_text(cli_run("convert", ROBOTS / "panda.urdf", "--format", fmt).stdout)
            for argv in (("convert", path), ("compare", path, ROBOTS / "panda.urdf"), ("verify", path)):
                line = refused(cli_run(*argv), str(path), f"that is poe2dh's {what}", "does not read back",
                               "poe2dh convert MODEL -o table.json")
                assert "not a number" not in line
    shown = tmp_path / "shown.txt"
    shown.write_text(cli_run("show", ROBOTS / "ur5e.urdf").stdout)
    refused(cli_run("convert", shown), "the output of 'poe2dh show'")
    # a real POE matrix is still read as one
    assert cli_run("convert", ROBOTS / "puma560_nominal_poe.txt").returncode == 0


def test_poe2dh_alone_prints_its_usage():
    for r in (cli_run(), subprocess.run([sys.executable, "-m", "poe2dh.cli"], capture_output=True, text=True,
                                        timeout=60)):
        assert r.returncode == 2 and r.stdout == ""
        assert r.stderr.startswith("usage: poe2dh") and "Traceback" not in r.stderr
        for cmd in ("convert", "verify", "compare", "calibrate", "simulate"):
            assert cmd in r.stderr


# -- optional packages ------------------------------------------------------------------------------------

def block(monkeypatch, name: str) -> None:
    """Make `import name` (and its submodules) fail in this process, as if it were not installed."""
    for mod in [m for m in sys.modules if m == name or m.startswith(name + ".")]:
        monkeypatch.setitem(sys.modules, mod, None)
    monkeypatch.setitem(sys.modules, name, None)


def test_each_missing_optional_package_is_one_line_naming_its_extra(tmp_path, monkeypatch):
    table = tmp_path / "t.yaml"
    assert cli_run("convert", ROBOTS / "ur5e.urdf", "-o", table).returncode == 0
    xacro = DATA / "xacro_pkg" / "demo_description" / "urdf" / "arm.urdf.xacro"
    cases = [("matplotlib", ("plot", ROBOTS / "ur5e.urdf", "-o", tmp_path / "a.png"), "plot"),
             ("yaml", ("convert", table), "yaml"),
             ("xacrodoc", ("convert", xacro, "--package", f"demo_description={xacro.parents[1]}"), "xacro"),
             ("mujoco", ("verify", DATA / "mjcf" / "ur5e.xml", "--samples", "5"), "mjcf"),
             ("pydrake", ("verify", DATA / "sdf" / "ur5e.sdf", "--samples", "5"), "sdf")]
    from poe2dh.errors import OPTIONAL

    # every optional package is tried here, but pandas (an API feature: test_api) and mpl_toolkits (with
    # matplotlib, in the real process below)
    assert {c[0] for c in cases} | {"pandas", "mpl_toolkits"} == set(OPTIONAL)
    for module, argv, extra in cases:
        assert OPTIONAL[module][1] == extra
        with monkeypatch.context() as m:
            block(m, module)
            refused(cli_run(*argv), f"pip install 'poe2dh[{extra}]'")
    assert not (tmp_path / "a.png").exists()
    # the same in a batch: that input's one line, the others go on
    with monkeypatch.context() as m:
        block(m, "yaml")
        r = cli_run("convert", table, ROBOTS / "scara.urdf", "-o", f"{tmp_path / 'out'}/")
    assert r.returncode == 2 and error_lines(r.stderr) == [
        f"poe2dh: error: {table}: reading YAML needs PyYAML, which is not installed: pip install 'poe2dh[yaml]'"], \
        r.stderr
    assert (tmp_path / "out" / "scara.txt").exists()


def test_an_import_error_of_our_own_is_a_bug_not_a_missing_extra(monkeypatch):
    from poe2dh.cli import commands

    def broken(args):
        import poe2dh.no_such_module  # noqa: F401

    monkeypatch.setitem(commands.COMMANDS, "show", broken)
    monkeypatch.delenv("POE2DH_DEBUG", raising=False)
    r = cli_run("show", ROBOTS / "ur5e.urdf")
    assert r.returncode == 70 and "internal error: ModuleNotFoundError" in r.stderr and "pip install" not in r.stderr


def test_missing_packages_in_a_real_process(tmp_path):
    """A meta-path finder refusing the optional packages, then the command line: the import machinery for real."""
    table = tmp_path / "t.yaml"
    assert cli_run("convert", ROBOTS / "ur5e.urdf", "-o", table).returncode == 0
    code = (
        "import sys\n"
        "class Block:\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name.split('.')[0] in ('matplotlib', 'mpl_toolkits', 'yaml'):\n"
        "            raise ModuleNotFoundError(f'No module named {name!r}', name=name)\n"
        "sys.meta_path.insert(0, Block())\n"
        "from poe2dh.cli import main\n"
        f"print(main(['plot', {str(ROBOTS / 'ur5e.urdf')!r}, '-o', {str(tmp_path / 'x.png')!r}]))\n"
        f"print(main(['convert', {str(table)!r}]))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.stdout.split() == ["2", "2"], r.stdout + r.stderr
    lines = error_lines(r.stderr)
    assert len(lines) == 2 and "poe2dh plot needs matplotlib" in lines[0] and "pip install 'poe2dh[plot]'" in lines[0]
    assert "reading YAML needs PyYAML" in lines[1] and "pip install 'poe2dh[yaml]'" in lines[1], r.stderr


# -- batch JSON -------------------------------------------------------------------------------------------

def test_a_batch_json_on_stdout_is_json_lines(tmp_path):
    a, b, missing = ROBOTS / "ur5e.urdf", ROBOTS / "scara.urdf", tmp_path / "missing.urdf"
    r = cli_run("verify", a, b, missing, "--samples", "5", "--format", "json")
    assert r.returncode == 2 and "==>" not in r.stdout
    records = [json.loads(line) for line in r.stdout.splitlines()]  # every line one JSON object
    assert [x["input"] for x in records] == [str(a), str(b), str(missing)]
    assert [x["status"] for x in records] == [0, 0, 2]
    assert records[0]["result"]["ok"] is True and records[0]["result"]["input"] == str(a)
    assert records[2]["result"] is None and "no such file" in records[2]["error"]
    assert "3 inputs: 2 ok, 1 failed" in r.stderr  # the summary on stderr
    r = cli_run("convert", a, b, "--format", "json")
    tables = [json.loads(line)["result"] for line in r.stdout.splitlines()]
    assert r.returncode == 0 and [t["robot"] for t in tables] == ["ur5e", "scara"]
    assert all(t["schema"] == "poe2dh/general-dh/v1" for t in tables)
    # text stays as it was: a header per input
    assert cli_run("convert", a, b).stdout.startswith(f"==> {a} <==\n")


# -- compare and the D-H bound ------------------------------------------------------------------------------

def _verify_bound(path, *opts) -> float:
    """verify's documented bound (relative to the reach), as its report prints it."""
    r = cli_run("verify", path, "--samples", "50", *opts)
    assert r.returncode == 0 and "OK within the documented bound" in r.stdout, r.stdout
    return float(re.search(r"documented conversion error bound: (\S+) x reach", r.stdout).group(1))


@pytest.mark.parametrize("name", ["near_parallel_tool.urdf", "near_parallel_hobby.urdf"])
def test_compare_holds_a_dh_table_to_the_bound_verify_holds_it_to(name, tmp_path):
    src = DATA / name
    bound = _verify_bound(src)
    for ext in (".json", ".csv", ".yaml", ".urdf", ".xml"):  # poe2dh's own exports of the standard table
        out = tmp_path / f"t{ext}"
        assert cli_run("convert", src, "-o", out).returncode == 0
        for a, b in ((src, out), (out, src)):
            r = cli_run("compare", a, b, "--samples", "200")
            assert r.returncode == 0 and r.stdout.startswith("SAME robot"), r.stdout
            side = "B" if b == out else "A"
            assert f"{side} held to its documented D-H bound {bound:.3g} x reach" in r.stdout, r.stdout
            assert f"{side} ({out}) is a standard D-H table of a robot with near-parallel axes" in r.stdout
            assert "as verify holds it" in r.stdout and "near-parallel joint" in r.stdout
            assert "poe2dh convert MODEL --convention hayati" in r.stdout
        doc = json.loads(cli_run("compare", src, out, "--samples", "50", "--format", "json").stdout)
        assert doc["same"] and doc["dh_table"] == "B" and doc["exact_alternative"] == "--convention hayati"
        assert f"{doc['dh_bound']:.3g}" == f"{bound:.3g}"
    # the hayati table is exact: compared at the tolerance itself, nothing to hold
    out = tmp_path / "h.json"
    assert cli_run("convert", src, "--convention", "hayati", "-o", out).returncode == 0
    r = cli_run("compare", src, out, "--samples", "200")
    assert r.returncode == 0 and r.stdout.startswith("SAME robot:") and "bound" not in r.stdout, r.stdout
    # the bound does not hide a real difference: a table 1e-6 x reach off is DIFFERENT
    doc = json.loads((tmp_path / "t.json").read_text())
    doc["joints"][0]["d"] += 1e-6 * 0.4
    (tmp_path / "off.json").write_text(json.dumps(doc))
    r = cli_run("compare", src, tmp_path / "off.json", "--samples", "200")
    assert r.returncode == 1 and r.stdout.startswith("DIFFERENT") and "--convention hayati" in r.stdout


def test_compare_holds_a_humanoid_arm_table_to_its_bound(erd, tmp_path):
    """A stock robot of example-robot-data: Romeo's left arm, its wrist pitch 3.2e-9 rad from the tool z-axis."""
    src = erd / "romeo_description" / "urdf" / "romeo_small.urdf"
    bound = _verify_bound(src, "--tip", "l_gripper")
    for ext in (".json", ".urdf"):
        out = tmp_path / f"romeo{ext}"
        assert cli_run("convert", src, "--tip", "l_gripper", "-o", out).returncode == 0
        r = cli_run("compare", src, out, "--tip", "l_gripper", "--samples", "100")
        assert r.returncode == 0 and f"B held to its documented D-H bound {bound:.3g} x reach" in r.stdout, r.stdout


# -- units ------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("convention", ["standard", "modified", "hayati"])
def test_a_helical_robot_under_length_unit_has_its_pitch_rescaled(convention, tmp_path):
    """screw_chain's joint 2 is a screw of 0.01 m per revolution: 10 / (2 pi) mm/rad in mm."""
    from poe2dh.core.poe import fk, length_scale
    from poe2dh.io import load

    src = load(str(ROBOTS / "screw_chain.urdf")).model  # RHRP, in m
    Q = np.random.default_rng(7).uniform(-np.pi, np.pi, (200, 4))
    Q[:, 3] *= 0.1  # the slide, in m
    T = fk(src, Q)
    for ext in (".json", ".csv", ".yaml"):
        out = tmp_path / f"mm{ext}"
        r = cli_run("convert", ROBOTS / "screw_chain.urdf", "--length-unit", "mm", "--convention", convention,
                    "-o", out)
        assert r.returncode == 0 and "lengths converted from m to mm (x 1000)" in r.stderr, r.stderr
        doc = json.loads(cli_run("convert", out, "--format", "json").stdout)
        assert doc["length_unit"] == "mm"
        pitches = [j["pitch"] for j in doc["joints"]]
        assert pitches[1] == pytest.approx(10 / (2 * np.pi), rel=1e-15) and pitches[0] == pitches[2] == 0.0
        # the same robot in mm: the table's FK, the slide's q in mm, is the URDF's FK times 1000 (the screw's
        # advance along its axis included: an unscaled pitch would leave it 1000 times short)
        Qmm = Q.copy()
        Qmm[:, 3] *= 1000
        T_mm = fk(load(str(out)).model, Qmm)
        err = np.abs(T_mm[:, :3, 3] - 1000 * T[:, :3, 3]).max() / (1000 * length_scale(src))
        assert err < 1e-13 and np.abs(T_mm[:, :3, :3] - T[:, :3, :3]).max() < 1e-13, (ext, err)
