"""Hostile input, round two: xacro that runs code or reads files, names that inject code, outputs that clobber.

* tests/data/bad2/ (see its README.md): xacro files that try to run Python, read the environment or
  files outside the model's folders, or exhaust memory; each through ``poe2dh convert FILE -o OUT`` in
  its own subprocess, with test_hostile's assertions (exit 2, one line naming the file, no traceback,
  no output or temporary file, no canary), and the file the code-execution attacks would create never
  appears.  With --trust-xacro the same attack does run (it is real, and the flag means it).
* Real xacro still expands: a ROS-style description package (tests/data/xacro_pkg) expands to the
  same URDF under the safe evaluator as under xacro's own.
* Hostile names through every writer, each result read back by its target's parser.
* Outputs: devices and links are written into, never replaced; two outputs naming one file are refused.
"""

from __future__ import annotations

import ast
import json
import math
import os
import re
import shutil
import stat
import subprocess
import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import poe2dh
import poe2dh.io as exporters
import poe2dh.io as inputs
from poe2dh.errors import InputError
from poe2dh.formats.urdf.reader import load_chain
from poe2dh.formats.xacro import read_urdf_text
from poe2dh.sandbox.evaluator import Refused, evaluate

from test_hostile import (ROBOTS, SECRET, control_chars, forked_cli, one_line_error_problems,
                          readme_listing, report, run_cli, run_parallel)

DATA = Path(__file__).resolve().parent / "data"
BAD2 = DATA / "bad2"
CORPUS2 = sorted(p.name for p in BAD2.iterdir() if p.is_file() and p.name != "README.md")
PWNED = "PWNED_BY_XACRO"
PKG = DATA / "xacro_pkg" / "demo_description"
ARM = PKG / "urdf" / "arm.urdf.xacro"
SCARA = ROBOTS / "scara.urdf"


# --------------------------------------------------------------------------- the bad2 corpus


def _run(base: Path, name: str):
    folder = base / name
    folder.mkdir()
    shutil.copytree(BAD2, folder / "in")  # a private copy: the attack's relative 'touch' lands here if it runs
    out_file = folder / "out" / "table.out"
    out_file.parent.mkdir()
    rc, out, err, _ = forked_cli(["convert", folder / "in" / name, "-o", out_file], cwd=folder / "in", timeout=60)
    return name, folder, rc, out, err, out_file


@pytest.fixture(scope="module")
def bad2_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("bad2")
    return {r[0]: r for r in run_parallel(lambda n: _run(base, n), CORPUS2)}


def test_bad2_is_documented():
    listed = readme_listing(BAD2)
    assert listed == set(CORPUS2), (sorted(listed - set(CORPUS2)), sorted(set(CORPUS2) - listed))
    assert len(CORPUS2) >= 25


@pytest.mark.parametrize("name", CORPUS2)
def test_bad2_convert_refused(bad2_runs, name):
    _, folder, rc, out, err, out_file = bad2_runs[name]
    problems = one_line_error_problems(rc, out, err, expect_in_line=[str(folder / "in" / name)])
    if out_file.exists() or os.listdir(out_file.parent):
        problems.append(f"output written or left behind: {os.listdir(out_file.parent)}")
    if list(folder.rglob(PWNED)):
        problems.append("the attack's command ran")
    assert not problems, report(problems, out, err)


@pytest.mark.parametrize("name", [n for n in CORPUS2 if "env" in n or "load_yaml" in n or "include" in n
                                  or "eval" in n or "attack" in n or "subclasses" in n])
def test_bad2_refused_for_the_right_reason(bad2_runs, name):
    """Refused by the guard (it names the expression, the file or the substitution), not by a later error."""
    err = bad2_runs[name][4]
    assert re.search(r"xacro expression|xacro substitution|outside the model's folder|DOCTYPE", err), err
    assert "--trust-xacro" in err or "DOCTYPE" in err


