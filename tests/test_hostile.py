"""Hostile and broken input: clear errors, nothing leaked, nothing lost.

* Every file in tests/data/bad/ (see its README.md) goes through the CLI in a
  process of its own, ``poe2dh convert FILE -o OUT`` and ``poe2dh verify FILE``: exit 2,
  exactly one line ``poe2dh: error: ...`` on stderr naming the file, no
  traceback, no control characters, nothing on stdout, no output file and no
  temporary file left, and never the text of tests/data/secret_for_xxe.txt,
  which the external-entity files point at.  The processes run in parallel
  (one per file and command) from a session fixture, each forked from a warmed-up
  interpreter (tests/_forkserver.py) with its own folder, memory limit and streams.
* What lxml (yourdfpy's parser), ElementTree (the loader's structure pass) and
  Pinocchio (urdfdom + tinyxml2) do with entity files by default, recorded as
  tests: the reason the DOCTYPE guard must run before any of them.
* The size limit (inputs.MAX_BYTES), special files (FIFO, /dev/zero),
  missing/directory/unreadable paths, bad CLI options, output-file safety
  (-o is never an input, --force, atomic write).
* Fuzz: the URDF loader over mutated valid URDFs (only Poe2dhError may
  escape), and the converter at extreme scales and near-degenerate geometry
  (FK within poe2dh.error_bound, never NaN/inf, or a Poe2dhError).
"""

from __future__ import annotations

import atexit
import errno
import json
import math
import os
import re
import resource
import shutil
import stat
import subprocess
import sys
import tempfile
import threading
import time
import unicodedata
import warnings
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import poe2dh
from poe2dh import cli
from poe2dh.textio import files as inputs
from poe2dh.core import dh as dh_mod
from poe2dh.core import poe as poe_mod
from poe2dh.errors import Poe2dhError

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "robots"
DATA = Path(__file__).resolve().parent / "data"
BAD = DATA / "bad"
SECRET_FILE = DATA / "secret_for_xxe.txt"
#: The canary: this token must never appear in any output of poe2dh.
SECRET = SECRET_FILE.read_text(encoding="utf-8").split(":")[0].strip()
CORPUS = sorted(p.name for p in BAD.iterdir() if p.is_file() and p.name != "README.md")
MEASUREMENTS = sorted(p.name for p in (BAD / "measurements").iterdir() if p.is_file())
ENTITY_FILES = [n for n in CORPUS if "entity" in n or "dtd" in n]
#: Files that could exhaust memory if a guard failed: never loaded in the pytest process itself.
BOMBS = {n for n in CORPUS if "bomb" in n}

