"""Hostile input, round three: no input text becomes code or markup, no write escapes its folder, no
silent precision loss, no bomb, no temporary file left.

* tests/data/bad3/ (see its README.md): one file per class, each through the command line in a process
  of its own (forked from a warmed interpreter, as test_hostile's corpus), with test_hostile's
  assertions for a refusal; the files marked "converts" give a correct result, checked by MuJoCo or
  against the POE model's FK.  The commands of the README's second table are the tests after it.
* Every string field (robot, base and tip links, joint names, the length unit) with every hostile
  string through every writer (the D-H formats in each convention, the POE formats, the measurement
  CSV, the text reports): one line stays one line, no raw control or formatting character, and the
  target reads the names back: json and yaml, Python's csv and poe2dh's readers, ElementTree for URDF,
  MuJoCo for MJCF, Python's ast for the rtb script, Octave (when installed) running the MATLAB script.
* The library's argument checks.
"""

from __future__ import annotations

import ast
import csv
import io
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import unicodedata
import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import poe2dh
import poe2dh.io as registry

from test_hostile import ROBOTS, forked_cli, one_line_error_problems, readme_listing, report, run_parallel

DATA = Path(__file__).resolve().parent / "data"
BAD3 = DATA / "bad3"
CORPUS3 = sorted(p.name for p in BAD3.iterdir() if p.is_file() and p.name != "README.md")
PWNED = "PWNED_BY_UNIT"
SCARA = ROBOTS / "scara.urdf"
SRC = str(Path(poe2dh.__file__).resolve().parent.parent)

#: The files that give a correct result, and the command for each ({in}, {out}); the others are refused
#: by ``convert FILE --format matlab -o OUT.m``.
CONVERTS = {
    "dh_json_robot_name_closes_mjcf_comment.json": ["convert", "{in}", "--format", "mjcf", "-o", "{out}.xml"],
    "dh_json_joint_name_triple_dash.json": ["convert", "{in}", "--format", "mjcf", "-o", "{out}.xml"],
    "poe_json_tool_axis_1e-9_off.json": ["convert", "{in}", "--verify", "--samples", "200", "--format", "json",
                                         "-o", "{out}.json"],
    "urdf_limits_1e100.urdf": ["verify", "{in}", "--samples", "200"],
}


# --------------------------------------------------------------------------- the bad3 corpus


def _run(base: Path, name: str):
    folder = base / name
    shutil.copytree(BAD3, folder / "in")  # a private copy: the payload's 'touch' would land here
    (folder / "out").mkdir()
    args = CONVERTS.get(name, ["convert", "{in}", "--format", "matlab", "-o", "{out}.m"])
    args = [a.format(**{"in": folder / "in" / name, "out": folder / "out" / "table"}) for a in args]
    rc, out, err, _ = forked_cli(args, cwd=folder / "in", timeout=60)
    return name, folder, rc, out, err


@pytest.fixture(scope="module")
def bad3_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("bad3")
    return {r[0]: r for r in run_parallel(lambda n: _run(base, n), CORPUS3)}


def test_bad3_is_documented():
    listed = readme_listing(BAD3)
    assert listed == set(CORPUS3), (sorted(listed - set(CORPUS3)), sorted(set(CORPUS3) - listed))
    assert set(CONVERTS) <= set(CORPUS3)


@pytest.mark.parametrize("name", [n for n in CORPUS3 if n not in CONVERTS])
def test_bad3_refused(bad3_runs, name):
    _, folder, rc, out, err = bad3_runs[name]
    problems = one_line_error_problems(rc, out, err, expect_in_line=[str(folder / "in" / name)])
    left = os.listdir(folder / "out")
    if left:
        problems.append(f"output written or left behind: {left}")
    if list(folder.rglob(PWNED)):
        problems.append("the payload's command ran")
    assert not problems, report(problems, out, err)


@pytest.mark.parametrize("name", [n for n in CORPUS3 if "declares" in n])
def test_contradicted_declaration_names_both_encodings(bad3_runs, name):
    err = bad3_runs[name][4]
    declared = re.search(rb"encoding=[\"']([^\"']+)", (BAD3 / name).read_bytes()).group(1).decode()
    assert f"declares encoding {declared!r}" in err and ("UTF-8" in err or "does not know" in err), err


#: What each refusal must say: the guard that caught it, not a later failure (a MemoryError, a parser's
#: complaint) that the old code reached too, after its gigabytes or minutes.
REASONS = {"surrogate": "lone surrogate", "nul": "NUL", "unit": "length unit", "declares": "declares encoding",
           "round": "round() to more than", "prod": "math.prod of integers", "amplification": "items produced",
           "repeated": "more than 1000000 items"}


@pytest.mark.parametrize("name", [n for n in CORPUS3 if n not in CONVERTS])
def test_bad3_refused_for_the_right_reason(bad3_runs, name):
    reason = next(v for k, v in REASONS.items() if k in name)
    assert reason in bad3_runs[name][4], bad3_runs[name][4]