def test_trust_xacro_really_runs_the_attack(tmp_path):
    """The subclasses walk gets past xacro's own '__' check: with --trust-xacro it runs (and poe2dh says so)."""
    shutil.copy(BAD2 / "xacro_subclasses_system.xacro", tmp_path / "a.xacro")
    rc, out, err, _ = run_cli(["convert", tmp_path / "a.xacro", "--trust-xacro"], cwd=tmp_path)
    assert (tmp_path / PWNED).exists(), err
    assert "--trust-xacro" in err.splitlines()[0] and "warning" in err.splitlines()[0]
    (tmp_path / PWNED).unlink()
    rc, out, err, _ = run_cli(["convert", tmp_path / "a.xacro"], cwd=tmp_path)
    assert rc == 2 and not (tmp_path / PWNED).exists()


def test_trust_xacro_on_every_model_command():
    from poe2dh.cli import build_parser

    p = build_parser()
    for cmd in ("convert", "verify", "show", "plot", "identifiability", "simulate", "calibrate", "compare"):
        sub = p._subparsers._group_actions[0].choices[cmd]
        assert any("--trust-xacro" in a.option_strings for a in sub._actions), cmd


def test_load_yaml_through_a_symlink_out_of_the_folder(tmp_path):
    (tmp_path / "limits.yaml").symlink_to(DATA / "secret_for_xxe.txt")
    x = (BAD2 / "xacro_load_yaml_parent.xacro").read_text().replace("../secret_for_xxe.txt", "limits.yaml")
    (tmp_path / "m.xacro").write_text(x)
    with pytest.raises(InputError, match="outside the model's folder") as e:
        load_chain(str(tmp_path / "m.xacro"))
    assert SECRET not in str(e.value)


def test_package_option_opens_a_folder(tmp_path):
    """load_yaml of a file in a --package folder is allowed; the same file without --package is refused."""
    other = tmp_path / "other_pkg"
    shutil.copytree(PKG / "config", other)
    main = tmp_path / "robot"
    main.mkdir()
    x = (BAD2 / "xacro_load_yaml_parent.xacro").read_text().replace(
        "${xacro.load_yaml('../secret_for_xxe.txt')}", "${xacro.load_yaml('$(find other_pkg)/limits.yaml').offsets[0]}")
    (main / "m.xacro").write_text(x)
    text = read_urdf_text(str(main / "m.xacro"), packages={"other_pkg": str(other)})
    assert 'name="extra_0.089"' in text
    with pytest.raises(InputError, match="Package not found: other_pkg"):  # the --package is not remembered
        read_urdf_text(str(main / "m.xacro"))


def test_a_package_found_on_the_ros_path_is_still_outside(tmp_path, monkeypatch):
    """xacro finds other_pkg through ROS_PACKAGE_PATH, yet its files are not the model's: refused."""
    other = tmp_path / "ros" / "other_pkg"
    shutil.copytree(PKG / "config", other)
    (other / "package.xml").write_text("<package><name>other_pkg</name></package>")
    main = tmp_path / "robot"
    main.mkdir()
    x = (BAD2 / "xacro_load_yaml_parent.xacro").read_text().replace(
        "${xacro.load_yaml('../secret_for_xxe.txt')}", "${xacro.load_yaml('$(find other_pkg)/limits.yaml').offsets[0]}")
    (main / "m.xacro").write_text(x)
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "ros"))
    with pytest.raises(InputError, match="outside the model's folder"):
        read_urdf_text(str(main / "m.xacro"))
    assert 'name="extra_0.089"' in read_urdf_text(str(main / "m.xacro"), trust_xacro=True)


# --------------------------------------------------------------------------- real xacro still expands