CLI = [sys.executable, "-m", "poe2dh.cli"]
ENV = {k: v for k, v in os.environ.items() if k != "POE2DH_DEBUG"}
ENV.update(OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")  # many short processes: no thread pools


# --------------------------------------------------------------------------- helpers


def _limit_memory():
    """A hostile file must not be able to take the machine down if a guard fails: 768 MiB of address space
    (poe2dh with numpy, yourdfpy and Pinocchio loaded needs about 500)."""
    resource.setrlimit(resource.RLIMIT_AS, (768 << 20, 768 << 20))


def run_cli(args, cwd=None, timeout=60, preexec_fn=None):
    """poe2dh in a subprocess -> (rc, stdout, stderr, seconds); rc None if it timed out."""
    t0 = time.perf_counter()
    try:
        p = subprocess.run(CLI + [str(a) for a in args], capture_output=True, cwd=cwd, env=ENV,
                           timeout=timeout, preexec_fn=preexec_fn)
    except subprocess.TimeoutExpired as e:
        return None, (e.stdout or b"").decode("utf-8", "replace"), (e.stderr or b"").decode("utf-8", "replace"), \
            time.perf_counter() - t0
    return (p.returncode, p.stdout.decode("utf-8", "replace"), p.stderr.decode("utf-8", "replace"),
            time.perf_counter() - t0)


class _ForkServers:
    """A few tests/_forkserver.py processes (one per corpus thread), started on first use, stopped at exit."""

    def __init__(self):
        import queue

        self.idle, self.all, self.lock = queue.Queue(), [], threading.Lock()

    def _start(self):
        p = subprocess.Popen([sys.executable, str(Path(__file__).with_name("_forkserver.py"))], stdin=subprocess.PIPE,
                             stdout=subprocess.PIPE, env=ENV, text=True, cwd=str(BAD))
        with self.lock:
            self.all.append(p)
        return p

    def run(self, job: dict) -> dict:
        try:
            p = self.idle.get_nowait()
        except Exception:
            p = self._start()
        try:
            p.stdin.write(json.dumps(job) + "\n")
            p.stdin.flush()
            reply = json.loads(p.stdout.readline())
        finally:
            self.idle.put(p)
        return reply

    def stop(self):
        for p in self.all:
            p.stdin.close()
            p.wait(10)


FORK_SERVERS = _ForkServers()
atexit.register(FORK_SERVERS.stop)


def forked_cli(args, cwd=None, timeout=60, memory_mib=768):
    """poe2dh ARGS in a process of its own, forked from a warmed interpreter (tests/_forkserver.py) ->
    (rc, stdout, stderr, seconds) as run_cli gives them; rc None if it timed out.  For the corpora: the
    same isolation (own process, cwd, memory limit, stdin, stdout, stderr) without ~0.3 s of imports each."""
    with tempfile.TemporaryDirectory(prefix="poe2dh-corpus-") as d:
        job = dict(args=[str(a) for a in args], cwd=str(cwd) if cwd else None, stdout=f"{d}/out", stderr=f"{d}/err",
                   timeout=timeout, memory_mib=memory_mib)
        reply = FORK_SERVERS.run(job)
        read = (lambda f: Path(f).read_bytes().decode("utf-8", "replace") if os.path.exists(f) else "")
        return reply["rc"], read(job["stdout"]), read(job["stderr"]), reply["seconds"]


def run_main(argv, capsys):
    """poe2dh.cli.main in-process -> (rc, stdout, stderr); argparse's SystemExit becomes rc."""
    capsys.readouterr()
    try:
        rc = cli.main([str(a) for a in argv])
    except SystemExit as e:
        rc = e.code
    out, err = capsys.readouterr()
    return rc, out, err


def control_chars(text: str) -> list[str]:
    """Control, line- and paragraph-separator characters in text (the line itself, without its newline)."""
    return [repr(c) for c in text if unicodedata.category(c) in ("Cc", "Zl", "Zp")]


def one_line_error_problems(rc, out, err, expect_in_line=(), rc_expected=2, stdout_empty=True) -> list[str]:
    """What is wrong with a run that should be a clean refusal (empty list: nothing)."""
    problems = []
    if rc != rc_expected:
        problems.append(f"exit status {rc}, expected {rc_expected}")
    if "Traceback" in err or "Traceback" in out:
        problems.append("a traceback was printed")
    lines = err.splitlines()
    if len(lines) != 1:
        problems.append(f"{len(lines)} lines on stderr, expected exactly 1")
    line = lines[0] if lines else ""
    if not re.match(r"poe2dh( \w+)?: error: ", line):
        problems.append("stderr does not start with 'poe2dh: error: '")
    for s in expect_in_line:
        if s not in line:
            problems.append(f"message does not contain {s!r}")
    bad = control_chars(line)
    if bad:
        problems.append(f"message holds control characters {bad[:5]}")
    if stdout_empty and out:
        problems.append(f"stdout is not empty: {out[:120]!r}")
    if SECRET in out or SECRET in err:
        problems.append("the XXE canary leaked into the output")
    return problems


def report(problems, out, err) -> str:
    return "; ".join(problems) + f"\n--- stderr:\n{err[:2000]}\n--- stdout:\n{out[:500]}"


# --------------------------------------------------------------------------- the corpus, a process per case


@dataclass
class Run:
    command: str
    name: str
    rc: int | None
    out: str
    err: str
    seconds: float
    output_exists: bool
    output_text: str
    leftovers: list


def _run_corpus_file(base: Path, command: str, name: str) -> Run:
    folder = base / f"{command}-{name.replace('/', '-')}"
    folder.mkdir()
    out_file = folder / "table.out"
    if command == "convert":
        args = ["convert", BAD / name, "-o", out_file]
    elif command == "verify":
        args = ["verify", BAD / name, "--samples", "20"]
    else:  # calibrate: a measurement CSV for the 4-joint SCARA
        args = ["calibrate", ROBOTS / "scara.urdf", "--measurements", BAD / name, "-o", out_file]
    # cwd=BAD: if a guard failed, the relative SYSTEM ids ("../secret_for_xxe.txt") would
    # resolve to the canary from the document's folder and from the working directory alike.
    rc, out, err, secs = forked_cli(args, cwd=BAD, timeout=60)
    exists = out_file.exists()
    text = out_file.read_text(encoding="utf-8", errors="replace") if exists else ""
    leftovers = sorted(p.name for p in folder.iterdir() if p.name != "table.out")
    return Run(command, name, rc, out, err, secs, exists, text, leftovers)


def run_parallel(fn, jobs) -> list:
    """fn over jobs in parallel threads (each job one CLI process): a few more than the cores, at most 8."""
    with ThreadPoolExecutor(max_workers=max(2, min(8, (os.cpu_count() or 2) + 1))) as ex:
        return list(ex.map(fn, jobs))


def readme_listing(folder: Path) -> set:
    """The file names a corpus folder's README.md lists, one table row each: | `name` | ..."""
    return set(re.findall(r"^\| `([^`]+)` \|", (folder / "README.md").read_text(encoding="utf-8"), flags=re.M))


@pytest.fixture(scope="session")
def corpus_runs(tmp_path_factory):
    """{(command, file): Run}: convert for every corpus file, verify for the bombs, calibrate for every
    measurement CSV; parallel processes (one per run, forked_cli), each limited to 768 MiB and 60 s."""
    base = tmp_path_factory.mktemp("corpus")
    jobs = ([("convert", n) for n in CORPUS] + [("verify", n) for n in sorted(BOMBS)]
            + [("calibrate", f"measurements/{n}") for n in MEASUREMENTS])
    runs = run_parallel(lambda job: _run_corpus_file(base, *job), jobs)
    return {(r.command, r.name): r for r in runs}


def test_corpus_is_big_enough_and_documented():
    assert len(CORPUS) >= 40
    listed = readme_listing(BAD)
    files = set(CORPUS) | {f"measurements/{n}" for n in MEASUREMENTS}
    assert listed == files, (f"README.md lists {sorted(listed - files)} that do not exist and "
                             f"misses {sorted(files - listed)}")
    for prefix in ("urdf_", "xacro_", "poe_", "poe_json_", "dh_json_", "dh_csv_", "dh_yaml_", "poe_yaml_"):
        assert sum(n.startswith(prefix) for n in CORPUS) >= 3, prefix
    forms = " ".join(CORPUS)
    assert "poe_json_tool_form" in forms and "poe_json_local" in forms, "all three POE JSON forms"
    assert "dh_json_modified" in forms, "both D-H conventions"
    assert len(MEASUREMENTS) >= 10


@pytest.mark.parametrize("name", CORPUS)
def test_corpus_convert_refused(corpus_runs, name):
    """convert FILE -o OUT: exit 2, one line naming the file, no traceback, no output or temporary file."""
    r = corpus_runs[("convert", name)]
    problems = one_line_error_problems(r.rc, r.out, r.err, expect_in_line=[str(BAD / name)])
    if r.output_exists:
        problems.append("the output file was written")
    if SECRET in r.output_text:
        problems.append("the XXE canary is in the output file")
    if r.leftovers:
        problems.append(f"files left in the output folder: {r.leftovers}")
    assert not problems, report(problems, r.out, r.err)


@pytest.mark.parametrize("name", CORPUS)
def test_corpus_verify_refused(corpus_runs, capsys, monkeypatch, name):
    """verify FILE: exit 2, one line naming the file, no traceback, nothing on stdout (in-process, through
    poe2dh.cli.main, to keep the run short; the bombs in a memory-limited subprocess)."""
    if name in BOMBS:
        r = corpus_runs[("verify", name)]
        rc, out, err = r.rc, r.out, r.err
    else:
        monkeypatch.chdir(BAD)
        rc, out, err = run_main(["verify", BAD / name, "--samples", "20"], capsys)
    problems = one_line_error_problems(rc, out, err, expect_in_line=[str(BAD / name)])
    assert not problems, report(problems, out, err)


@pytest.mark.parametrize("name", MEASUREMENTS)
def test_corpus_measurements_refused(corpus_runs, name):
    """calibrate robots/scara.urdf --measurements FILE -o OUT: refused like any other bad input."""
    r = corpus_runs[("calibrate", f"measurements/{name}")]
    problems = one_line_error_problems(r.rc, r.out, r.err, expect_in_line=[str(BAD / "measurements" / name)])
    if r.output_exists or r.leftovers:
        problems.append(f"output written or left behind: {r.output_exists}, {r.leftovers}")
    assert not problems, report(problems, r.out, r.err)


@pytest.mark.parametrize("name", [n for n in CORPUS if n.startswith("dh_json_")])
def test_corpus_dh2poe_refused(capsys, name):
    # dh2poe reads D-H JSON only (CSV/YAML tables go through convert/compare).
    """dh2poe TABLE (in-process): the D-H JSON files are refused by that command too."""
    rc, out, err = run_main(["dh2poe", BAD / name], capsys)
    problems = one_line_error_problems(rc, out, err, expect_in_line=[str(BAD / name)])
    assert not problems, report(problems, out, err)


# --------------------------------------------------------------------------- entities


@pytest.mark.parametrize("name", ENTITY_FILES)
def test_entity_files_are_refused_by_the_guard(corpus_runs, name):
    """Refused *because of* the DOCTYPE (not by a later parse error), the canary never printed."""
    r = corpus_runs[("convert", name)]
    assert SECRET not in r.out + r.err + r.output_text
    assert r.rc == 2
    assert re.search(r"DOCTYPE|entit|DTD", r.err, flags=re.I), r.err


def test_canary_file_is_what_the_entity_files_point_at():
    text = (BAD / "urdf_external_entity.urdf").read_text(encoding="utf-8")
    assert '"../secret_for_xxe.txt"' in text
    assert SECRET.startswith("POE2DH-SECRET-") and SECRET in SECRET_FILE.read_text(encoding="utf-8")


@pytest.mark.parametrize("name", ["urdf_external_entity.urdf", "urdf_external_entity_in_attribute.urdf",
                                  "urdf_parameter_entity.urdf", "urdf_external_dtd.urdf",
                                  "urdf_external_dtd_after_long_comment.urdf", "xacro_entity.xacro",
                                  "xacro_include_external_entity.xacro"])
@pytest.mark.parametrize("extra", [["--format", "json"], ["--verify", "--samples", "5"]])
def test_canary_never_in_stdout(name, extra):
    """Output to stdout (no -o), JSON or with verification: the canary never appears, and the file is refused."""
    rc, out, err, _ = run_cli(["convert", BAD / name] + extra, cwd=BAD)
    assert SECRET not in out and SECRET not in err
    assert rc == 2 and out == "", f"rc={rc}\n{err}\n{out[:300]}"


def test_entity_bomb_refused_quickly():
    """The billion-laughs file: refused in well under 2 s, in-process and through the CLI."""
    from poe2dh.formats.urdf.reader import load_chain

    t0 = time.perf_counter()
    with pytest.raises(Poe2dhError, match="DOCTYPE"):
        load_chain(str(BAD / "urdf_entity_bomb.urdf"))
    assert time.perf_counter() - t0 < 0.5
    rc, out, err, secs = run_cli(["convert", BAD / "urdf_entity_bomb.urdf"], timeout=30)
    assert rc == 2 and secs < 2.0, (rc, secs, err)
    assert "lol" not in err


def test_guard_runs_before_yourdfpy_and_pinocchio(monkeypatch):
    """No XML parser other than the guard touches an entity file: yourdfpy/lxml and Pinocchio are never called."""
    import lxml.etree
    import pinocchio
    import yourdfpy

    def boom(*a, **k):
        raise AssertionError("a parser ran on an entity file")

    monkeypatch.setattr(yourdfpy.URDF, "load", boom)
    monkeypatch.setattr(lxml.etree, "parse", boom)
    monkeypatch.setattr(lxml.etree, "fromstring", boom)
    monkeypatch.setattr(pinocchio, "buildModelFromXML", boom)
    monkeypatch.setattr(pinocchio, "buildModelFromUrdf", boom)
    from poe2dh.formats.urdf.reader import load_chain

    for name in ENTITY_FILES:
        if name.endswith(".urdf"):
            with pytest.raises(Poe2dhError):
                load_chain(str(BAD / name))


# What the parsers do by default with these files (lxml 6.0/libxml2, expat 2.5,
# Pinocchio 3/4 with urdfdom + tinyxml2), recorded so that the guard's necessity
# is documented and a change in a dependency shows up here:
#
# * lxml's default XMLParser (what yourdfpy uses): expands internal entities;
#   since lxml 5.0 it no longer resolves external ones ("Entity 'secret' not
#   defined"), but with resolve_entities=True - the default before lxml 5.0,
#   which yourdfpy does not pin against - it reads the local file into the
#   tree.  libxml2 >= 2.11 stops the billion-laughs bomb with its amplification
#   limit.  When lxml fails, yourdfpy retries with iterparse(recover=True) and
#   *succeeds*, printing to stderr: the external entity is silently dropped.
# * ElementTree (expat, the loader's structure pass): expands internal
#   entities, raises on an external one, expat >= 2.4 stops the bomb.
# * Pinocchio (urdfdom, tinyxml2): ignores the DOCTYPE and never expands any
#   entity: '&h;' stays literal (so a URDF using an internal entity in a
#   number fails to parse) and the external entity is never read.  So lxml
#   and Pinocchio would read an entity URDF differently: one more reason to
#   refuse them outright.


def test_lxml_default_expands_internal_entities():
    from lxml import etree

    root = etree.parse(str(BAD / "urdf_internal_entity.urdf"), etree.XMLParser(remove_blank_text=True)).getroot()
    assert root.find("joint/origin").get("xyz") == "0 0 0.25"


def test_lxml_external_entities_default_and_legacy_default():
    from lxml import etree

    path = str(BAD / "urdf_external_entity.urdf")
    try:
        root = etree.parse(path, etree.XMLParser()).getroot()
        default_text = root.findtext("gazebo") or ""
    except etree.XMLSyntaxError as e:  # lxml >= 5: external entities are not resolved by default
        default_text = str(e)
    assert SECRET not in default_text
    # The pre-5.0 default: the external entity *is* read from the local file.
    root = etree.parse(path, etree.XMLParser(resolve_entities=True)).getroot()
    assert SECRET in root.findtext("gazebo")


def test_lxml_stops_the_bomb_with_its_amplification_limit():
    from lxml import etree

    t0 = time.perf_counter()
    with pytest.raises(etree.XMLSyntaxError):
        etree.parse(str(BAD / "urdf_entity_bomb.urdf"), etree.XMLParser())
    assert time.perf_counter() - t0 < 2


def test_yourdfpy_falls_back_to_recover_mode_on_an_external_entity(caplog):
    import logging

    import yourdfpy

    with caplog.at_level(logging.ERROR, logger="yourdfpy"):
        u = yourdfpy.URDF.load(str(BAD / "urdf_external_entity.urdf"), build_scene_graph=False, load_meshes=False)
    assert [j.name for j in u.robot.joints] == ["joint1", "joint2"]  # accepted, the entity silently dropped
    assert "different parsing approach" in caplog.text  # logged at ERROR (stderr without a logging config)
    assert SECRET not in caplog.text


def test_elementtree_expands_internal_and_refuses_external_entities():
    import xml.etree.ElementTree as ET

    root = ET.fromstring((BAD / "urdf_internal_entity.urdf").read_text(encoding="utf-8"))
    assert root.find("joint/origin").get("xyz") == "0 0 0.25"
    with pytest.raises(ET.ParseError):
        ET.fromstring((BAD / "urdf_external_entity.urdf").read_text(encoding="utf-8"))
    with pytest.raises(ET.ParseError):
        ET.fromstring((BAD / "urdf_entity_bomb.urdf").read_text(encoding="utf-8"))


def test_pinocchio_ignores_doctype_and_never_expands_entities():
    import pinocchio as pin

    # External entity (in <gazebo> text): parsed, the entity is never read.
    m = pin.buildModelFromXML((BAD / "urdf_external_entity.urdf").read_text(encoding="utf-8"))
    assert list(m.names)[1:] == ["joint1", "joint2"]
    # Bomb: parsed in no time, no expansion (the robot name is the literal '&lol9;').
    t0 = time.perf_counter()
    m = pin.buildModelFromXML((BAD / "urdf_entity_bomb.urdf").read_text(encoding="utf-8"))
    assert time.perf_counter() - t0 < 1 and m.nq == 2
    # Internal entity in a number: '&h;' stays literal and the file does not parse,
    # while lxml reads 0.25 (see above): the two readers disagree.
    with pytest.raises(ValueError):
        pin.buildModelFromXML((BAD / "urdf_internal_entity.urdf").read_text(encoding="utf-8"))


# --------------------------------------------------------------------------- size limit, special files, paths


VALID_DH_JSON = {
    "schema": "poe2dh/general-dh/v1", "robot": "two", "base_link": "base", "tip_link": "tool",
    "convention": "standard", "length_unit": "m", "angle_unit": "rad",
    "base": {"theta": 0.0, "d": 0.1, "alpha": 0.0, "a": 0.0},
    "joints": [{"name": "j1", "type": "revolute", "pitch": 0.0, "scale": 1.0, "theta": 0.0, "d": 0.0, "alpha": 0.0, "a": 0.3},
               {"name": "j2", "type": "revolute", "pitch": 0.0, "scale": 1.0, "theta": 0.0, "d": 0.0, "alpha": 0.0, "a": 0.2}],
    "tool": {"theta": 0.0, "d": 0.0},
}


def _padded(ext: str, size: int) -> bytes:
    """A valid model file of exactly size bytes, padded with whitespace comments (each < 1 MiB)."""
    if ext in (".urdf", ".xacro"):
        head = (ROBOTS / "scara.urdf").read_bytes().replace(b"<robot", b"<!--PAD-->\n<robot", 1)
        pad_comment = lambda k: b"<!--" + b" " * (k - 8) + b"-->\n"  # noqa: E731
        marker = b"<!--PAD-->\n"
    elif ext == ".txt":
        head = b"#PAD\n" + (ROBOTS / "puma560_nominal_poe.txt").read_bytes()
        pad_comment = lambda k: b"#" + b" " * (k - 2) + b"\n"  # noqa: E731
        marker = b"#PAD\n"
    else:  # .json: whitespace is legal anywhere between tokens
        head = b"{\n#PAD\n" + json.dumps(VALID_DH_JSON, indent=1).encode()[1:]
        pad_comment = lambda k: b" " * (k - 1) + b"\n"  # noqa: E731
        marker = b"#PAD\n"
    need = size - (len(head) - len(marker))
    chunks = []
    while need > 0:
        k = min(need, 1 << 20)
        if need - k and need - k < 16:
            k -= 16
        chunks.append(pad_comment(k))
        need -= k
    data = head.replace(marker, b"".join(chunks), 1)
    assert len(data) == size
    return data


@pytest.mark.parametrize("ext", [".urdf", ".xacro", ".txt", ".json"])
def test_file_just_over_the_size_limit_is_refused_unparsed(tmp_path, capsys, ext):
    """MAX_BYTES + 1 bytes of an otherwise valid file: refused, naming the limit, fast (no parse)."""
    path = tmp_path / f"big{ext}"
    path.write_bytes(_padded(ext, inputs.MAX_BYTES + 1))
    t0 = time.perf_counter()
    rc, out, err = run_main(["convert", path, "-o", tmp_path / "out.txt"], capsys)
    secs = time.perf_counter() - t0
    problems = one_line_error_problems(rc, out, err, expect_in_line=[str(path)])
    if str(inputs.MAX_BYTES) not in err and "16 MiB" not in err:
        problems.append("the message does not name the limit")
    if secs > 1.0:
        problems.append(f"took {secs:.2f} s: was it parsed?")
    assert not problems, report(problems, out, err)
    assert not (tmp_path / "out.txt").exists()


def test_file_over_the_size_limit_through_the_cli(tmp_path):
    path = tmp_path / "big.urdf"
    path.write_bytes(_padded(".urdf", inputs.MAX_BYTES + 1))
    rc, out, err, secs = run_cli(["convert", path, "-o", tmp_path / "out.txt"])
    problems = one_line_error_problems(rc, out, err, expect_in_line=[str(path), str(inputs.MAX_BYTES)])
    assert not problems, report(problems, out, err)
    assert secs < 2.0


def test_file_of_exactly_the_size_limit_is_accepted(tmp_path, capsys):
    path = tmp_path / "limit.urdf"
    path.write_bytes(_padded(".urdf", inputs.MAX_BYTES))
    rc, out, err = run_main(["convert", path], capsys)
    assert rc == 0, err
    assert "scara" in out


def test_xacro_include_over_the_size_limit_is_refused(tmp_path, capsys):
    """An included file is a file too: the limit applies to what xacro reads."""
    (tmp_path / "big.urdf").write_bytes(_padded(".urdf", inputs.MAX_BYTES + 1)
                                        .replace(b'<robot name="scara">', b'<robot name="scara" '
                                                 b'xmlns:xacro="http://www.ros.org/wiki/xacro">'))
    top = tmp_path / "top.xacro"
    top.write_text('<?xml version="1.0"?>\n<robot name="top" xmlns:xacro="http://www.ros.org/wiki/xacro">\n'
                   '  <xacro:include filename="big.urdf"/>\n</robot>\n', encoding="utf-8")
    rc, out, err = run_main(["convert", top], capsys)
    problems = one_line_error_problems(rc, out, err, expect_in_line=[str(top)])
    assert not problems, report(problems, out, err)


def test_huge_text_node_below_the_limit_gives_no_stray_output(tmp_path):
    """An 11 MB text node (under 16 MiB, over libxml2's 10 MB node limit): converted or refused, but every
    stderr line is poe2dh's own (lxml's error and yourdfpy's 'Using different parsing approach.' must not leak)."""
    text = (ROBOTS / "scara.urdf").read_text(encoding="utf-8").replace(
        '<robot name="scara">', '<robot name="scara">\n  <gazebo>' + "x" * 11_000_000 + "</gazebo>", 1)
    path = tmp_path / "bignode.urdf"
    path.write_text(text, encoding="utf-8")
    rc, out, err, _ = run_cli(["convert", path, "-o", tmp_path / "out.txt"])
    assert rc in (0, 2), err
    stray = [ln for ln in err.splitlines() if not ln.startswith("poe2dh")]
    assert not stray, f"stray stderr lines: {stray}"
    if rc == 2:
        assert not one_line_error_problems(rc, out, err, expect_in_line=[str(path)])


def test_error_messages_quote_a_bounded_excerpt(tmp_path, capsys):
    """A 1 MB garbage attribute: one line, and not a 1 MB one."""
    text = (ROBOTS / "scara.urdf").read_text(encoding="utf-8").replace('<axis xyz="0 0 1"/>', '<axis xyz="0 0 ' + "9x" * 500_000 + '"/>', 1)
    path = tmp_path / "longattr.urdf"
    path.write_text(text, encoding="utf-8")
    rc, out, err = run_main(["convert", path], capsys)
    assert not one_line_error_problems(rc, out, err, expect_in_line=[str(path)]), err[:300]
    assert len(err) < 2000, f"the message is {len(err)} characters long"


@pytest.mark.parametrize("ext", [".urdf", ".xacro", ".txt", ".csv", ".json"])
def test_missing_and_directory_paths(tmp_path, capsys, ext):
    missing = tmp_path / f"missing{ext}"
    folder = tmp_path / f"folder{ext}"
    folder.mkdir()
    for path in (missing, folder, tmp_path / f"missing_dir/robot{ext}"):
        for cmd in (["convert", path, "-o", tmp_path / "out.txt"], ["verify", path]):
            rc, out, err = run_main(cmd, capsys)
            problems = one_line_error_problems(rc, out, err, expect_in_line=[str(path)])
            assert not problems, report(problems, out, err)
    assert not (tmp_path / "out.txt").exists()


def test_missing_path_through_the_cli(tmp_path):
    path = tmp_path / "nope.urdf"
    rc, out, err, _ = run_cli(["convert", path])
    assert not one_line_error_problems(rc, out, err, expect_in_line=[str(path)]), err


def test_dh2poe_missing_and_directory(tmp_path, capsys):
    for path in (tmp_path / "missing.json", tmp_path):
        rc, out, err = run_main(["dh2poe", path], capsys)
        assert not one_line_error_problems(rc, out, err, expect_in_line=[str(path)]), err


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads a chmod-000 file anyway")
@pytest.mark.parametrize("ext", [".urdf", ".txt", ".json"])
def test_unreadable_file(tmp_path, capsys, ext):
    src = {".urdf": ROBOTS / "scara.urdf", ".txt": ROBOTS / "puma560_nominal_poe.txt",
           ".json": None}[ext]
    path = tmp_path / f"locked{ext}"
    if src is None:
        path.write_text(json.dumps(VALID_DH_JSON), encoding="utf-8")
    else:
        shutil.copy(src, path)
    path.chmod(0)
    try:
        rc, out, err = run_main(["convert", path], capsys)
    finally:
        path.chmod(stat.S_IRUSR | stat.S_IWUSR)
    assert not one_line_error_problems(rc, out, err, expect_in_line=[str(path)]), err


@pytest.mark.parametrize("ext", [".urdf", ".txt"])
def test_fifo_is_refused_not_waited_on(tmp_path, ext):
    """A named pipe has no end: reading it would block forever.  Refused (not a regular file), promptly."""
    path = tmp_path / f"pipe{ext}"
    os.mkfifo(path)
    rc, out, err, secs = run_cli(["convert", path], timeout=3)
    assert rc is not None, f"poe2dh blocked on a FIFO for {secs:.0f} s (killed)"
    assert not one_line_error_problems(rc, out, err, expect_in_line=[str(path)]), err


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="needs /dev/zero")
@pytest.mark.parametrize("ext", [".urdf", ".txt"])
def test_endless_device_is_refused_not_read(tmp_path, ext):
    """A symlink to /dev/zero reports size 0 and never ends: refused without reading it (here under a
    768 MiB address-space limit and a timeout, so a failure cannot exhaust the machine)."""
    path = tmp_path / f"zero{ext}"
    path.symlink_to("/dev/zero")
    rc, out, err, secs = run_cli(["convert", path], timeout=20, preexec_fn=_limit_memory)
    assert rc is not None, "poe2dh kept reading /dev/zero (killed)"
    assert not one_line_error_problems(rc, out, err, expect_in_line=[str(path)]), err