def _mujoco_names(path):
    mujoco = pytest.importorskip("mujoco")
    m = mujoco.MjModel.from_xml_path(str(path))
    names = {kind: [mujoco.mj_id2name(m, getattr(mujoco.mjtObj, f"mjOBJ_{kind}"), i) for i in range(count)]
             for kind, count in (("BODY", m.nbody), ("JOINT", m.njnt))}
    names["model"] = m.names[:m.names.index(b"\0")].decode()
    return names


@pytest.mark.parametrize("name", ["dh_json_robot_name_closes_mjcf_comment.json", "dh_json_joint_name_triple_dash.json"])
def test_names_that_close_a_comment_are_names_to_mujoco(bad3_runs, name):
    _, folder, rc, out, err = bad3_runs[name]
    assert rc == 0 and err == "" and out == "", err
    doc = json.loads((BAD3 / name).read_text(encoding="utf-8"))
    got = _mujoco_names(folder / "out" / "table.xml")
    assert got["model"] == doc["robot"]
    assert got["JOINT"] == [j["name"] for j in doc["joints"]]
    assert "evil" not in got["BODY"] and len(got["BODY"]) == len(doc["joints"]) + 3  # world, base, frames, tip
    back = poe2dh.load(str(folder / "out" / "table.xml")).model
    assert back.robot == doc["robot"] and back.names == tuple(j["name"] for j in doc["joints"])


def test_tool_axis_off_by_a_nanoradian_converts_exactly(bad3_runs):
    from poe2dh.core import dh as dh_mod, poe as poe_mod

    _, folder, rc, out, err = bad3_runs["poe_json_tool_axis_1e-9_off.json"]
    assert rc == 0 and err == "", err
    table = registry.read_table(str(folder / "out" / "table.json"))
    model = poe2dh.load(str(BAD3 / "poe_json_tool_axis_1e-9_off.json")).model
    Q = poe_mod.sample_configurations(model, 200, np.random.default_rng(7))
    Td, Tp = dh_mod.fk(table, Q), poe_mod.fk(model, Q)
    assert np.abs(Td[:, :3, :3] - Tp[:, :3, :3]).max() <= 1e-13  # was 1.8e-8
    assert np.abs(Td[:, :3, 3] - Tp[:, :3, 3]).max() <= 1e-13 * poe_mod.length_scale(model)


def test_limits_of_1e100_are_sampled_within_bounds_with_a_note(bad3_runs):
    _, folder, rc, out, err = bad3_runs["urdf_limits_1e100.urdf"]
    assert rc == 0 and "): OK" in out, out + err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("poe2dh: warning: joint limits beyond 1000 rad"), err


# --------------------------------------------------------------------------- the commands


def test_unit_option_with_code_is_refused(tmp_path):
    from poe2dh.formats.poe_matrix import matrix_text

    m = tmp_path / "m.txt"
    m.write_text(matrix_text(poe2dh.load(str(SCARA)).model, "base").replace("# length_unit: m\n", ""))
    out = tmp_path / "o.m"
    rc, so, err, _ = forked_cli(["convert", m, "--unit", "m\nsystem('touch PWNED_BY_UNIT');%", "--format", "matlab",
                                 "-o", out], cwd=tmp_path)
    problems = one_line_error_problems(rc, so, err, expect_in_line=["--unit", "length unit"])
    assert not problems and not out.exists() and not (tmp_path / PWNED).exists(), report(problems, so, err)


@pytest.mark.parametrize("command", ["convert", "verify"])
def test_a_fifo_is_never_opened_as_a_model(tmp_path, command):
    fifo = tmp_path / "robot.urdf"
    os.mkfifo(fifo)
    rc, out, err, _ = forked_cli([command, fifo], cwd=tmp_path, timeout=20)  # an open would block: rc None
    problems = one_line_error_problems(rc, out, err, expect_in_line=[str(fifo), "not a regular file (a FIFO)"])
    assert not problems, report(problems, out, err)


def test_a_device_is_never_read_as_a_model(tmp_path):
    rc, out, err, _ = forked_cli(["convert", "/dev/zero"], cwd=tmp_path, timeout=20)
    problems = one_line_error_problems(rc, out, err, expect_in_line=["/dev/zero", "character device"])
    assert not problems, report(problems, out, err)


@pytest.mark.parametrize("plant", ["link", "fifo"])
def test_a_batch_never_writes_through_its_folder(tmp_path, plant):
    """out/ur5e.txt planted as a link to ../victim.txt (or as a FIFO): the batch is refused before it reads
    or writes anything, and the victim is untouched."""
    for name in ("ur5e.urdf", "scara.urdf"):
        shutil.copy(ROBOTS / name, tmp_path / name)
    victim = tmp_path / "victim.txt"
    victim.write_text("precious\n")
    (tmp_path / "out").mkdir()
    if plant == "link":
        (tmp_path / "out" / "ur5e.txt").symlink_to("../victim.txt")
    else:
        os.mkfifo(tmp_path / "out" / "ur5e.txt")
    rc, out, err, _ = forked_cli(["convert", "ur5e.urdf", "scara.urdf", "-o", "out", "--force"], cwd=tmp_path,
                                 timeout=30)
    expect = ["out/ur5e.txt", "outside the output folder" if plant == "link" else "not a regular file"]
    problems = one_line_error_problems(rc, out, err, expect_in_line=expect)
    assert not problems, report(problems, out, err)
    assert victim.read_text() == "precious\n" and sorted(os.listdir(tmp_path / "out")) == ["ur5e.txt"]