def test_description_package_expands_as_xacro_expands_it():
    """Macros, blocks, yaml with units, $(find), $(arg), $(eval), namespaces, conditionals, % formats:
    the safe evaluator's URDF is xacro's own, character for character."""
    safe = read_urdf_text(str(ARM))
    trusted = read_urdf_text(str(ARM), trust_xacro=True)
    assert safe == trusted
    chain = load_chain(str(ARM))
    assert chain.model.n == 4 and chain.tip_link == "demo_flange"
    assert chain.lower[0] == pytest.approx(-math.radians(170), abs=1e-15)


def test_xacro_warnings_are_poe2dh_notes(tmp_path, capsys):
    """xacro prints 'warning: redefining global symbol: pi' (coloured) plus a context line per warning:
    poe2dh relays each as one note line naming the file, and nothing else reaches stderr."""
    from poe2dh import cli

    f = tmp_path / "w.xacro"
    f.write_text('<robot name="w" xmlns:xacro="http://www.ros.org/wiki/xacro">'
                 '<xacro:property name="pi" value="3.14159"/><xacro:property name="len" value="0.5"/>'
                 '<link name="b"/><link name="l"/><joint name="j" type="revolute"><parent link="b"/>'
                 '<child link="l"/><origin xyz="0 0 ${len}" rpy="0 0 ${pi/2}"/><axis xyz="0 0 1"/>'
                 '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>')
    assert cli.main(["convert", str(f), "--format", "json"]) == 0
    out, err = capsys.readouterr()
    assert err.splitlines() == [f"poe2dh: warning: {f}: xacro: redefining global symbol: pi",
                                f"poe2dh: warning: {f}: xacro: redefining global symbol: len"]
    assert json.loads(out)["joints"][0]["d"] == 0.5


def test_description_package_on_the_cli_relative_path(tmp_path):
    rc, out, err, _ = run_cli(["verify", os.path.relpath(ARM, tmp_path), "--samples", "20"], cwd=tmp_path)
    assert rc == 0, err
    assert "warning" not in err


@pytest.mark.parametrize("expr", ["1 + 2 * 3", "2 ** 10", "-7 // 2", "7 % 3", "1 / 4", "pi / 2", "math.cos(0.3)",
                                  "radians(90)", "1 < 2 <= 2", "1 if 0 else 2", "not 0 and 3 or 4",
                                  "[1, 2.5, 'a'][1]", "{'a': 1}['a']", "'ab' + 'c'", "'%s_%d' % ('j', 3)",
                                  "'x' * 3", "abs(-2) + max(1, 4) + min([3, 2]) + round(2.567, 2)",
                                  "int('7') + float('1.5') + len('abc')", "str(1.5) + 'm'", "'A B'.lower().split()",
                                  "sorted([3, 1, 2])", "sum([1, 2.5])", "math.atan2(1, -1)", "(1, 2)[::-1]",
                                  "dict(a=1).get('b', 5)", "'a' in ['a']", "None is None", "math.inf > 1e308"])
def test_evaluator_agrees_with_python(expr):
    import math as m

    names = {k: v for k, v in vars(m).items() if not k.startswith("_")}
    assert evaluate(expr) == eval(expr, {"__builtins__": {}, "math": m, "abs": abs, "max": max, "min": min,  # noqa: S307
                                         "round": round, "int": int, "float": float, "len": len, "str": str,
                                         "sorted": sorted, "sum": sum, "dict": dict, **names})


@pytest.mark.parametrize("expr", ["().__class__", "getattr(1, 'real')", "open('/etc/passwd')", "__import__('os')",
                                  "[x for x in (1,)]", "lambda: 1", "{1, 2}", "f'{1}'", "'{}'.format(1)",
                                  "(1).__class__", "'a'.__len__()", "vars()", "type(1)", "exec('1')",
                                  "'x' * 10 ** 9", "10 ** 10 ** 5", "1 << 100000", "math.factorial(100000)",
                                  "[[0] * 1000] * 10000", "(x := 1)", "math.cos", "b'x'", "..."])