# --------------------------------------------------------------------------- CLI options

UR5E = ROBOTS / "ur5e.urdf"
SCARA = ROBOTS / "scara.urdf"
PUMA_TXT = ROBOTS / "puma560_nominal_poe.txt"

BAD_OPTIONS = [
    (["convert", UR5E, "--samples", "-5"], "--samples"),
    (["convert", UR5E, "--samples", "0", "--verify"], "--samples"),
    (["verify", UR5E, "--samples", "-1"], "--samples"),
    (["verify", UR5E, "--samples", "0"], "--samples"),
    (["verify", UR5E, "--samples", "abc"], "--samples"),
    (["verify", UR5E, "--samples", "1e3"], "--samples"),
    (["convert", UR5E, "--precision", "0"], "--precision"),
    (["convert", UR5E, "--precision", "-3"], "--precision"),
    (["convert", UR5E, "--precision", "2.5"], "--precision"),
    (["verify", UR5E, "--tolerance", "-1"], "--tolerance"),
    (["verify", UR5E, "--tolerance", "0"], "--tolerance"),
    (["verify", UR5E, "--tolerance", "nan"], "--tolerance"),
    (["verify", UR5E, "--tolerance", "inf"], "--tolerance"),
    (["verify", UR5E, "--tolerance", "x"], "--tolerance"),
    (["convert", UR5E, "--verify", "--tolerance", "nan"], "--tolerance"),
    (["convert", UR5E, "--tolerance", "-1"], "--tolerance"),
    (["verify", UR5E, "--seed", "-1"], "--seed"),
    (["convert", UR5E, "--format", "bogus"], "--format"),
    (["verify", UR5E, "--format", "csv"], "--format"),
    (["convert", UR5E, "--convention", "craig"], "--convention"),
    (["convert", UR5E, "--angles", "grad"], "--angles"),
    (["convert", PUMA_TXT, "--types", "RRRRRX"], "--types"),
    (["convert", PUMA_TXT, "--types", "RR-RRR"], "--types"),
    (["convert", PUMA_TXT, "--types", "RRR"], "--types"),
    (["convert", PUMA_TXT, "--types", "RRRRRRR"], "--types"),
    (["convert", UR5E, "--types", "RRRRRR"], "--types"),
    (["convert", UR5E, "--base", "no_such_link"], "no_such_link"),
    (["convert", UR5E, "--tip", "no_such_link"], "no_such_link"),
    (["convert", PUMA_TXT, "--tip", "tool0"], "--base/--tip"),
    (["convert", UR5E, "--package", "nameonly"], "--package"),
    (["dh2poe", BAD.parent / "none.json", "--form", "world"], "--form"),
    (["frobnicate", UR5E], "frobnicate"),
    (["identifiability", SCARA, "--samples", "0"], "--samples"),
    (["identifiability", SCARA, "--samples", "-4"], "--samples"),
    (["simulate", SCARA, "--perturb", "1e-3", "--noise", "1e-5", "--samples", "-1"], "--samples"),
    (["simulate", SCARA, "--perturb", "nan", "--noise", "1e-5"], "--perturb"),
    (["simulate", SCARA, "--perturb", "1e-3", "--noise", "-1"], "--noise"),
    (["simulate", SCARA, "--perturb", "1e-3", "--noise", "1e-5", "--rotation-noise", "inf"], "--rotation-noise"),
    (["compare", SCARA, SCARA, "--samples", "-1"], "--samples"),
    (["compare", SCARA, SCARA, "--tolerance", "nan"], "--tolerance"),
    (["show", SCARA, "--precision", "0"], "--precision"),
    (["plot", SCARA, "-o", "/nonexistent-poe2dh/x.png", "--q", "1", "2"], "--q"),
    (["plot", SCARA, "-o", "/nonexistent-poe2dh/x.png", "--q", "1", "2", "nan", "4"], "--q"),
]


