"""Batches: several inputs or folders in one process (failure isolation, worst exit, -o FOLDER naming,
collisions refused up front, --glob, the summary's place) and the progress bar (terminal only, --quiet).

Everything runs in-process through cli.main; the expected outputs are the single-input runs of the same
command, so a batch must write exactly what running each file alone writes.
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
from pathlib import Path

import pytest

from poe2dh import cli

ROBOTS = Path(__file__).resolve().parents[1] / "robots"
BAD = Path(__file__).resolve().parent / "data" / "bad" / "binary.urdf"


def run(argv, stderr=None):
    """cli.main(argv) -> (exit status, stdout, stderr); stderr may be a given stream (a terminal)."""
    out, err = io.StringIO(), stderr if stderr is not None else io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = cli.main([str(a) for a in argv])
    return rc, out.getvalue(), err.getvalue() if stderr is None else ""


def errors(err: str) -> list[str]:
    return [ln for ln in err.splitlines() if ln.startswith("poe2dh: error:")]


def single(argv) -> str:
    rc, out, err = run(argv)
    assert rc == 0, err
    return out


def test_folder_batch_writes_what_each_single_run_writes(tmp_path):
    out_dir = tmp_path / "tables"
    rc, out, err = run(["convert", ROBOTS, "--format", "json", "-o", f"{out_dir}/"])
    assert rc == 0, err
    urdfs = sorted(ROBOTS.glob("*.urdf"))
    assert sorted(p.name for p in out_dir.iterdir()) == sorted(p.stem + ".json" for p in urdfs)
    for u in urdfs:
        assert (out_dir / (u.stem + ".json")).read_text() == single(["convert", u, "--format", "json"])
    # The outputs went to files, so the summary is on stdout: one row per robot and the totals.
    assert out.splitlines()[0].split()[:2] == ["robot", "joints"]
    for u in urdfs:
        assert any(ln.startswith(str(u)) and ln.rstrip().endswith("ok") for ln in out.splitlines()), out
    assert f"{len(urdfs)} inputs: {len(urdfs)} ok, 0 failed" in out


def test_a_failure_is_one_line_and_the_others_go_on(tmp_path):
    out_dir = tmp_path / "o"
    rc, out, err = run(["convert", ROBOTS / "ur5e.urdf", BAD, tmp_path / "missing.urdf", ROBOTS / "scara.urdf",
                        "--format", "csv", "-o", f"{out_dir}/"])
    assert rc == 2
    lines = errors(err)
    assert len(lines) == 2 and str(BAD) in lines[0] and "missing.urdf" in lines[1], err
    assert "Traceback" not in err
    assert sorted(p.name for p in out_dir.iterdir()) == ["scara.csv", "ur5e.csv"]
    assert (out_dir / "scara.csv").read_text() == single(["convert", ROBOTS / "scara.urdf", "--format", "csv"])
    rows = {ln.split()[0]: ln.split()[-1] for ln in out.splitlines()[1:-1]}
    assert rows == {str(ROBOTS / "ur5e.urdf"): "ok", str(BAD): "error", str(tmp_path / "missing.urdf"): "error",
                    str(ROBOTS / "scara.urdf"): "ok"}


def test_exit_status_is_the_worst(tmp_path):
    robots = [ROBOTS / "ur5e.urdf", ROBOTS / "scara.urdf"]
    strict = ["--verify", "--tolerance", "1e-300", "--samples", "20"]  # no model meets 1e-300: exit 1 each
    rc, out, err = run(["convert", *robots, *strict])
    assert rc == 1 and err.count("verification failed") == 2 and not errors(err), err
    assert all(str(r) in err for r in robots)  # each failure names its input
    rc, out, err = run(["convert", *robots, BAD, *strict])
    assert rc == 2 and len(errors(err)) == 1
    rc, out, err = run(["verify", *robots, "--samples", "20"])
    assert rc == 0, err
    rc, out, err = run(["verify", *robots, "--samples", "20", "--tolerance", "1e-300"])
    assert rc == 1


def test_to_stdout_each_output_has_a_header_and_the_summary_goes_to_stderr():
    a, b = ROBOTS / "ur5e.urdf", ROBOTS / "panda.urdf"
    rc, out, err = run(["verify", a, b, "--samples", "30"])
    assert rc == 0, err
    parts = out.split(f"==> {b} <==\n")
    assert parts[0].startswith(f"==> {a} <==\n") and len(parts) == 2
    assert parts[0][len(f"==> {a} <==\n"):].rstrip("\n") == single(["verify", a, "--samples", "30"]).rstrip("\n")
    assert parts[1].rstrip("\n") == single(["verify", b, "--samples", "30"]).rstrip("\n")
    summary = err.splitlines()
    assert summary[0].split()[0] == "robot" and "2 inputs: 2 ok" in summary[-1]
    # The verify error column is the report's own D-H max position error relative to reach.
    row = next(ln for ln in summary if ln.startswith(str(a))).split()
    assert row[1:3] == ["6", "RRRRRR"] and float(row[4]) < 1e-13


def test_one_input_runs_as_before(tmp_path):
    rc, out, err = run(["convert", ROBOTS / "ur5e.urdf"])
    assert rc == 0 and "==>" not in out and err == ""
    target = tmp_path / "t.json"
    rc, out, err = run(["verify", ROBOTS / "ur5e.urdf", "--samples", "10", "--format", "json", "-o", target])
    assert rc == 0 and out == "" and target.read_text().lstrip().startswith("{")


def test_output_names_follow_the_format(tmp_path):
    for fmt, ext in [("urdf", ".urdf"), ("markdown", ".md"), ("text", ".txt"), ("matlab", ".m")]:
        d = tmp_path / fmt
        rc, out, err = run(["convert", ROBOTS / "ur5e.urdf", ROBOTS / "puma560.urdf", "--format", fmt, "-o", f"{d}/"])
        assert rc == 0, err
        assert sorted(p.name for p in d.iterdir()) == sorted(["ur5e" + ext, "puma560" + ext])
    d = tmp_path / "reports"
    rc, out, err = run(["identifiability", ROBOTS / "scara.urdf", ROBOTS / "ur5e.urdf", "--samples", "20",
                        "--format", "json", "-o", f"{d}/"])
    assert rc == 0, err
    assert sorted(p.name for p in d.iterdir()) == ["scara.json", "ur5e.json"]
    assert (d / "ur5e.json").read_text() == single(["identifiability", ROBOTS / "ur5e.urdf", "--samples", "20",
                                                   "--format", "json"])


def test_same_stem_collision_is_refused_up_front(tmp_path):
    other = tmp_path / "other"
    other.mkdir()
    shutil.copy(ROBOTS / "scara.urdf", other / "UR5E.urdf")  # differs by case only: one file on some systems
    out_dir = tmp_path / "o"
    rc, out, err = run(["convert", ROBOTS / "ur5e.urdf", ROBOTS / "panda.urdf", other / "UR5E.urdf", "-o", f"{out_dir}/"])
    assert rc == 2 and len(errors(err)) == 1, err
    assert str(ROBOTS / "ur5e.urdf") in err and str(other / "UR5E.urdf") in err
    assert not out_dir.exists() and out == ""  # nothing read, nothing written


def test_existing_output_is_refused_up_front_unless_force(tmp_path):
    out_dir = tmp_path / "o"
    out_dir.mkdir()
    (out_dir / "panda.txt").write_text("old\n")
    rc, out, err = run(["convert", ROBOTS / "ur5e.urdf", ROBOTS / "panda.urdf", "-o", out_dir])
    assert rc == 2 and "panda.txt" in err and "--force" in err
    assert sorted(p.name for p in out_dir.iterdir()) == ["panda.txt"]
    rc, out, err = run(["convert", ROBOTS / "ur5e.urdf", ROBOTS / "panda.urdf", "-o", out_dir, "--force"])
    assert rc == 0 and (out_dir / "panda.txt").read_text() != "old\n"
    rc, out, err = run(["convert", ROBOTS / "ur5e.urdf", ROBOTS / "panda.urdf", "-o", out_dir / "panda.txt"])
    assert rc == 2 and "this is a file" in err


def test_glob(tmp_path):
    folder = tmp_path / "fleet"
    folder.mkdir()
    for name in ("ur5e.urdf", "scara.urdf", "puma560_nominal_poe.txt"):
        shutil.copy(ROBOTS / name, folder / name)
    (folder / "sub.urdf").mkdir()  # a folder matching the pattern is not an input
    rc, out, err = run(["convert", folder, "-o", f"{tmp_path / 'a'}/"])  # default: *.urdf
    assert rc == 0, err
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == ["scara.txt", "ur5e.txt"]
    rc, out, err = run(["convert", folder, "--glob", "*.txt", "--types", "RRRRRR", "-o", f"{tmp_path / 'b'}/"])
    assert rc == 0, err
    assert [p.name for p in (tmp_path / "b").iterdir()] == ["puma560_nominal_poe.txt"]
    # A folder without a match is one error line among the others' results; with nothing at all, a refusal.
    empty = tmp_path / "empty"
    empty.mkdir()
    rc, out, err = run(["convert", empty, ROBOTS / "ur5e.urdf", "-o", f"{tmp_path / 'c'}/"])
    assert rc == 2 and errors(err) == [f"poe2dh: error: {empty}: no file matches --glob '*.urdf'"]
    assert [p.name for p in (tmp_path / "c").iterdir()] == ["ur5e.txt"]
    rc, out, err = run(["convert", empty])
    assert rc == 2 and len(errors(err)) == 1 and out == ""


def test_warnings_are_counted_per_robot(tmp_path):
    """The same note on two copies of a robot is shown (and counted) twice, not deduplicated away."""
    near = Path(__file__).resolve().parent / "data" / "near_parallel_tool.urdf"
    rc1, _, err1 = run(["convert", near])
    n = sum(ln.startswith("poe2dh: warning:") for ln in err1.splitlines())
    # the file is built for it: joint 2 and the tool z-axis 3.2e-9 rad from parallel, which the table snaps
    assert rc1 == 0 and n >= 1 and "near-parallel" in err1, err1
    copy = tmp_path / "copy.urdf"
    shutil.copy(near, copy)
    rc, out, err = run(["convert", near, copy, "-o", f"{tmp_path / 'o'}/"])
    assert sum(ln.startswith("poe2dh: warning:") for ln in err.splitlines()) == 2 * n
    counts = [int(ln.split()[3]) for ln in out.splitlines()[1:-1]]
    assert counts == [n, n]


# -- progress bar ---------------------------------------------------------------------------------


@contextlib.contextmanager
def terminal():
    """A pseudo-terminal's slave as a text stream (isatty() is true) and a reader of what reached it."""
    import pty

    import fcntl
    import struct
    import termios

    master, slave = os.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))  # a new pty is 0 x 0
    os.set_blocking(master, False)
    stream = open(slave, "w", buffering=1, closefd=True)
    chunks = []

    def read():
        stream.flush()
        while True:
            try:
                chunk = os.read(master, 65536)
            except (BlockingIOError, OSError):
                break
            if not chunk:
                break
            chunks.append(chunk)
        return b"".join(chunks).decode(errors="replace")

    try:
        assert pty and stream.isatty()
        yield stream, read
    finally:
        stream.close()
        os.close(master)


