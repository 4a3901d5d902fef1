"""Hostile input, round three: crashes, silent wrong output, resources, exit 70.

The file corpus (numbers, magnitudes, types) is in tests/data/bad2 (its README's second table) and runs
through test_hostile2's convert test.  Here: what needs a generated input, a signal, a broken stdout or a
library call.  Every CLI case runs in its own subprocess under a memory and time limit, with
test_hostile's assertions (exit 2, one line on stderr, no traceback, no output or temporary file).
"""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

import poe2dh
from poe2dh.textio import files as _io
from poe2dh.formats.dh_yaml import load_yaml

from test_hostile import ROBOTS, one_line_error_problems, report, run_cli

SCARA = ROBOTS / "scara.urdf"
PANDA = ROBOTS / "panda.urdf"
SRC = str(Path(poe2dh.__file__).resolve().parent.parent)


def _limits(mem_mib=1536, cpu_s=120):
    def set_limits():
        resource.setrlimit(resource.RLIMIT_AS, (mem_mib << 20, mem_mib << 20))
        resource.setrlimit(resource.RLIMIT_CPU, (cpu_s, cpu_s))
    return set_limits


def _chain(path: Path, n: int) -> Path:
    lines = ['<robot name="long">', '<link name="l0"/>'] + [f'<link name="l{i + 1}"/>' for i in range(n)]
    lines += [f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
              f'<origin xyz="0.1 0 0.1" rpy="0.3 0 0"/><axis xyz="0 0 1"/>'
              f'<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>' for i in range(n)]
    path.write_text("\n".join(lines + ["</robot>"]))
    return path


# --------------------------------------------------------------------------- 4. crashes, 6. resources


def test_verify_5000_joints_is_one_line_not_a_segfault(tmp_path):
    """Pinocchio's URDF parser recursed off an 8 MiB stack between 3000 and 4000 links (SIGSEGV, silent)."""
    f = _chain(tmp_path / "long.urdf", 5000)
    rc, out, err, _ = run_cli(["verify", f], timeout=120, preexec_fn=_limits())
    problems = one_line_error_problems(rc, out, err, expect_in_line=[str(f), "at most 2000"])
    assert not problems, report(problems, out, err)


def test_verify_300_joints_in_bounded_memory(tmp_path):
    """Pinocchio's Data grows as n^3 (300 joints: 1.9 GB); the oracle composes joint transforms instead."""
    f = _chain(tmp_path / "long.urdf", 300)
    rc, out, err, _ = run_cli(["verify", f, "--samples", "20"], timeout=120, preexec_fn=_limits(1024))
    assert rc == 0 and "OK" in out, err


def test_long_chain_oracle_agrees_with_pinocchio_data(monkeypatch):
    """The composed oracle (used beyond DATA_JOINTS) equals Pinocchio's framesForwardKinematics."""
    from poe2dh.checks import verify
    from poe2dh.core.poe import sample_configurations

    src = poe2dh.load(str(PANDA))
    Q = sample_configurations(src.model, 50, np.random.default_rng(1), *src.limits)
    ref = verify._oracle_urdf(src.chain)(Q)
    monkeypatch.setattr(verify, "DATA_JOINTS", 0)
    composed = verify._oracle_urdf(src.chain)(Q)
    assert np.abs(composed - ref).max() < 1e-12


def test_verify_chunks_give_the_same_report(monkeypatch):
    """Samples in chunks: the same configurations and errors as one batch."""
    from poe2dh.checks import verify
    from poe2dh.io import convert

    src = poe2dh.load(str(PANDA))
    conv = convert(src.model)
    whole = verify.verify_source(src, conv, samples=300)
    monkeypatch.setattr(verify, "CHUNK", 7)
    chunked = verify.verify_source(src, conv, samples=300)
    assert chunked.dh.max_position == whole.dh.max_position
    assert abs(chunked.poe.rms_position - whole.poe.rms_position) <= 1e-12 * max(whole.poe.rms_position, 1e-300)