@pytest.mark.parametrize("argv,needle", BAD_OPTIONS, ids=[" ".join(str(a).replace(str(ROBOTS) + "/", "")
                                                                    for a in argv) for argv, _ in BAD_OPTIONS])
def test_bad_options(capsys, argv, needle):
    rc, out, err = run_main(argv, capsys)
    problems = one_line_error_problems(rc, out, err, expect_in_line=[needle])
    assert not problems, report(problems, out, err)


@pytest.mark.parametrize("weight", ["nan", "-1", "0", "inf"])
def test_bad_calibrate_rotation_weight(tmp_path, capsys, weight):
    meas = tmp_path / "meas.csv"
    rc, out, err = run_main(["simulate", SCARA, "--perturb", "1e-3", "--noise", "1e-5", "--samples", "30",
                             "-o", meas], capsys)
    assert rc == 0, err
    rc, out, err = run_main(["calibrate", SCARA, "--measurements", meas, "-o", tmp_path / "cal.json",
                             "--rotation-weight", weight], capsys)
    problems = one_line_error_problems(rc, out, err, expect_in_line=["--rotation-weight"])
    assert not problems, report(problems, out, err)
    assert not (tmp_path / "cal.json").exists()


@pytest.mark.parametrize("argv", [["verify", UR5E, "--samples", "-1"], ["convert", PUMA_TXT, "--types", "RRX"],
                                  ["verify", UR5E, "--seed", "-1"], ["convert", UR5E, "--format", "bogus"]])