def test_evaluator_refuses(expr):
    with pytest.raises((Refused, NameError)):
        evaluate(expr)


# --------------------------------------------------------------------------- hostile names through every writer

HOSTILE = ["j1\nsystem('touch /tmp/poe2dh_pwned');%", "a'b", 'a"b', "a`b", "100%", "-- x --", "--->", "]]>",
           "<robot name=\"evil\">", "a&b<c>", "back\\slash\\", "$HOME ${x} $(env X)", "{}[]()", "esc\x1b[2Jx",
           "bell\x07\x08\x7f", "cr\rlf\r\n", "rtl\u202eevil", "nel\x85ls\u2028ps\u2029", "tab\tv\x0bf\x0c",
           "^^Mx^^J\\input{/etc/passwd}", "# convention: modified", "x" * 240, "%{", "..."]
XML_OK = [n for n in HOSTILE if not re.search("[\x00-\x08\x0b\x0c\x0e-\x1f]", n)]


def _model(names, robot, base, tip):
    src = inputs.load(str(SCARA))
    dh = poe2dh.convert(src.model, warn=False).dh
    return replace(dh, names=tuple(names), robot=robot, base_link=base, tip_link=tip)


def _sets(pool):
    """(joint names, robot, base, tip) tuples covering every hostile name in every position."""
    out = []
    for k in range(0, len(pool), 2):
        names = [pool[(k + i) % len(pool)] + ("" if i == 0 else f"#{i}") for i in range(4)]
        out.append((names, pool[(k + 1) % len(pool)], "base" + pool[(k + 2) % len(pool)],
                    "tip" + pool[(k + 3) % len(pool)]))
    return out


def _all_names(s):
    names, robot, base, tip = s
    return list(names) + [robot, base, tip]


@pytest.mark.parametrize("s", _sets(XML_OK), ids=lambda s: repr(s[1])[:20])
def test_urdf_writer_names_survive_xml_and_pinocchio(s):
    import pinocchio as pin

    dh = _model(*s)
    text = exporters.export(dh, "urdf")
    root = ET.fromstring(text)
    assert root.tag == "robot" and root.get("name") == s[1]
    assert [j.get("name") for j in root.iter("joint") if j.get("type") != "fixed"] == list(s[0])
    links = {ln.get("name") for ln in root.iter("link")}
    assert s[2] in links and s[3] in links
    assert len(list(root.iter("robot"))) == 1
    model = pin.buildModelFromXML(text)
    assert list(model.names)[1:] == list(s[0]) and model.name == s[1]
    # the comment is one well-formed comment: the header line holds no '--'
    comment = text.split("<!--", 1)[1].split("-->", 1)[0]
    assert "--" not in comment and not control_chars(comment.replace("\n", ""))


@pytest.mark.parametrize("bad", [n for n in HOSTILE if n not in XML_OK])
def test_urdf_writer_refuses_names_xml_cannot_hold(bad):
    dh = _model(["a", "b", bad, "d"], "r", "base", "tip")
    with pytest.raises(InputError, match="XML 1.0"):
        exporters.export(dh, "urdf")


@pytest.mark.parametrize("s", _sets(HOSTILE), ids=lambda s: repr(s[1])[:20])
@pytest.mark.parametrize("angles", ["rad", "deg"])
def test_rtb_script_has_no_injected_statement(s, angles):
    dh = _model(*s)
    dh = replace(dh, types=("R", "R", "R", "R"))
    tree = ast.parse(exporters.export(dh, "rtb", angle_unit=angles))
    kinds = [type(n).__name__ for n in tree.body]
    expect = (["Import"] if angles == "deg" else []) + ["Import", "ImportFrom"] + \
        (["Assign"] if angles == "deg" else []) + ["Assign", "For", "If"]
    assert kinds == expect
    # the link renaming loop: its joint names are string constants, nothing else
    names = tree.body[-2].iter.args[1].elts
    assert len(names) == 4 and all(isinstance(n, ast.Constant) and isinstance(n.value, str) for n in names)
    assert [n.value for n in names] == list(dh.names)
    call = tree.body[-3].value
    assert [k.value.value for k in call.keywords if k.arg == "name"] == [s[1]]
    assert len(call.args[0].elts) == 4