@pytest.mark.parametrize("w", [1.0, 1e-5, 1e-70, 1e-160, 1e-300])
def test_helical_pitch_of_a_tiny_scale_twist(w):
    """xi = w (e_z, 0.01 e_z): scale w, pitch 0.01 exactly as built, however small w (|w|^2 underflows below 1e-154)."""
    from poe2dh.core.poe import POEModel, normalised

    m = POEModel(np.array([[0, 0, w, 0, 0, w * 0.01]]), np.eye(4), ("H",), ("j1",))
    _, scale, pitch = normalised(m)
    assert scale[0] == w and abs(pitch[0] - 0.01) <= 4e-16 * 0.01


# --------------------------------------------------------------------------- 5. one strict number parser


@pytest.mark.parametrize("text", ["1_000", "١٢٣", "１", "0x10", "inf", "nan", "-inf", " 1", "1 ", "1e", ".", "",
                                  "+", "1.2.3", "1e400", "٠٫٣", "²"])
def test_strict_number_refuses(text):
    assert not (_io.is_number(text) and abs(float(text)) < float("inf"))
    with pytest.raises(poe2dh.InputError):
        _io.number(text, "x")


@pytest.mark.parametrize("text,value", [("1", 1.0), ("-2.5", -2.5), ("+.5", 0.5), ("1e-3", 1e-3), ("3.", 3.0),
                                        ("010", 10.0), ("1E+2", 100.0)])
def test_strict_number_accepts(text, value):
    assert _io.number(text, "x") == value


def test_yaml_reads_only_ascii_decimal_numbers():
    assert load_yaml("a: 010\nb: 1e-3\nc: -2.5\n", "f") == {"a": 10, "b": 1e-3, "c": -2.5}
    assert load_yaml("a: 1:30\nb: 0x10\nc: 1_000\nd: .inf\n", "f") == {"a": "1:30", "b": "0x10", "c": "1_000",
                                                                      "d": ".inf"}


@pytest.mark.parametrize("q", ["١", "1_0", "１", "inf", "1e400"])
def test_plot_q_is_strict(tmp_path, q):
    rc, out, err, _ = run_cli(["plot", SCARA, "--q", q, "0", "0", "0", "-o", tmp_path / "p.png"],
                              timeout=60, preexec_fn=_limits())
    problems = one_line_error_problems(rc, out, err, expect_in_line=["--q"])
    assert not problems and not (tmp_path / "p.png").exists(), report(problems, out, err)


def test_numeric_options_are_strict():
    rc, out, err, _ = run_cli(["verify", SCARA, "--samples", "١٠"], timeout=60)
    assert rc == 2 and "not an integer" in err and "Traceback" not in err


# --------------------------------------------------------------------------- calibrate, plot


def _measurements(tmp_path, row) -> Path:
    """12 exact position measurements of the SCARA, row 4's columns replaced by row's values."""
    from poe2dh.core.poe import fk, sample_configurations

    src = poe2dh.load(str(SCARA))
    Q = sample_configurations(src.model, 12, np.random.default_rng(0), *src.limits)
    P = fk(src.model, Q)[:, :3, 3]
    lines = ["q1,q2,q3,q4,x,y,z"] + [",".join(repr(float(v)) for v in (*q, *p)) for q, p in zip(Q, P)]
    cells = lines[4].split(",")
    for col, val in row.items():
        cells[col] = val
    lines[4] = ",".join(cells)
    (tmp_path / "bad.csv").write_text("\n".join(lines) + "\n")
    return tmp_path / "bad.csv"


@pytest.mark.parametrize("col", [0, 4])  # q1 and x
def test_calibrate_out_of_range_row_is_refused(tmp_path, col):
    """x = 1e308 used to "converge" with inf residuals and write the nominal model as the actual one."""
    f = _measurements(tmp_path, {col: "1e308"})
    out_file = tmp_path / "fit.json"
    rc, out, err, _ = run_cli(["calibrate", SCARA, "--measurements", f, "-o", out_file], timeout=60,
                              preexec_fn=_limits())
    problems = one_line_error_problems(rc, out, err, expect_in_line=[str(f), "out of range"])
    assert not problems and not out_file.exists(), report(problems, out, err)