def test_bad_options_through_the_cli(argv):
    rc, out, err, _ = run_cli(argv)
    assert not one_line_error_problems(rc, out, err), err


# --------------------------------------------------------------------------- output files


def _copy(tmp_path, src: Path, name=None) -> Path:
    dst = tmp_path / (name or src.name)
    shutil.copy(src, dst)
    return dst


def _dh_table(tmp_path) -> Path:
    path = tmp_path / "table.json"
    rc = subprocess.run(CLI + ["convert", str(UR5E), "--format", "json", "-o", str(path)], env=ENV).returncode
    assert rc == 0
    return path


@pytest.mark.parametrize("force", [[], ["--force"]])
def test_output_never_overwrites_the_input(tmp_path, capsys, monkeypatch, force):
    urdf = _copy(tmp_path, UR5E)
    txt = _copy(tmp_path, PUMA_TXT)
    table = _dh_table(tmp_path)
    (tmp_path / "link.urdf").symlink_to(urdf)
    monkeypatch.chdir(tmp_path)
    cases = [
        (["convert", urdf, "-o", urdf], urdf),
        (["convert", "ur5e.urdf", "-o", "./ur5e.urdf"], urdf),
        (["convert", "ur5e.urdf", "-o", tmp_path / "sub" / ".." / "ur5e.urdf"], urdf),
        (["convert", "link.urdf", "-o", urdf], urdf),
        (["convert", urdf, "-o", "link.urdf"], urdf),
        (["convert", txt, "-o", txt], txt),
        (["convert", table, "--format", "json", "-o", table], table),
        (["dh2poe", table, "-o", table], table),
        (["dh2poe", table, "--format", "json", "-o", "./table.json"], table),
        (["verify", urdf, "--samples", "3"], None),  # verify writes no file at all
    ]
    (tmp_path / "sub").mkdir()
    for argv, protected in cases:
        before = {p: p.read_bytes() for p in (urdf, txt, table)}
        rc, out, err = run_main(argv + (force if protected else []), capsys)
        after = {p: p.read_bytes() for p in (urdf, txt, table)}
        assert after == before, f"{argv}: an input file changed"
        if protected is not None:
            problems = one_line_error_problems(rc, out, err)
            assert not problems, f"{argv}: " + report(problems, out, err)
        assert not [p for p in os.listdir(tmp_path) if p.startswith(".poe2dh-")]