def test_a_link_inside_the_batch_folder_is_written_through(tmp_path):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "kept.txt").write_text("old\n")
    (tmp_path / "out" / "scara.txt").symlink_to("kept.txt")
    shutil.copy(ROBOTS / "scara.urdf", tmp_path / "scara.urdf")
    shutil.copy(ROBOTS / "ur5e.urdf", tmp_path / "ur5e.urdf")
    rc, out, err, _ = forked_cli(["convert", "scara.urdf", "ur5e.urdf", "-o", "out", "--force"], cwd=tmp_path)
    assert rc == 0, err
    assert (tmp_path / "out" / "scara.txt").is_symlink() and "scara" in (tmp_path / "out" / "kept.txt").read_text()


def _env():
    return {**os.environ, "PYTHONPATH": SRC}


def _simulate(tmp_path, patch: str):
    """poe2dh simulate -o out.csv in a subprocess whose patch (Python) runs first -> Popen."""
    script = f"import os, sys, time; {patch}; from poe2dh.cli import main; sys.exit(main(sys.argv[1:]))"
    return subprocess.Popen([sys.executable, "-c", script, "simulate", str(SCARA), "--perturb", "1e-3", "--noise", "0",
                             "--samples", "5", "-o", str(tmp_path / "out.csv")], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, env=_env())


def _wait_for(cond, what):
    deadline = time.time() + 60
    while not cond() and time.time() < deadline:
        time.sleep(0.02)
    assert cond(), f"never got to {what}"


@pytest.mark.parametrize("sig,word", [(signal.SIGHUP, "hung up"), (signal.SIGQUIT, "quit"),
                                      (signal.SIGUSR1, "stopped by SIGUSR1"), (signal.SIGALRM, "stopped by SIGALRM")])
def test_signals_while_writing_leave_no_temporary_file(tmp_path, sig, word):
    """A dropped ssh session (HUP), Ctrl-\\ (QUIT), USR1, ALRM: as TERM, on the named temporary file of systems
    without O_TMPFILE (the rename never comes)."""
    p = _simulate(tmp_path, "os.__dict__.pop('O_TMPFILE', None); os.replace = lambda *a, **k: time.sleep(60)")
    _wait_for(lambda: any(n.startswith(".poe2dh-") for n in os.listdir(tmp_path)), "write")
    p.send_signal(sig)
    err = p.stderr.read().decode()
    assert p.wait(60) == 128 + sig and err == f"poe2dh: {word}\n", (p.returncode, err)
    assert os.listdir(tmp_path) == []


def _anonymous_file_open(pid: int, folder: Path) -> bool:
    """True while pid holds an O_TMPFILE file of folder open (its /proc link reads 'folder/#N (deleted)')."""
    try:
        links = [os.readlink(f"/proc/{pid}/fd/{fd}") for fd in os.listdir(f"/proc/{pid}/fd")]
    except OSError:
        return False
    return any(t.startswith(f"{folder}/#") for t in links)


@pytest.mark.skipif(not hasattr(os, "O_TMPFILE") or not os.path.isdir("/proc/self/fd"), reason="Linux O_TMPFILE")
def test_sigkill_while_writing_leaves_nothing(tmp_path):
    """The output has no name until it is complete: a SIGKILL (no handler runs) leaves the folder empty."""
    p = _simulate(tmp_path, "os.link = lambda *a, **k: time.sleep(60)")
    _wait_for(lambda: _anonymous_file_open(p.pid, tmp_path), "write")
    assert os.listdir(tmp_path) == []  # written, not yet linked: no name at all
    p.kill()
    p.wait(60)
    assert os.listdir(tmp_path) == []


def test_the_handler_works_while_the_io_module_is_half_imported():
    """The SIGINT-at-0.3 s traceback: the handler called remove_temporaries on a poe2dh.textio.files that was in
    sys.modules but not yet initialised.  Here that moment is made on purpose, and a broken cleanup too."""
    for module in ("types.ModuleType('poe2dh.textio.files')",
                   "types.SimpleNamespace(remove_temporaries=lambda: 1 / 0)"):
        code = (f"import signal, sys, types; sys.modules['poe2dh.textio.files'] = {module}; "
                "from poe2dh.cli import _on_signal; _on_signal(signal.SIGINT, None)")
        p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=_env(), timeout=60)
        assert p.returncode == 130 and p.stderr == "poe2dh: interrupted\n", (p.returncode, p.stderr)