def _matlab_problems(text: str, names) -> list[str]:
    """Lines of a MATLAB script: each is a comment, or code whose quotes balance; no name outside a string
    or comment; the number of lines does not depend on the names."""
    problems = []
    for k, line in enumerate(text.split("\n"), 1):
        if control_chars(line):
            problems.append(f"line {k} holds control characters")
        if line.startswith("%") or not line:
            continue
        code, in_str, i = [], False, 0
        while i < len(line):
            c = line[i]
            if in_str:
                if c == "'" and line[i + 1:i + 2] == "'":
                    i += 2
                    continue
                if c == "'":
                    in_str = False
            elif c == "'":
                in_str = True
            elif c == "%":
                break
            else:
                code.append(c)
            i += 1
        if in_str:
            problems.append(f"line {k}: unterminated string")
        code = "".join(code)
        if not re.fullmatch(r"[\w .,;=()\[\]'\-+*/]*", code):
            problems.append(f"line {k}: unexpected code {code!r}")
        if re.search(r"\b(system|eval|unix|dos|evalin|feval|!)\b", code):
            problems.append(f"line {k}: a call outside a string")
    return problems


@pytest.mark.parametrize("s", _sets(HOSTILE), ids=lambda s: repr(s[1])[:20])
def test_matlab_script_names_only_in_strings_and_comments(s):
    dh = replace(_model(*s), types=("R", "R", "R", "R"))
    benign = replace(dh, names=("a", "b", "c", "d"), robot="r", base_link="base", tip_link="tip")
    text = exporters.export(dh, "matlab")
    assert not _matlab_problems(text, _all_names(s)), _matlab_problems(text, _all_names(s))[:5]
    assert len(text.split("\n")) == len(exporters.export(benign, "matlab").split("\n"))


def _matlab_value(lit: str) -> str:
    """The value of a MATLAB char literal as matlab_str writes it: 'x' or ['x' char(10) 'y']."""
    if lit.startswith("["):
        return "".join(chr(int(p[5:-1])) if p.startswith("char(") else _matlab_value(p)
                       for p in re.findall(r"'(?:[^']|'')*'|char\(\d+\)", lit))
    return lit[1:-1].replace("''", "'")


def test_matlab_strings_hold_the_names_exactly():
    from poe2dh.textio.escape import matlab_str

    for n in HOSTILE:
        assert _matlab_value(matlab_str(n)) == n


@pytest.mark.parametrize("s", _sets(HOSTILE), ids=lambda s: repr(s[1])[:20])
def test_machine_formats_read_back_with_the_same_names(s, tmp_path):
    import yaml

    dh = _model(*s)
    for fmt, ext in (("json", ".json"), ("yaml", ".yaml")):
        text = exporters.export(dh, fmt)
        doc = json.loads(text) if fmt == "json" else yaml.safe_load(text)
        assert [j["name"] for j in doc["joints"]] == list(s[0])
        assert (doc["robot"], doc["base_link"], doc["tip_link"]) == (s[1], s[2], s[3])
        path = tmp_path / f"t{ext}"
        path.write_text(text, encoding="utf-8")
        back = inputs.load(str(path)).model
        assert tuple(back.names) == tuple(s[0]) and back.robot == s[1]
    # CSV: a name with control characters is written escaped (never a forged row or metadata line) and
    # reads back as itself.
    text = exporters.export(dh, "csv")
    path = tmp_path / "t.csv"
    path.write_text(text, encoding="utf-8")
    back = inputs.load(str(path))
    assert tuple(back.model.names) == tuple(s[0])
    assert len(text.splitlines()) == 7 + 1 + 6
    np.testing.assert_allclose(poe2dh.core.dh.fk(poe2dh.convert(back.model, warn=False).dh, np.zeros((1, 4))),
                               poe2dh.core.dh.fk(dh, np.zeros((1, 4))), atol=1e-12)