def test_existing_output_needs_force(tmp_path, capsys):
    out_file = tmp_path / "out.txt"
    out_file.write_text("precious\n", encoding="utf-8")
    for argv in (["convert", UR5E, "-o", out_file], ["dh2poe", _dh_table(tmp_path), "-o", out_file]):
        rc, out, err = run_main(argv, capsys)
        problems = one_line_error_problems(rc, out, err, expect_in_line=[str(out_file), "--force"])
        assert not problems, report(problems, out, err)
        assert out_file.read_text(encoding="utf-8") == "precious\n"
    rc, out, err = run_main(["convert", UR5E, "-o", out_file, "--force"], capsys)
    assert rc == 0 and out == "", err
    assert out_file.read_text(encoding="utf-8").startswith("# ur5e: base_link -> tool0")
    assert sorted(os.listdir(tmp_path)) == ["out.txt", "table.json"]


def test_failed_run_leaves_an_existing_output_alone_even_with_force(tmp_path, capsys):
    out_file = tmp_path / "out.txt"
    out_file.write_text("precious\n", encoding="utf-8")
    for bad in ("urdf_cycle.urdf", "poe_nan.txt", "dh_json_nan_literal.json"):
        rc, out, err = run_main(["convert", BAD / bad, "-o", out_file, "--force"], capsys)
        assert rc == 2, err
        assert out_file.read_text(encoding="utf-8") == "precious\n"
    assert os.listdir(tmp_path) == ["out.txt"]