def test_anonymous_write_failures_leave_nothing(tmp_path, capsys, monkeypatch):
    """O_TMPFILE path: linking fails (disk full), or the rename over an existing file does (--force)."""
    import errno

    from test_hostile import run_main

    out = tmp_path / "t.txt"
    monkeypatch.setattr(os, "link", lambda *a, **k: (_ for _ in ()).throw(OSError(errno.ENOSPC, "No space left")))
    rc, so, err = run_main(["convert", SCARA, "-o", out], capsys)
    assert not one_line_error_problems(rc, so, err, expect_in_line=[str(out), "No space"]) and os.listdir(tmp_path) == []
    monkeypatch.undo()
    out.write_text("precious\n")
    monkeypatch.setattr(os, "replace", lambda *a, **k: (_ for _ in ()).throw(OSError(errno.ENOSPC, "No space left")))
    rc, so, err = run_main(["convert", SCARA, "-o", out, "--force"], capsys)
    assert rc == 2 and os.listdir(tmp_path) == ["t.txt"] and out.read_text() == "precious\n", err
    monkeypatch.undo()
    rc, so, err = run_main(["convert", SCARA, "-o", out, "--force"], capsys)
    assert rc == 0 and "scara" in out.read_text() and os.listdir(tmp_path) == ["t.txt"]
    assert oct(out.stat().st_mode & 0o777) == oct(0o666 & ~_umask())


def _umask() -> int:
    u = os.umask(0)
    os.umask(u)
    return u


# --------------------------------------------------------------------------- every field x every writer

#: The hostile strings of the issue: line breaks of every kind, NUL, lone surrogates, bidi controls, XML
#: comment and CDATA ends, quotes, comment markers, backslashes, a spreadsheet formula, and the two payloads.
HOSTILE = {"LF": "a\nb", "CR": "a\rb", "CRLF": "a\r\nb", "NEL": "a\x85b", "LS": "a\u2028b", "PS": "a\u2029b",
           "NUL": "a\x00b", "high surrogate": "a\ud800b", "low surrogate": "a\udfffb", "RLO": "a\u202eb",
           "LRI": "a\u2066b", "ESC": "a\x1b[2Jb", "--": "a--b", "-->": "a-->b", "trailing -": "ab-",
           "]]>": "a]]>b", '"': 'a"b', "'": "a'b", "%": "a%b", "%{": "%{", "\\": "a\\b", "escape-like": "a\\x0ab",
           "=": "=a", "^^M": "a^^Mb", "matlab": "m\nsystem('touch PWNED_BY_UNIT');%",
           "mjcf": 'x---><mujoco model="evil"><worldbody><body name="evil"/></worldbody></mujoco><!--'}
XML_INVALID = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff]")
#: The string fields, in two groups: the names (robot, base and tip links, joint names) and the length unit.
GROUPS = {"names": ("robot", "base_link", "tip_link", "names"), "length_unit": ("length_unit",)}


def _raw_controls(text: str) -> list[str]:
    """Characters no output may hold raw: controls but LF, formatting (bidi), surrogates, line separators."""
    return [repr(c) for c in text if c != "\n" and unicodedata.category(c) in ("Cc", "Cf", "Cs", "Zl", "Zp")]


def _with(table, group: str, value: str):
    """table with value in every field of the group ("names": robot, base and tip link, joint 1; "length_unit":
    the unit, bypassing the constructor, which refuses it, to show each writer escapes even what no reader
    lets through)."""
    if group == "length_unit":
        t = replace(table)
        object.__setattr__(t, "length_unit", value)
        return t
    return replace(table, robot=value, base_link=f"base{value}", tip_link=f"tip{value}",
                   names=(value,) + table.names[1:])


def _fields(m) -> dict:
    return {"robot": m.robot, "base_link": m.base_link, "tip_link": m.tip_link, "names": m.names[0],
            "length_unit": m.length_unit}


def _writers():
    """(label, function table -> text, reader or None) for every writer of a D-H table or its POE model."""
    from poe2dh.calibration.measurements import measurements_csv, simulate
    from poe2dh.conversion.hayati import hayati_from_dh
    from poe2dh.conversion.standard import dh_to_poe
    from poe2dh.formats.poe_json import poe_json_text
    from poe2dh.textio.escape import visible
    from poe2dh.formats.poe_matrix import matrix_text
    from poe2dh.views.text import poe_text

    out = []
    for fmt in registry.FORMATS:
        for conv in ("standard", "modified", "hayati"):
            if conv == "hayati" and not registry.REGISTRY[fmt].hayati:
                continue
            out.append((f"{fmt}/{conv}", lambda t, f=fmt, c=conv: registry.export(
                hayati_from_dh(t) if c == "hayati" else t, f, c), fmt))

    def poe(t):
        m = dh_to_poe(t)
        if t.length_unit != m.length_unit:  # bypassed unit: carry it over the same way
            object.__setattr__(m, "length_unit", t.length_unit)
        return m

    for form in ("base", "tool", "local"):
        out.append((f"poe-json/{form}", lambda t, f=form: poe_json_text(poe(t), f), "poe-json"))
        out.append((f"show/{form}", lambda t, f=form: poe_text(poe(t), f), "text"))
    out.append(("poe-matrix", lambda t: matrix_text(poe(t), "base"), "poe-matrix"))
    q = np.zeros((3, 4))
    out.append(("measurements", lambda t: measurements_csv(simulate(poe(t), q, 0.0, 0.0, np.random.default_rng(0)),
                                                            f"poe2dh simulate {visible(t.robot)}"), "measurements"))
    return out