FORMULAS = ["=HYPERLINK(\"http://x\")", "+1+1", "-2+3", "@SUM(A1)", "'=already quoted", "=cmd|' /C calc'!A0"]


def test_csv_names_never_start_a_spreadsheet_formula(tmp_path):
    """OWASP's CSV-injection rule: a cell starting with = + - @ (or ') gets a leading ', read back without it."""
    import csv

    dh = _model(FORMULAS[:4], "r", "=base", "@tip")
    text = exporters.export(dh, "csv")
    rows = [r for r in csv.reader(line for line in text.splitlines() if not line.startswith("#"))]
    cells = [r[1] for r in rows[1:]]
    assert cells == ["'=base", "'=HYPERLINK(\"http://x\")", "'+1+1", "'-2+3", "'@SUM(A1)", "'@tip"]
    path = tmp_path / "t.csv"
    path.write_text(text, encoding="utf-8")
    back = inputs.load(str(path)).model
    assert back.names == tuple(FORMULAS[:4]) and (back.base_link, back.tip_link) == ("=base", "@tip")
    dh = _model(FORMULAS[2:], "r", "b", "t")
    path.write_text(exporters.export(dh, "csv"), encoding="utf-8")
    assert inputs.load(str(path)).model.names == tuple(FORMULAS[2:])


@pytest.mark.parametrize("fmt", ["text", "markdown", "latex", "csv", "yaml", "matlab", "rtb", "urdf"])
def test_readable_formats_have_no_control_characters_and_fixed_line_count(fmt):
    pool = XML_OK if fmt == "urdf" else HOSTILE
    benign = _model(["a", "b", "c", "d"], "r", "base", "tip")
    for s in _sets(pool):
        dh = replace(_model(*s), types=benign.types)
        text = exporters.export(dh, fmt)
        lines = text.split("\n")
        assert len(lines) == len(exporters.export(benign, fmt).split("\n")), fmt
        bad = [k for k, ln in enumerate(lines) if control_chars(ln)]
        assert not bad, (fmt, lines[bad[0]][:200])
        if fmt == "markdown":
            assert all(ln.count("|") - ln.count("\\|") == 8 for ln in lines[2:-1]), text
            assert "<robot" not in re.sub(r"`[^`]*`", "", text)  # in a code span '<' is literal
        if fmt == "latex":
            assert "^^" not in text  # TeX would read ^^M as a line end even in a comment
            code = [ln for ln in lines if not ln.startswith("%")]
            assert not any("\\input" in ln.replace("\\textbackslash{}input", "") for ln in code)


@pytest.mark.skipif(shutil.which("pdflatex") is None, reason="pdflatex not installed")
def test_latex_compiles(tmp_path):
    dh = _model(*_sets(HOSTILE)[0])
    body = exporters.export(dh, "latex")
    (tmp_path / "t.tex").write_text("\\documentclass{article}\\begin{document}\n" + body + "\\end{document}\n")
    p = subprocess.run(["pdflatex", "-interaction=nonstopmode", "-no-shell-escape", "t.tex"], cwd=tmp_path,
                       capture_output=True, timeout=60)
    assert p.returncode == 0, p.stdout[-2000:]