def test_output_into_a_missing_folder(tmp_path, capsys):
    target = tmp_path / "no" / "such" / "folder" / "out.txt"
    rc, out, err = run_main(["convert", UR5E, "-o", target], capsys)
    assert not one_line_error_problems(rc, out, err, expect_in_line=[str(target)]), err
    assert not (tmp_path / "no").exists()


def test_output_is_a_directory(tmp_path, capsys):
    rc, out, err = run_main(["convert", UR5E, "-o", tmp_path, "--force"], capsys)
    assert not one_line_error_problems(rc, out, err, expect_in_line=[str(tmp_path)]), err
    assert os.listdir(tmp_path) == []


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only folder anyway")
def test_output_into_a_read_only_folder(tmp_path, capsys):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        rc, out, err = run_main(["convert", UR5E, "-o", folder / "out.txt"], capsys)
    finally:
        folder.chmod(stat.S_IRWXU)
    assert not one_line_error_problems(rc, out, err, expect_in_line=[str(folder / "out.txt")]), err


def test_failed_verification_writes_no_output(tmp_path):
    out_file = tmp_path / "out.txt"
    rc, out, err, _ = run_cli(["convert", UR5E, "--verify", "--samples", "5", "--tolerance", "1e-300",
                               "-o", out_file])
    assert rc == 1, err
    assert "Traceback" not in err and len(err.splitlines()) == 1
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("existing", [False, True])
def test_write_is_atomic_when_the_rename_fails(tmp_path, capsys, monkeypatch, existing):
    """os.replace fails (disk full, say): no partial file, no temporary file, an existing target untouched
    (the named temporary file of systems without O_TMPFILE: test_hostile4 has the anonymous one)."""
    monkeypatch.delattr(os, "O_TMPFILE", raising=False)
    out_file = tmp_path / "out.txt"
    if existing:
        out_file.write_text("precious\n", encoding="utf-8")
    calls = []
    real_replace = os.replace

    def failing_replace(src, dst, *a, **k):
        calls.append((str(src), str(dst)))
        assert Path(src).exists() and Path(src).stat().st_size > 0  # the text is complete in the temporary file
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "replace", failing_replace)
    rc, out, err = run_main(["convert", UR5E, "-o", out_file] + (["--force"] if existing else []), capsys)
    monkeypatch.setattr(os, "replace", real_replace)
    assert len(calls) == 1, "the output was not written by a rename"
    src, dst = calls[0]
    assert Path(src).parent == tmp_path and Path(src).name.startswith(".poe2dh-"), src
    assert Path(dst) == out_file
    assert rc != 0
    assert "Traceback" not in err and len(err.splitlines()) == 1, err
    assert sorted(os.listdir(tmp_path)) == (["out.txt"] if existing else [])
    if existing:
        assert out_file.read_text(encoding="utf-8") == "precious\n"


def test_write_failure_is_a_clean_error_not_an_internal_one(tmp_path, capsys, monkeypatch):
    """A failing write of -o (disk full) is the user's environment, not a poe2dh bug: exit 2 naming the file,
    not exit 70 'internal error (please report it)'."""
    out_file = tmp_path / "out.txt"
    monkeypatch.delattr(os, "O_TMPFILE", raising=False)
    monkeypatch.setattr(os, "replace", lambda *a, **k: (_ for _ in ()).throw(OSError(errno.ENOSPC, "No space left on device")))
    rc, out, err = run_main(["convert", UR5E, "-o", out_file], capsys)
    problems = one_line_error_problems(rc, out, err, expect_in_line=[str(out_file)])
    assert not problems, report(problems, out, err)


# --------------------------------------------------------------------------- fuzz: the URDF loader

SEEDS = {name: (ROBOTS / name).read_bytes() for name in ("ur5e.urdf", "scara.urdf")}
NUMBER = re.compile(rb"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")
NAME_ATTR = re.compile(rb'(name|link)="([^"]*)"')
TYPE_ATTR = re.compile(rb'type="([^"]*)"')
REPLACEMENTS = [b"nan", b"NaN", b"inf", b"-inf", b"1e308", b"1e400", b"-1e-320", b"0", b"-0", b"abc", b"",
                b"1e999999", b"0x10", b"1_000", b"1,5", b" ", b"1 2", b"\xff", b"&amp;", b"9" * 400]
JOINT_TYPES = [b"fixed", b"floating", b"planar", b"screw", b"continuous", b"prismatic", b"revolute", b"",
               b"REVOLUTE", b"revolute ", b"spherical"]


@st.composite
def mutated_urdf(draw):
    data = bytearray(SEEDS[draw(st.sampled_from(sorted(SEEDS)))])
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["delete", "duplicate", "swap", "number", "rename", "type", "truncate",
                                     "insert"]))
        lines = bytes(data).split(b"\n")
        if kind in ("delete", "duplicate", "swap") and len(lines) > 1:
            i = draw(st.integers(0, len(lines) - 1))
            if kind == "delete":
                del lines[i]
            elif kind == "duplicate":
                lines.insert(i, lines[i])
            else:
                j = draw(st.integers(0, len(lines) - 1))
                lines[i], lines[j] = lines[j], lines[i]
            data = bytearray(b"\n".join(lines))
        elif kind == "number":
            spans = [m.span() for m in NUMBER.finditer(data)]
            if spans:
                a, b = spans[draw(st.integers(0, len(spans) - 1))]
                data[a:b] = draw(st.sampled_from(REPLACEMENTS))
        elif kind == "rename":
            found = list(NAME_ATTR.finditer(data))
            if found:
                m = found[draw(st.integers(0, len(found) - 1))]
                names = [x.group(2) for x in found]
                new = draw(st.one_of(st.sampled_from(names), st.binary(max_size=8),
                                     st.text(max_size=8).map(lambda s: s.encode("utf-8"))))
                data[m.start(2):m.end(2)] = new
        elif kind == "type":
            found = list(TYPE_ATTR.finditer(data))
            if found:
                m = found[draw(st.integers(0, len(found) - 1))]
                new = draw(st.one_of(st.sampled_from(JOINT_TYPES), st.text(max_size=10).map(lambda s: s.encode())))
                data[m.start(1):m.end(1)] = new
        elif kind == "truncate":
            data = data[:draw(st.integers(0, len(data)))]
        else:
            at = draw(st.integers(0, len(data)))
            data[at:at] = draw(st.binary(min_size=1, max_size=16))
    return bytes(data)