WRITERS = _writers()


def _table():
    return poe2dh.convert(poe2dh.load(str(SCARA)), warn=False).dh


def _markup_counts(kind: str, text: str) -> list:
    """Per line, the structure a name could forge: unescaped '|' (markdown), unescaped '&' and '%' (LaTeX)."""
    if kind == "markdown":
        return [len(re.findall(r"(?<!\\)\|", ln)) for ln in text.split("\n")]
    if kind == "latex":
        return [(len(re.findall(r"(?<!\\)&", ln)), 0 if ln.startswith("%") else len(re.findall(r"(?<!\\)%", ln)))
                for ln in text.split("\n")]
    return []


def _read_back(kind: str, text: str, tmp_path: Path):
    """poe2dh's own reader of the text (a model, or Measurements), or None if the format has no reader."""
    ext = {"json": ".json", "yaml": ".yaml", "csv": ".csv", "urdf": ".urdf", "mjcf": ".xml", "sdf": ".sdf",
           "poe-json": ".json", "poe-matrix": ".txt"}.get(kind)
    if ext is None:
        return None
    path = tmp_path / f"t{ext}"
    path.write_text(text, encoding="utf-8")
    return poe2dh.load(str(path))


def _target_check(kind: str, label: str, text: str, group: str, table) -> None:
    """The target's own parser reads the group's fields back as themselves (where the format holds them)."""
    want = _fields(table)
    got = {}
    if kind in ("json", "poe-json", "yaml"):
        if kind == "yaml":
            import yaml

            try:  # libyaml when installed (fast); it refuses a lone surrogate's escape, which PyYAML's reader takes
                doc = yaml.load(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))  # noqa: S506 (safe)
            except yaml.YAMLError:
                doc = yaml.safe_load(text)
        else:
            doc = json.loads(text)
        got = {k: doc[k] for k in ("robot", "base_link", "tip_link", "length_unit")}
        got["names"] = doc["joints"][0]["name"]
    elif kind == "urdf":
        root = ET.fromstring(text)
        assert len(list(root.iter("robot"))) == 1, label
        got = {"robot": root.get("name"), "base_link": root.find("link").get("name"),
               "tip_link": root.findall("link")[-1].get("name"),
               "names": [j.get("name") for j in root.iter("joint") if j.get("type") != "fixed"][0]}
    elif kind == "mjcf":
        mujoco = pytest.importorskip("mujoco")
        m = mujoco.MjModel.from_xml_string(text)
        assert m.nbody == table.n + 3, (label, m.nbody)
        got = {"robot": m.names[:m.names.index(b"\0")].decode(),
               "base_link": mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, 1),
               "tip_link": mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, m.nbody - 1),
               "names": mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, 0)}
    elif kind == "sdf":
        pytest.importorskip("pydrake")
        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.plant import MultibodyPlant

        plant = MultibodyPlant(0.0)
        [mi] = Parser(plant).AddModelsFromString(text, "sdf")
        bodies = [plant.get_body(b).name() for b in plant.GetBodyIndices(mi)]
        joints = [plant.get_joint(j) for j in plant.GetJointIndices(mi)]
        got = {"robot": plant.GetModelInstanceName(mi), "base_link": bodies[0], "tip_link": bodies[-1],
               "names": next(j.name() for j in joints if j.num_positions())}
    elif kind == "rtb":
        tree = ast.parse(text)
        consts = {n.value for n in ast.walk(tree) if isinstance(n, ast.Constant) and isinstance(n.value, str)}
        for k in ("robot",) + (() if "hayati" in label else ("names",)):  # an ETS names no joint
            if k in GROUPS[group]:
                assert want[k] in consts, (label, want[k])
    elif kind in ("csv", "measurements"):
        rows = list(csv.reader(ln for ln in text.split("\n") if ln and not ln.startswith("#")))
        assert len({len(r) for r in rows}) == 1, (label, "ragged rows")
    for k in GROUPS[group]:
        if k in got:
            assert got[k] == want[k], (label, k, got[k])