def test_plot_of_a_mathtext_name(tmp_path):
    """A robot named '$\\frac{a}{$' is drawn as text (matplotlib's mathtext failed: exit 70)."""
    text = SCARA.read_text()
    import re
    text = re.sub(r'<robot name="[^"]*"', r'<robot name="$\\frac{a}{$"', text, count=1)
    (tmp_path / "m.urdf").write_text(text)
    rc, out, err, _ = run_cli(["plot", tmp_path / "m.urdf", "-o", tmp_path / "p.png"], timeout=120,
                              preexec_fn=_limits())
    assert rc == 0 and (tmp_path / "p.png").stat().st_size > 1000, err


# --------------------------------------------------------------------------- 7. stdout, signals


def _env():
    return {**os.environ, "PYTHONPATH": SRC}


def test_full_stdout_is_cannot_write():
    with open("/dev/full", "w") as full:
        p = subprocess.run([sys.executable, "-m", "poe2dh", "convert", str(SCARA)], stdout=full,
                           stderr=subprocess.PIPE, text=True, env=_env(), timeout=60)
    problems = one_line_error_problems(p.returncode, "", p.stderr, expect_in_line=["cannot write"])
    assert not problems, report(problems, "", p.stderr)


def test_closed_stdout_is_cannot_write():
    p = subprocess.run([sys.executable, "-c", "import os, runpy, sys; os.close(1); sys.stdout = None; "
                        "sys.argv = ['poe2dh', 'convert', sys.argv[1]]; runpy.run_module('poe2dh', run_name='__main__')",
                        str(SCARA)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env(), timeout=60)
    problems = one_line_error_problems(p.returncode, "", p.stderr, expect_in_line=["cannot write"])
    assert not problems, report(problems, "", p.stderr)


def test_broken_pipe_is_a_quiet_exit(tmp_path):
    """The reader goes away (| head) after 5 bytes of a table larger than the pipe's buffer."""
    f = _chain(tmp_path / "long.urdf", 1500)
    p = subprocess.Popen([sys.executable, "-m", "poe2dh", "convert", str(f)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=_env())
    p.stdout.read(5)
    p.stdout.close()
    err = p.stderr.read().decode()
    assert p.wait(60) == 0 and err == "", err


def _run_then_signal(args, sig, delay, cwd=None):
    p = subprocess.Popen([sys.executable, "-m", "poe2dh", *map(str, args)], stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, env=_env(), cwd=cwd, preexec_fn=_limits())
    time.sleep(delay)
    p.send_signal(sig)
    err = p.stderr.read().decode()
    return p.wait(60), err


@pytest.mark.parametrize("delay", [0.2, 0.3, 0.45, 1.0])
def test_sigint_is_one_line_whenever_it_arrives(delay):
    """Once poe2dh's code runs (Python's own start-up, about 0.1 s, is not ours), SIGINT is one line, 130."""
    rc, err = _run_then_signal(["verify", PANDA, "--samples", "200000"], signal.SIGINT, delay)
    assert rc == 130 and err == "poe2dh: interrupted\n", (rc, err)


def test_sigterm_removes_the_temporary_file(tmp_path):
    """SIGTERM while the output is being written: no .poe2dh-* file left, exit 143 (the named temporary file
    of systems without O_TMPFILE: test_hostile4 has the anonymous one)."""
    script = ("import os, sys, time; os.__dict__.pop('O_TMPFILE', None); os.replace = lambda *a: time.sleep(60); "
              "from poe2dh.cli import main; "
              "sys.exit(main(sys.argv[1:]))")
    p = subprocess.Popen([sys.executable, "-c", script, "convert", str(SCARA), "-o", str(tmp_path / "t.json")],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=_env(), preexec_fn=_limits())
    deadline = time.time() + 60
    while not any(n.startswith(".poe2dh-") for n in os.listdir(tmp_path)) and time.time() < deadline:
        time.sleep(0.05)
    assert any(n.startswith(".poe2dh-") for n in os.listdir(tmp_path)), "never got to write"
    p.send_signal(signal.SIGTERM)
    err = p.stderr.read().decode()
    assert p.wait(60) == 143 and err == "poe2dh: terminated\n", err
    assert os.listdir(tmp_path) == []


def test_main_restores_the_signal_handlers(capsys):
    before = signal.getsignal(signal.SIGINT)
    from poe2dh import cli

    cli.main(["show", str(SCARA)])
    assert signal.getsignal(signal.SIGINT) is before


# --------------------------------------------------------------------------- 7. library calls


def _calls():
    from poe2dh.core import dh as D, poe as P

    good = poe2dh.load(str(SCARA))
    conv = poe2dh.convert(good.model)
    tw = np.array([[0, 0, 1, 0, 0, 0.0]])
    M, DH, MDH = poe2dh.POEModel, poe2dh.DHModel, poe2dh.ModifiedDHModel
    return {
        "convert(None)": lambda: poe2dh.convert(None), "convert('x')": lambda: poe2dh.convert("x"),
        "convert(target='a')": lambda: poe2dh.convert(good.model, target="a"),
        "poe_to_dh(None)": lambda: poe2dh.poe_to_dh(None), "dh_to_poe(None)": lambda: poe2dh.dh_to_poe(None),
        "dh_to_poe(1)": lambda: poe2dh.dh_to_poe(1), "error_bound(None)": lambda: poe2dh.error_bound(None),
        "export(None)": lambda: poe2dh.export(None, "json"), "export(m, None)": lambda: poe2dh.export(conv.dh, None),
        "export(m, [])": lambda: poe2dh.export(conv.dh, []),
        "export(precision='3')": lambda: poe2dh.export(conv.dh, "json", precision="3"),
        "export(convention=None)": lambda: poe2dh.export(conv.dh, "json", convention=None),
        "export(angle_unit=None)": lambda: poe2dh.export(conv.dh, "json", angle_unit=None),
        "export(angle_unit='grad')": lambda: poe2dh.export(conv.dh, "json", angle_unit="grad"),
        "load(None)": lambda: poe2dh.load(None), "load(1)": lambda: poe2dh.load(1),
        "load(b'x')": lambda: poe2dh.load(b"x"),
        "POEModel('x')": lambda: M("x", np.eye(4), "R"), "POEModel(M=None)": lambda: M(tw, None, "R"),
        "POEModel(M='x')": lambda: M(tw, "x", "R"), "POEModel(types=None)": lambda: M(tw, np.eye(4), None),
        "POEModel(types=1)": lambda: M(tw, np.eye(4), 1), "POEModel(names=1)": lambda: M(tw, np.eye(4), "R", names=1),
        "POEModel(names=[1])": lambda: M(tw, np.eye(4), "R", names=[1]),
        "POEModel(robot=1)": lambda: M(tw, np.eye(4), "R", robot=1),
        "POEModel(ragged)": lambda: M([[0, 0, 1], [0, 0, 1, 0, 0, 0]], np.eye(4), "RR"),
        "POEModel(1e200)": lambda: M(tw * 1e200, np.eye(4), "R"),
        "ToolPOE(None)": lambda: poe2dh.ToolPOE(None, np.eye(4), "R"),
        "LocalPOE(None)": lambda: poe2dh.LocalPOE(None, None, "R"),
        "LocalPOE(H='x')": lambda: poe2dh.LocalPOE("x", tw, "R"),
        "DHModel(None)": lambda: DH(None, None, None, None),
        "DHModel(joints='x')": lambda: DH(np.zeros(4), "x", np.zeros(2), "R"),
        "DHModel(types=None)": lambda: DH(np.zeros(4), np.zeros((1, 4)), np.zeros(2), None),
        "DHModel(types=5)": lambda: DH(np.zeros(4), np.zeros((1, 4)), np.zeros(2), 5),
        "DHModel(names=5)": lambda: DH(np.zeros(4), np.zeros((1, 4)), np.zeros(2), "R", names=5),
        "DHModel(pitch='a')": lambda: DH(np.zeros(4), np.zeros((1, 4)), np.zeros(2), "R", pitch="a"),
        "DHModel(scale=1e300)": lambda: DH(np.zeros(4), np.zeros((1, 4)), np.zeros(2), "R", scale=[1e300]),
        "ModifiedDHModel(None)": lambda: MDH(None, None, None, None),
        "to_modified(None)": lambda: poe2dh.to_modified(None), "to_standard(None)": lambda: poe2dh.to_standard(None),
        "to_tool(None)": lambda: poe2dh.to_tool(None), "from_tool(None)": lambda: poe2dh.from_tool(None),
        "to_local(None, None)": lambda: poe2dh.to_local(None, None),
        "from_local(None)": lambda: poe2dh.from_local(None),
        "poe.fk(m, None)": lambda: P.fk(good.model, None), "poe.fk(m, 'a')": lambda: P.fk(good.model, "a"),
        "poe.fk(None, q)": lambda: P.fk(None, [0]), "dh.fk(None, q)": lambda: D.fk(None, [0]),
    }


def test_malformed_library_calls_raise_the_package_errors():
    wrong = {}
    calls = _calls()
    for name, call in calls.items():
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                call()
            wrong[name] = "no error"
        except poe2dh.Poe2dhError:
            pass
        except Exception as e:  # noqa: BLE001 (the point of the test)
            wrong[name] = f"{type(e).__name__}: {e}"
    assert not wrong, wrong
    assert len(calls) >= 44


def test_package_face_is_complete_and_lazy():
    p = subprocess.run([sys.executable, "-c", "import sys, poe2dh; assert 'numpy' not in sys.modules; "
                        "print(sorted(poe2dh.__all__)); poe2dh.POEModel; assert 'numpy' in sys.modules"],
                       capture_output=True, text=True, env=_env(), timeout=60)
    assert p.returncode == 0, p.stderr
    assert "POEModel" in p.stdout and "convert" in p.stdout and "load" in p.stdout


# --------------------------------------------------------------------------- 6. more resources


def test_100000_empty_links_in_linear_time(tmp_path):
    """A list.count per link made 1e5 empty links take 182 s; the limit here is 30 s of CPU."""
    lines = ['<robot name="e">', '<link name="l0"/>'] + [f'<link name="e{i}"/>' for i in range(100000)]
    lines += ['<link name="l1"/>', '<joint name="j" type="revolute"><parent link="l0"/><child link="l1"/>'
              '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>', "</robot>"]
    f = tmp_path / "empty.urdf"
    f.write_text("\n".join(lines))
    rc, out, err, _ = run_cli(["convert", f, "--base", "l0"], timeout=120, preexec_fn=_limits(cpu_s=30))
    assert rc == 0 and out, err
    rc, out, err, _ = run_cli(["convert", f], timeout=120, preexec_fn=_limits(cpu_s=30))
    problems = one_line_error_problems(rc, out, err, expect_in_line=["several root links", "100001 in all"])
    assert not problems and len(err) < 400, report(problems, out, err)


def test_computed_include_of_a_20_MB_file_is_refused_unparsed(tmp_path):
    """filename="${f}" escapes the pre-pass over literal include names; the include hook reads through the
    size limit (and the entity guard) itself."""
    (tmp_path / "big.urdf").write_text('<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY e "x">]>\n<robot name="b">'
                                       + " " * (20 << 20) + "</robot>\n")
    (tmp_path / "m.xacro").write_text('<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="m">'
                                      '<xacro:property name="f" value="big.urdf"/><xacro:include filename="${f}"/>'
                                      '</robot>\n')
    rc, out, err, _ = run_cli(["convert", tmp_path / "m.xacro", "-o", tmp_path / "o.json"], timeout=120,
                              preexec_fn=_limits())
    problems = one_line_error_problems(rc, out, err, expect_in_line=["byte limit"])
    assert not problems and not (tmp_path / "o.json").exists(), report(problems, out, err)