def _load_mutated(tmp_path, data):
    from poe2dh.formats.urdf.reader import load_chain

    path = tmp_path / "mutated.urdf"
    path.write_bytes(data)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            load_chain(str(path))
        except Poe2dhError as e:
            return str(path), e
    return str(path), None


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                  HealthCheck.too_slow])
@given(data=mutated_urdf())
def test_fuzz_urdf_loader_raises_only_package_errors(tmp_path, data):
    """Mutated UR5e/SCARA URDFs: load_chain succeeds or raises a Poe2dhError, never anything else."""
    _load_mutated(tmp_path, data)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                  HealthCheck.too_slow])
@given(data=mutated_urdf())
def test_fuzz_urdf_loader_errors_name_the_file(tmp_path, data):
    """...and every such error names the file (the CLI prints it as the one line)."""
    path, err = _load_mutated(tmp_path, data)
    if err is not None:
        msg = str(err)
        assert msg.startswith(path), msg[:300]


# --------------------------------------------------------------------------- fuzz: the converter

TYPES = st.sampled_from(["R", "P", "H"])
MODES = st.sampled_from(["generic", "tilted", "parallel", "antiparallel", "through_origin", "near_origin",
                         "intersecting"])


def _unit(x):
    return x / np.linalg.norm(x)


def _rotate_towards(w, g, angle):
    """w tilted by angle (rad) in a random direction perpendicular to it."""
    perp = _unit(np.cross(w, _unit(g.standard_normal(3))))
    return _unit(math.cos(angle) * w + math.sin(angle) * perp)


def _rotation(g):
    q = _unit(g.standard_normal(4))
    a, b, c, d = q
    return np.array([[a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)],
                     [2 * (b * c + a * d), a * a - b * b + c * c - d * d, 2 * (c * d - a * b)],
                     [2 * (b * d - a * c), 2 * (c * d + a * b), a * a - b * b - c * c + d * d]])


@st.composite
def extreme_chain(draw):
    n = draw(st.integers(1, 8))
    k = draw(st.integers(-6, 6))
    types = draw(st.lists(TYPES, min_size=n, max_size=n))
    modes = draw(st.lists(MODES, min_size=n, max_size=n))
    ms = draw(st.lists(st.integers(1, 15), min_size=n, max_size=n))
    seed = draw(st.integers(0, 2**32 - 1))
    tool_mode = draw(st.sampled_from(["generic", "tilted", "at_origin"]))
    return n, k, tuple(types), tuple(modes), tuple(ms), seed, tool_mode


def build_chain(n, k, types, modes, ms, seed, tool_mode):
    g = np.random.default_rng(seed)
    L = 10.0**k
    twists = []
    w_prev, p_prev = np.array([0.0, 0, 1]), np.zeros(3)
    for t, mode, m in zip(types, modes, ms):
        tiny = 10.0**-m
        w, p = _unit(g.standard_normal(3)), g.standard_normal(3) * L
        if mode == "tilted":
            w, p = _rotate_towards(w_prev, g, tiny), p_prev + g.standard_normal(3) * L
        elif mode == "parallel":
            w, p = w_prev.copy(), p_prev + g.standard_normal(3) * L
        elif mode == "antiparallel":
            w = -w_prev
        elif mode == "through_origin":
            p = np.zeros(3)
        elif mode == "near_origin":
            p = g.standard_normal(3) * L * tiny
        elif mode == "intersecting":
            p = p_prev + tiny * L * g.standard_normal(3)
        s = float(g.uniform(0.5, 2.0))
        if t == "P":
            xi = np.concatenate([np.zeros(3), s * w])
        else:
            h = float(g.uniform(-0.2, 0.2)) * L if t == "H" else 0.0
            if t == "H" and abs(h) < 1e-3 * L:
                h = 1e-3 * L
            xi = s * np.concatenate([w, np.cross(p, w) + h * w])
        twists.append(xi)
        w_prev, p_prev = w, p
    M = np.eye(4)
    if tool_mode == "generic":
        M[:3, :3], M[:3, 3] = _rotation(g), g.standard_normal(3) * L
    elif tool_mode == "tilted":
        z = _rotate_towards(w_prev, g, 10.0**-ms[-1])
        x = _unit(np.cross(z, _unit(g.standard_normal(3))))
        M[:3, :3] = np.column_stack([x, np.cross(z, x), z])
        M[:3, 3] = p_prev + g.standard_normal(3) * L
    return poe_mod.POEModel(np.array(twists), M, types, robot="fuzz", length_unit="m"), g


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(spec=extreme_chain())
def test_fuzz_converter_extreme_scales(spec):
    """Random R/P/H chains, 1-8 joints, lengths x 1e-6..1e6, axes tilted by 1e-1..1e-15, points near the origin:
    a D-H table whose FK matches the POE FK within error_bound + 1e-12 x length scale, or a Poe2dhError."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", poe2dh.ConditioningWarning)
            warnings.simplefilter("error", RuntimeWarning)  # numpy overflow/invalid is a bug, not a warning
            model, g = build_chain(*spec)
            conv = poe2dh.convert(model, warn=False)
            dh = conv.dh
            for label, arr in (("base", dh.base), ("joints", dh.joints), ("tool", dh.tool),
                               ("pitch", dh.pitch), ("scale", dh.scale)):
                assert np.all(np.isfinite(arr)), f"{label} holds NaN/inf: {arr}"
            Q = g.uniform(-math.pi, math.pi, (64, model.n)) / dh.scale
            T_dh, T_poe = dh_mod.fk(dh, Q), poe_mod.fk(model, Q)
    except Poe2dhError:
        return
    assert np.all(np.isfinite(T_dh))
    err = float(np.linalg.norm(T_dh[:, :3, 3] - T_poe[:, :3, 3], axis=1).max())
    bound = poe2dh.error_bound(conv) + 1e-12 * conv.length_scale
    assert err <= bound, f"FK error {err:.3g} over the bound {bound:.3g} (length scale {conv.length_scale:.3g})"