@pytest.mark.parametrize("group", GROUPS)
def test_every_field_through_every_writer(group, tmp_path):
    """Each hostile string in every field, through each writer: an InputError (XML cannot hold it, SDFormat a
    line break in a name; URDF, MJCF and SDFormat convert only known units), or text that encodes as UTF-8,
    holds no raw control, formatting or separator character, has the benign run's line count and markup
    structure, and that the target
    parses back to the same values; poe2dh's reader reads it back as itself, or refuses what no input
    may hold (NUL, lone surrogates, units that are not units)."""
    from poe2dh.errors import InputError

    table = _table()
    benign = {label: write(_with(table, group, "mm" if group == "length_unit" else "abc"))
              for label, write, _ in WRITERS}
    wrong = []
    for key, value in HOSTILE.items():
        t = _with(table, group, value)
        unreadable = bool(XML_INVALID.search(value)) or group == "length_unit"
        for label, write, kind in WRITERS:
            try:
                text = write(t)
            except InputError as e:
                xml = kind in ("urdf", "mjcf", "sdf")
                # SDFormat reads a name in element text (<child>) with its tabs and line breaks as spaces
                sdf = kind == "sdf" and group == "names" and re.search(r"[\t\n\r]", value)
                # a model built on the way (modified, hayati, POE) checks its unit as any constructor does
                if not ((xml and XML_INVALID.search(value)) or sdf or (group == "length_unit" and "length unit" in str(e))):
                    wrong.append(f"{key} via {label}: refused: {e}")
                continue
            try:
                text.encode("utf-8")
                assert not _raw_controls(text), _raw_controls(text)[:3]
                assert len(text.split("\n")) == len(benign[label].split("\n")), "line count"
                assert len(text.splitlines()) == len(benign[label].splitlines()), "splitlines count"
                assert _markup_counts(kind, text) == _markup_counts(kind, benign[label]), "markup"
                if kind == "latex":
                    assert "^^" not in text
                _target_check(kind, label, text, group, t)
                # poe2dh's readers: once per format and reader path (the modified table reads as the standard)
                back = None if label.endswith("/modified") else _read_back(kind, text, tmp_path)
            except InputError as e:  # the reader refuses what no input may hold
                if not unreadable:
                    wrong.append(f"{key} via {label}: read back refused: {e}")
                continue
            except (AssertionError, UnicodeError, ET.ParseError, SyntaxError, ValueError) as e:
                wrong.append(f"{key} via {label}: {type(e).__name__}: {str(e)[:160]}")
                continue
            if back is not None and kind != "measurements":
                got, want = _fields(back.model), _fields(t)
                for k in GROUPS[group] if kind != "poe-matrix" else ("length_unit",):  # a matrix: numbers, unit
                    if k in GROUPS[group] and got[k] != want[k]:
                        wrong.append(f"{key} via {label}: {k} read back as {got[k]!r}")
    assert not wrong, "\n".join(wrong[:20]) + f"\n({len(wrong)} in all)"


def _octave_stubs(folder: Path) -> None:
    """The Robotics System Toolbox calls the scripts make, as Octave functions logging each body added."""
    stubs = {
        "rigidBodyTree": "function r = rigidBodyTree(varargin)\n  r = struct('BaseName', '');\nend\n",
        "rigidBody": "function b = rigidBody(name)\n  b = struct('Name', name, 'Joint', []);\nend\n",
        "rigidBodyJoint": "function j = rigidBodyJoint(name, type)\n  j = struct('Name', name, 'Type', type);\nend\n",
        "setFixedTransform": "function setFixedTransform(varargin)\nend\n",
        "addBody": "function addBody(robot, body, parent)\n  global LOG\n"
                   "  LOG{end + 1} = sprintf('%d ', double(body.Name));\nend\n",
    }
    for name, code in stubs.items():
        (folder / f"{name}.m").write_text(code)