def test_progress_bar_only_on_a_terminal_and_not_with_quiet(tmp_path):
    pytest.importorskip("tqdm")
    argv = ["convert", ROBOTS / "ur5e.urdf", ROBOTS / "scara.urdf", "-o"]
    with terminal() as (tty, read):
        rc, _, _ = run(argv + [f"{tmp_path / 'a'}/"], stderr=tty)
        shown = read()
    assert rc == 0
    assert "convert:" in shown and "0/2 [" in shown and "robot/s" in shown, shown  # tqdm: "n/total [.. robot/s]"
    rc, out, err = run(argv + [f"{tmp_path / 'b'}/"])  # a pipe: no bar
    assert rc == 0 and err == "" and "\r" not in out
    with terminal() as (tty, read):
        rc, _, _ = run(argv + [f"{tmp_path / 'c'}/", "--quiet"], stderr=tty)
        shown = read()
    assert rc == 0 and shown == "", shown


def test_progress_bar_of_a_long_single_verify():
    pytest.importorskip("tqdm")
    from poe2dh.cli import batch

    with terminal() as (tty, read):
        with contextlib.redirect_stderr(tty):
            args = type("A", (), {"quiet": False})()
            with batch.progress(args, 10, "verify", "sample", delay=0.0) as bar:
                bar.update(10)
        shown = read()
    assert "verify:" in shown and "/10 [" in shown and "sample/s" in shown, shown