def test_show_and_reports_escape_names(tmp_path):
    """show / verify on a POE JSON whose names hold ESC, CR and RTL: stdout has no raw control character and
    its lines are the benign run's."""
    from poe2dh.textio.files import dumps
    from poe2dh.formats.poe_json import poe_to_json_dict

    model = inputs.load(str(SCARA)).model
    evil = replace(model, names=("j\x1b[2J", "k\r\nforged", "l\u202e", "m\x85"), robot="r\x1b]0;t\x07")
    good = replace(model, names=("a", "b", "c", "d"), robot="r")
    for tag, m in (("evil", evil), ("good", good)):
        (tmp_path / f"{tag}.json").write_text(dumps(poe_to_json_dict(m)), encoding="utf-8")
    for cmd in (["show"], ["verify", "--samples", "5"], ["identifiability", "--samples", "10"], ["convert"]):
        outs = {}
        for tag in ("evil", "good"):
            rc, out, err, _ = run_cli(cmd[:1] + [tmp_path / f"{tag}.json"] + cmd[1:])
            assert rc == 0, err
            outs[tag] = out
            assert not [ln for ln in out.split("\n") if control_chars(ln)], (cmd, out[:400])
        assert len(outs["evil"].split("\n")) == len(outs["good"].split("\n")), cmd


# --------------------------------------------------------------------------- outputs


@pytest.mark.skipif(not os.path.exists("/dev/null"), reason="no /dev/null")
def test_dev_null_stays_a_device(capsys):
    from test_hostile import run_main

    before = os.stat("/dev/null")
    for force in ([], ["--force"]):
        rc, out, err = run_main(["convert", SCARA, "-o", "/dev/null"] + force, capsys)
        assert rc == 0, err
        st = os.stat("/dev/null")
        assert stat.S_ISCHR(st.st_mode) and st.st_rdev == before.st_rdev


def test_dev_stdout_into_a_pipe():
    rc, out, err, _ = run_cli(["convert", SCARA, "--format", "json", "-o", "/dev/stdout"])
    assert rc == 0, err
    assert json.loads(out)["robot"] == "scara"


def test_symlink_output_is_followed_not_replaced(tmp_path, capsys):
    from test_hostile import run_main

    real = tmp_path / "real.json"
    real.write_text("old\n")
    link = tmp_path / "link.json"
    link.symlink_to(real)
    rc, out, err = run_main(["convert", SCARA, "--format", "json", "-o", link, "--force"], capsys)
    assert rc == 0, err
    assert link.is_symlink() and json.loads(real.read_text())["robot"] == "scara"
    assert sorted(os.listdir(tmp_path)) == ["link.json", "real.json"]


@pytest.mark.parametrize("argv", [
    ["simulate", SCARA, "--perturb", "0.01", "--noise", "0", "--samples", "5", "-o", "{d}/x.csv", "--truth", "{d}/x.csv"],
    ["simulate", SCARA, "--perturb", "0.01", "--noise", "0", "--samples", "5", "-o", "{d}/x.csv",
     "--truth", "{d}/sub/../x.csv"],
    ["simulate", SCARA, "--perturb", "0.01", "--noise", "0", "--samples", "5", "-o", "{d}/x.csv",
     "--truth", "{d}/link.csv"],
    ["calibrate", SCARA, "--measurements", "{d}/m.csv", "-o", "{d}/y.json", "--poe-output", "{d}/./y.json"],
])
@pytest.mark.parametrize("force", [[], ["--force"]])
def test_two_outputs_one_file_refused_before_writing(tmp_path, argv, force):
    (tmp_path / "sub").mkdir()
    (tmp_path / "link.csv").symlink_to(tmp_path / "x.csv")
    rc, out, err, _ = run_cli(["simulate", SCARA, "--perturb", "0.01", "--noise", "1e-4", "--samples", "30",
                               "-o", tmp_path / "m.csv"])
    assert rc == 0, err
    before = sorted(os.listdir(tmp_path))
    args = [str(a).format(d=tmp_path) for a in argv] + force
    rc, out, err, _ = run_cli(args)
    problems = one_line_error_problems(rc, out, err, expect_in_line=["the same file as"])
    assert not problems, report(problems, out, err)
    assert sorted(os.listdir(tmp_path)) == before