@pytest.mark.skipif(shutil.which("octave-cli") is None, reason="Octave not installed (apt-get install octave)")
def test_matlab_scripts_run_in_octave_without_injected_statements(tmp_path):
    """Every field with every hostile string, standard/modified/hayati: Octave runs each script with the
    toolbox's calls stubbed; each adds as many bodies as the benign script, the payload's system() never runs,
    and an ASCII name arrives as itself."""
    table = _table()
    _octave_stubs(tmp_path)
    scripts, expect = [], {}
    for field in GROUPS:
        for key, value in {"benign": "abc", **HOSTILE}.items():
            t = _with(table, field, value)
            for conv in ("standard", "modified", "hayati"):
                from poe2dh.conversion.hayati import hayati_from_dh

                try:
                    text = registry.export(hayati_from_dh(t) if conv == "hayati" else t, "matlab", conv)
                except poe2dh.InputError:  # the modified or hayati table built on the way checks its unit
                    assert field == "length_unit" and conv != "standard"
                    continue
                k = len(scripts)
                (tmp_path / f"s{k}.m").write_text(text, encoding="utf-8")
                scripts.append((field, key, conv))
                expect[k] = t
    driver = ["global LOG"]
    for k in range(len(scripts)):
        driver += ["LOG = {};", f"try\n  s{k};\n  printf('OK {k} %d\\n', numel(LOG));\ncatch err\n"
                   f"  printf('ERR {k} %s\\n', strrep(err.message, char(10), ' '));\nend",
                   "for i = 1:numel(LOG)\n  printf('B %s\\n', LOG{i});\nend"]
    (tmp_path / "driver.m").write_text("\n".join(driver) + "\n")
    p = subprocess.run(["octave-cli", "--no-gui", "--norc", "--no-history", "-q", "driver.m"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=300)
    results, bodies, cur = {}, {}, None
    for line in p.stdout.splitlines():
        if line.startswith(("OK ", "ERR ")):
            parts = line.split(" ", 2)
            cur = int(parts[1])
            results[cur] = line
            bodies[cur] = []
        elif line.startswith("B ") and cur is not None:
            bodies[cur].append(bytes(int(x) for x in line[2:].split()).decode("utf-8", "replace"))
    assert not (tmp_path / PWNED).exists(), "system() ran"
    assert len(results) == len(scripts), p.stderr[-2000:]
    base = {s[2]: k for k, s in enumerate(scripts) if s[1] == "benign" and s[0] == "names"}
    wrong = []
    for k, (field, key, conv) in enumerate(scripts):
        if not results[k].startswith("OK"):
            wrong.append(f"{field} {key} {conv}: {results[k]}")
        elif len(bodies[k]) != len(bodies[base[conv]]):
            wrong.append(f"{field} {key} {conv}: {len(bodies[k])} bodies")
        elif field == "names" and expect[k].tip_link.isascii() and expect[k].tip_link.isprintable():
            if bodies[k][-1] != expect[k].tip_link:
                wrong.append(f"{field} {key} {conv}: tip body {bodies[k][-1]!r}")
    assert not wrong, "\n".join(wrong[:20])


def test_reports_keep_one_line_per_line():
    """verify, compare and identifiability reports (text written to a file or stdout) escape the names
    and the input's path: no raw control character, and the benign run's line count."""
    from poe2dh.calibration.identifiability import identifiability
    from poe2dh.checks.compare import compare_sources
    from poe2dh.checks.verify import verify_source

    src = poe2dh.load(str(SCARA))
    pool = list(HOSTILE.values())

    def texts(values):
        model = replace(src.model, robot=values[0], base_link="b" + values[1], tip_link="t" + values[2],
                        names=tuple(v + f"#{i}" for i, v in enumerate(values[3:7])))
        s = replace(src, model=model, chain=None, path=f"in{values[0]}.urdf")
        return [verify_source(s, poe2dh.convert(model, warn=False), samples=5).to_text(),
                identifiability(model, samples=8, input_name=s.path).to_text(), compare_sources(s, s, samples=5).to_text()]

    benign = texts(["r", "b", "t", "a", "b", "c", "d"])
    for k in range(0, len(pool), 7):
        values = (pool[k:k + 7] + pool[:7])[:7]
        for text, good in zip(texts(values), benign):
            assert not _raw_controls(text), (values, _raw_controls(text)[:3])
            assert len(text.splitlines()) == len(good.splitlines()), (values, text)
            text.encode("utf-8")


# --------------------------------------------------------------------------- units, encodings, names at input


@pytest.mark.parametrize("unit", ["mm", "furlong", "N m", "10^-3 m", "µm", "in"])
def test_plain_units_read_back_through_every_table_format(unit, tmp_path):
    table = replace(_table(), length_unit=unit)
    for fmt, ext in (("json", ".json"), ("yaml", ".yaml"), ("csv", ".csv")):
        (tmp_path / f"t{ext}").write_text(registry.export(table, fmt), encoding="utf-8")
        assert poe2dh.load(str(tmp_path / f"t{ext}")).model.length_unit == unit, fmt
    from poe2dh.conversion.standard import dh_to_poe
    from poe2dh.formats.poe_matrix import matrix_text

    (tmp_path / "m.txt").write_text(matrix_text(dh_to_poe(table), "base"), encoding="utf-8")
    assert poe2dh.load(str(tmp_path / "m.txt")).model.length_unit == unit


#: Hostile strings that are plain text under the unit rule (the writers escape their '--', '-' and '^^').
PLAIN_UNITS = ("a--b", "ab-", "a^^Mb")


@pytest.mark.parametrize("unit", [v for v in HOSTILE.values()] + ["x" * 33, " m", "m ", "m_s", ""])
def test_units_that_are_not_units_are_refused_where_they_are_built(unit):
    if unit == "" or unit in PLAIN_UNITS:
        assert replace(_table(), length_unit=unit).length_unit == unit
        return
    with pytest.raises(poe2dh.InputError, match="length unit"):
        replace(_table(), length_unit=unit)
    with pytest.raises(poe2dh.InputError, match="length unit"):
        replace(poe2dh.load(str(SCARA)).model, length_unit=unit)


@pytest.mark.parametrize("decl", ['encoding="ISO-8859-1"', "encoding='us-ascii'", 'encoding="UTF-8"', "encoding='utf8'"])
def test_declarations_the_bytes_agree_with_are_read(decl, tmp_path):
    """ASCII text declared ISO-8859-1 or US-ASCII reads the same in both: accepted, as UTF-8 declared any way."""
    text = SCARA.read_text(encoding="utf-8")
    text = f'<?xml version="1.0" {decl}?>\n' + re.sub(r"<\?xml[^>]*\?>\s*", "", text)
    assert text.isascii()
    (tmp_path / "r.urdf").write_text(text, encoding="utf-8")
    assert poe2dh.load(str(tmp_path / "r.urdf")).model.n == 4


# --------------------------------------------------------------------------- the library


def _misuse():
    from poe2dh.core import dh as D, poe as P

    src = poe2dh.load(str(SCARA))
    tw = np.array([[0, 0, 1, 0, 0, 0.0]])
    rows = np.zeros((1, 4))
    return {
        "POEModel(complex twists)": lambda: poe2dh.POEModel(tw + 0j, np.eye(4), "R"),
        "POEModel(string in twist)": lambda: poe2dh.POEModel([[0, 0, 1, 0, 0, "0"]], np.eye(4), "R"),
        "POEModel(bool in twist)": lambda: poe2dh.POEModel([[0, 0, True, 0, 0, 0]], np.eye(4), "R"),
        "POEModel(bool array)": lambda: poe2dh.POEModel(np.array([[0, 0, 1, 0, 0, 0]], dtype=bool), np.eye(4), "R"),
        "POEModel(None in twist)": lambda: poe2dh.POEModel([[0, 0, 1, 0, 0, None]], np.eye(4), "R"),
        "POEModel(complex M)": lambda: poe2dh.POEModel(tw, np.eye(4) + 0j, "R"),
        "DHModel(string row)": lambda: poe2dh.DHModel(np.zeros(4), [["0", 0, 0, 0]], np.zeros(2), "R"),
        "DHModel(bool row)": lambda: poe2dh.DHModel(np.zeros(4), [[False, 0, 0, 0]], np.zeros(2), "R"),
        "DHModel(complex base)": lambda: poe2dh.DHModel(np.zeros(4) + 0j, rows, np.zeros(2), "R"),
        "DHModel(unit with LF)": lambda: poe2dh.DHModel(np.zeros(4), rows, np.zeros(2), "R", length_unit="m\nx"),
        "poe.fk(complex q)": lambda: P.fk(src.model, np.zeros(4) + 0j),
        "dh.fk(bool q)": lambda: D.fk(poe2dh.convert(src).dh, [True, False, True, False]),
        "verify(seed=-1)": lambda: poe2dh.verify(str(SCARA), seed=-1),
        "verify(seed='x')": lambda: poe2dh.verify(str(SCARA), seed="x"),
        "verify(seed=1.5)": lambda: poe2dh.verify(str(SCARA), seed=1.5),
        "verify(samples=True)": lambda: poe2dh.verify(str(SCARA), samples=True),
        "verify(samples=0)": lambda: poe2dh.verify(str(SCARA), samples=0),
        "verify(tolerance='1')": lambda: poe2dh.verify(str(SCARA), tolerance="1"),
        "verify(bogus=1)": lambda: poe2dh.verify(str(SCARA), bogus=1),
        "load(types=[...])": lambda: poe2dh.load(str(SCARA), types=["R"]),
        "load(unit=1)": lambda: poe2dh.load(str(SCARA), unit=1),
        "load(base=1)": lambda: poe2dh.load(str(SCARA), base=1),
        "load(packages=[])": lambda: poe2dh.load(str(SCARA), packages=[]),
        "load(trust_xacro='no')": lambda: poe2dh.load(str(SCARA), trust_xacro="no"),
        "export(angles='grad')": lambda: poe2dh.export(src, "json", angles="grad"),
        "export(angles=, angle_unit= differ)": lambda: poe2dh.export(src, "json", angles="deg", angle_unit="rad"),
        "export(length_unit='furlong')": lambda: poe2dh.export(src, "json", length_unit="furlong"),
        "export(length_unit=3)": lambda: poe2dh.export(src, "json", length_unit=3),
        "export(limits=[])": lambda: poe2dh.export(src, "urdf", limits=[]),
    }


def test_library_misuse_raises_the_package_errors():
    import warnings

    wrong = {}
    for name, call in _misuse().items():
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error")  # a ComplexWarning is not an answer
                call()
            wrong[name] = "no error"
        except poe2dh.Poe2dhError:
            pass
        except Exception as e:  # noqa: BLE001 (the point of the test)
            wrong[name] = f"{type(e).__name__}: {e}"
    assert not wrong, wrong


def test_export_takes_the_command_lines_options(capsys):
    """export(angles=, length_unit=, precision=, convention=) writes what convert --angles ... writes."""
    from test_hostile import run_main

    src = poe2dh.load(str(SCARA))
    text = poe2dh.export(src, "json", convention="modified", angles="deg", length_unit="mm", precision=9)
    rc, out, err = run_main(["convert", SCARA, "--format", "json", "--convention", "modified", "--angles", "deg",
                             "--length-unit", "mm", "--precision", "9"], capsys)
    assert rc == 0 and out == text
    doc = json.loads(text)
    assert (doc["angle_unit"], doc["length_unit"], doc["convention"]) == ("deg", "mm", "modified")
    assert poe2dh.export(src, "json", angle_unit="deg") == poe2dh.export(src, "json", angles="deg")