def test_verify_reports_progress_over_every_sample():
    """verify_source calls progress with increments summing to the sample count, on both oracles."""
    from poe2dh.checks.verify import CHUNK as PROGRESS_STEP, verify_source  # progress comes per chunk
    from poe2dh.io import convert
    from poe2dh.io import load

    for robot in ("ur5e.urdf", "screw_chain.urdf"):  # Pinocchio's URDF parse; the model from the twists
        src = load(str(ROBOTS / robot))
        seen = []
        verify_source(src, convert(src.model, warn=False), samples=PROGRESS_STEP + 7, progress=seen.append)
        assert sum(seen) == PROGRESS_STEP + 7 and len(seen) == 2, (robot, seen)


def test_identifiability_and_calibrate_report_progress():
    import numpy as np

    from poe2dh.calibration.fit import calibrate
    from poe2dh.calibration.identifiability import identifiability
    from poe2dh.calibration.measurements import perturb, simulate
    from poe2dh.core.poe import sample_configurations
    from poe2dh.io import load

    model = load(str(ROBOTS / "scara.urdf")).model
    seen = []
    identifiability(model, samples=10, progress=seen.append)
    assert len(seen) == 8 and set(seen) == {1}  # POE twice, then three D-H Jacobians for each of two tables
    rng = np.random.default_rng(0)
    truth = perturb(model, 1e-3, rng)
    meas = simulate(truth, sample_configurations(model, 20, rng), 0.0, None, rng, False)
    calls = []
    res = calibrate(model, meas, progress=calls.append)
    assert res.converged and len(calls) >= res.iterations > 0
