"""Every command x every input kind x every choice option x each optional flag: never an internal error.

The commands, their options and the options' choices are read from the argparse parser itself
(``cli.build_parser()``), so a new command or option joins the matrix without editing this file,
except for one line in ``SAMPLE_VALUES`` when the option takes a free value; the test fails
when the parser has an option the table does not cover, so none is silently skipped.

Each case runs in-process through ``cli.main(argv)`` with stdout/stderr captured. A case passes
when it exits with the status the documented rules give it (:func:`expected`: each refusal the
commands' docs list, with the words its message must hold; every other case succeeds), a refusal
(2) is one ``poe2dh: error:`` line on stderr, and a success (0) printed or wrote what the command
promises (non-empty stdout, or non-empty -o / --truth / --poe-output files).

Time: every case goes through main(argv), but the two pure computations that cost tenths of a
second, the calibration fit and the image render, are memoized on their exact arguments, so the
cases that differ only in how the result is written (--format, --convention, --angles, --force,
-o) fit or draw once.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import hashlib
import importlib.util
import io
import json
import itertools
import os
import pickle
import subprocess
import sys
import tempfile
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

import pytest

from poe2dh import cli

ROBOTS = Path(__file__).resolve().parents[1] / "robots"

#: Output-file options: their values are fresh paths in the case's own folder.
PATH_OPTIONS = ("--output", "--truth", "--poe-output")


@dataclass
class Kind:
    """One kind of input file, with what the free-valued options need to know about it."""

    name: str
    path: Path
    types: str  # joint types, for --types
    urdf: bool
    measurements: Path | None = None  # simulated poses for calibrate (written by simulate, through main)

    @property
    def n(self) -> int:
        return len(self.types)


class Case:
    """Where one case may write: a folder of its own, so no two cases see each other's files."""

    counter = itertools.count()

    def __init__(self, root: Path, command: str):
        self.dir = root / f"case{next(self.counter)}"
        self.dir.mkdir()
        self.command = command

    def path(self, option: str) -> str:
        suffix = {"plot": ".svg", "calibrate": ".json", "simulate": ".csv"}.get(self.command, ".out")
        if option == "--truth":
            suffix = ".json"
        elif option == "--poe-output":
            suffix = ".txt"  # the 6 x (n+1) matrix writer (.json is calibrate's -o already)
        elif option == "--report":
            suffix = ".html"
        return str(self.dir / (option.strip("-") + suffix))


#: A valid sample value for every option that takes a free value: a string, a list (nargs) or a
#: function of (input kind, case). Options with choices and store_true flags need no entry.
SAMPLE_VALUES = {
    "--types": lambda k, c: k.types,
    "--unit": "mm",
    "--length-unit": "mm",
    "--unit-a": "mm",
    "--unit-b": "mm",
    "--base": "base_link",
    "--tip": "tool0",
    "--base-b": "base_link",
    "--tip-b": "tool0",
    "--package": f"robots={ROBOTS}",
    "--root": str(ROBOTS),
    "--model": "ur5e",  # the model of the SDF twin (tests/data/sdf/ur5e.sdf)
    "--input-format": lambda k, c: {"urdf": "urdf", "screw-urdf": "urdf", "prismatic-urdf": "urdf", "mjcf": "mjcf",
                                    "sdf": "sdf", "poe-matrix-txt": "txt", "dh-csv": "csv", "dh-yaml": "yaml"}.get(k.name, "json"),
    "--precision": "4",
    "--samples": "5",
    "--seed": "3",
    "--tolerance": "1e-6",
    "--q": lambda k, c: ["0.1"] * k.n,
    "--perturb": "1e-3",
    "--noise": "1e-5",
    "--rotation-noise": "1e-4",
    "--rotation-weight": "0.5",
    "--measurements": lambda k, c: str(k.measurements),
    "--output": lambda k, c: c.path("--output"),
    "--truth": lambda k, c: c.path("--truth"),
    "--poe-output": lambda k, c: c.path("--poe-output"),
    "--urdf-output": lambda k, c: c.path("--urdf-output"),
    "--report": lambda k, c: c.path("--report"),
    "--holdout": "0.2",
    "--max-pitch": "1e-3",
    "--like": str(ROBOTS.parent / "tests" / "data" / "vendor" / "ur5e_dh.csv"),
    "--view": "30,-45",
    "--dpi": "40",
    "--glob": "*.urdf",  # a single file as input: the pattern only picks files from folders
}

#: Options that are expensive at their defaults get the sample value in every case of the
#: matrix (verify's 1000 Pinocchio configurations, simulate's 100 poses), not only their own.
ALWAYS = ("--samples",)

#: The input kinds each optional flag is tried on (the choice products run on every kind): a URDF, a
#: screw chain (helical and prismatic joints), a POE matrix and a D-H table cover every reading path an
#: option takes, at under half the cost of all nine kinds (calibrate's fits dominate the matrix's time).
OPTION_KINDS = ("urdf", "screw-urdf", "poe-matrix-txt", "dh-json")

#: Options that mean something for one input kind only: tried on it too (and refused on the others).
OPTION_EXTRA_KINDS = {"--model": ("sdf",)}

#: Options that only work together with others (each the one place that says so): a calibrated
#: URDF needs fixed joint scales, since a URDF joint reads q, not s * q.
REQUIRES = {"--urdf-output": ("--fix-scale",), "--rotation-noise": ("--noise", "1e-5")}


def subcommands() -> dict[str, argparse.ArgumentParser]:
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def options(parser: argparse.ArgumentParser):
    """(positionals, [(long option string, action)]) of a subcommand, help excluded."""
    pos, opts = [], []
    for a in parser._actions:
        if isinstance(a, argparse._HelpAction):
            continue
        if not a.option_strings:
            pos.append(a)
        else:
            opts.append((max(a.option_strings, key=len), a))
    return pos, opts


def takes_value(action) -> bool:
    return action.nargs != 0


def sample(option: str, kind: Kind, case: Case) -> list[str]:
    v = SAMPLE_VALUES[option]
    v = v(kind, case) if callable(v) else v
    return [option] + (list(v) if isinstance(v, list) else [v])


def run(argv) -> tuple[int | str, str, str]:
    """cli.main(argv) in-process -> (exit status, stdout, stderr); an escaping exception -> ('raised', '', tb)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = cli.main([str(a) for a in argv])
        except SystemExit as e:  # argparse's own refusals
            rc = e.code
        except BaseException:
            return "raised", out.getvalue(), err.getvalue() + traceback.format_exc()
    return rc, out.getvalue(), err.getvalue()


def memoized(fn, key_of=lambda *args, **kwargs: (args, sorted(kwargs.items()))):
    """fn with its results kept per key_of(arguments) (pickled: models hold numpy arrays)."""
    cache = {}

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        key = hashlib.sha256(pickle.dumps(key_of(*args, **kwargs))).hexdigest()
        if key not in cache:
            cache[key] = fn(*args, **kwargs)
        return cache[key]

    return wrapper


@pytest.fixture(scope="module")
def fast():
    """calibration.calibrate and plot.render memoized for the module (cli imports them per call)."""
    from poe2dh.calibration import fit as calibration

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(calibration, "calibrate", memoized(calibration.calibrate))
        try:
            from poe2dh.views import plot
        except ImportError:
            plot = None
        if plot is not None:
            # The image depends on the output name only through its extension.
            mp.setattr(plot, "render", memoized(plot.render, lambda model, name, *a, **kw: (
                model, os.path.splitext(name)[1], a, sorted(kw.items()))))
        yield


@pytest.fixture(scope="module")
def kinds(tmp_path_factory) -> list[Kind]:
    """One file per input kind; the tables and the POE JSON are written by convert and dh2poe first."""
    tmp = tmp_path_factory.mktemp("matrix-inputs")

    def made(argv, out: Path) -> Path:
        rc, _, err = run(argv + ["-o", out])
        assert rc == 0 and out.stat().st_size, f"setting up {out.name}: {err}"
        return out

    dh_json = made(["convert", ROBOTS / "ur5e.urdf", "--format", "json"], tmp / "ur5e_dh.json")
    dh_csv = made(["convert", ROBOTS / "stanford_arm.urdf", "--format", "csv"], tmp / "stanford_dh.csv")
    dh_yaml = made(["convert", ROBOTS / "screw_chain.urdf", "--format", "yaml"], tmp / "screw_dh.yaml")
    panda_dh = made(["convert", ROBOTS / "panda.urdf", "--format", "json"], tmp / "panda_dh.json")
    poe_json = made(["dh2poe", panda_dh, "--format", "json"], tmp / "panda_poe.json")
    ks = [
        Kind("urdf", ROBOTS / "ur5e.urdf", "RRRRRR", True),
        Kind("poe-matrix-txt", ROBOTS / "puma560_nominal_poe.txt", "RRRRRR", False),
        Kind("dh-json", dh_json, "RRRRRR", False),
        Kind("dh-csv", dh_csv, "RRPRRR", False),
        Kind("dh-yaml", dh_yaml, "RHRP", False),
        Kind("poe-json", poe_json, "RRRRRRR", False),
        Kind("screw-urdf", ROBOTS / "screw_chain.urdf", "RHRP", True),
        Kind("prismatic-urdf", ROBOTS / "scara.urdf", "RRPR", True),
        Kind("mjcf", ROBOTS.parent / "tests" / "data" / "mjcf" / "ur5e.xml", "RRRRRR", True),
    ]
    if importlib.util.find_spec("pydrake") is not None:  # SDFormat input is the sdf extra's
        ks.append(Kind("sdf", ROBOTS.parent / "tests" / "data" / "sdf" / "ur5e.sdf", "RRRRRR", True))
    for k in ks:
        # unit joint scales in the truth, so calibrate --fix-scale (and --urdf-output) explain them too
        k.measurements = made(["simulate", k.path, "--perturb", "1e-3", "--noise", "1e-5", "--samples", "16",
                               "--seed", "1", "--fix-scale"], tmp / f"{k.name}_meas.csv")
    return ks


def cases(command: str, parser: argparse.ArgumentParser, kind: Kind, root: Path):
    """(label, argv, case, option) for one command and input kind: the product of its choice options
    (formats x conventions x angles ...) with required options only, then each optional option
    once on top of the defaults."""
    pos, opts = options(parser)
    required = [(o, a) for o, a in opts if a.required]
    chosen = [(o, a) for o, a in opts if a.choices and not a.required]
    optional = [(o, a) for o, a in opts if not a.required and not a.choices]

    def base(case):
        argv = [command] + [kind.path] * len(pos)  # compare: the model against itself
        for o, _ in required:
            argv += sample(o, kind, case)
        for o in ALWAYS:
            if any(o == name for name, _ in optional):
                argv += sample(o, kind, case)
        return argv

    for values in itertools.product(*[a.choices for _, a in chosen]):
        case = Case(root, command)
        argv = base(case)
        for (o, _), v in zip(chosen, values):
            argv += [o, v]
        yield " ".join([command, kind.name, *values]), argv, case, None
    for o, a in optional:
        if kind.name not in OPTION_KINDS and kind.name not in OPTION_EXTRA_KINDS.get(o, ()):
            continue
        if o in ALWAYS:
            continue  # in every case already
        case = Case(root, command)
        argv = base(case) + list(REQUIRES.get(o, ()))
        if takes_value(a):
            argv += sample(o, kind, case)
        else:
            argv.append(o)
            if o == "--force":  # make --force matter: every output it may replace exists already
                if "--output" in dict(opts) and "--output" not in argv:
                    argv += sample("--output", kind, case)
                for i, arg in enumerate(argv[:-1]):
                    if arg in PATH_OPTIONS:
                        Path(argv[i + 1]).write_text("old\n")
        yield f"{command} {kind.name} {o}", argv, case, o


def values_of(argv, opts) -> list[str]:
    """The values argv gives the options opts (in that order)."""
    return [argv[argv.index(o) + 1] for o in opts]


def check(argv, rc, out, err) -> str | None:
    """What is wrong with one run (None: nothing)."""
    if rc == "raised":
        return f"an exception escaped main:\n{err}"
    if rc not in (0, 1, 2):
        return f"exit status {rc}: {err.strip()}"
    if "Traceback" in err:
        return f"a traceback on stderr:\n{err}"
    if rc == 2:
        errors = [ln for ln in err.splitlines() if not ln.startswith("poe2dh: warning: ")]
        if len(errors) != 1 or not errors[0].startswith("poe2dh: error: "):
            return f"refusal is not one 'poe2dh: error:' line: {err!r}"
        return None
    if rc == 1:
        return None if (out + err).strip() else "exit 1 without saying why"
    files = [argv[i + 1] for i, a in enumerate(argv[:-1]) if a in PATH_OPTIONS and argv[i + 1] != "-"]
    for f in files:
        if not os.path.isfile(f) or os.path.getsize(f) == 0:
            return f"exit 0 but {f} was not written"
        if Path(f).read_bytes() == b"old\n":
            return f"exit 0 but {f} still holds the old content (--force did not replace it)"
    if not files and not out.strip():
        return "exit 0 but nothing on stdout"
    if argv[0] == "calibrate" and "-" not in argv and not out.strip():
        return "calibrate exit 0 without its report on stdout"
    return None


SUBCOMMANDS = subcommands()

#: Input kinds by what they are: the D-H tables, the files that declare their joint types (all but a POE
#: matrix), the ones without a chain to choose (--base/--tip), and the screw chain (a helical joint).
TABLES = {"dh-json", "dh-csv", "dh-yaml"}
CHAINLESS = {"poe-matrix-txt", "dh-json", "dh-csv", "dh-yaml", "poe-json"}
HELICAL_KINDS = {"screw-urdf", "dh-yaml"}


def expected(command: str, kind: str, option: str | None, chosen: dict) -> tuple[int, list[str]]:
    """(exit status, words one of which the refusal's line holds) that the documented rules give one case.

    Written from the commands' documentation, not from a run: a new refusal, or a lost one, fails the matrix.
    """
    rules = []  # (status, words) of every rule that applies; a case may break several (any one's message)
    if command == "dh2poe" and kind not in TABLES:
        rules.append((2, "expected a D-H table"))  # dh2poe reads D-H tables only
    if command == "dh2poe" and chosen.get("--form") == "local" and chosen.get("--format") == "txt":
        rules.append((2, "base or tool form only"))  # the 6 x (n+1) matrix has no local frames
    if option == "--types" and kind != "poe-matrix-txt":
        rules.append((2, "--types applies to POE matrix files only"))
    if option in ("--base", "--tip", "--base-b", "--tip-b") and kind in CHAINLESS:
        rules.append((2, "apply to"))  # URDF, MJCF and SDFormat input only
    if option == "--model" and kind != "sdf":
        rules.append((2, "--model applies to SDFormat"))
    fmt, conv, angles = chosen.get("--format"), chosen.get("--convention"), chosen.get("--angles")
    if command == "convert":
        if fmt in ("urdf", "sdf") and angles == "deg":
            rules.append((2, "always in radians"))
        if fmt in ("mjcf", "sdf") and conv == "hayati":
            rules.append((2, "standard or modified D-H tables only"))
        if fmt in ("matlab", "rtb", "mjcf") and kind in HELICAL_KINDS:
            rules.append((2, "is helical"))
        if option == "--like" and kind == "screw-urdf":  # the reference is the 6-joint UR5e's table
            rules.append((2, "the reference has 6 joints"))
        if option == "--max-pitch" and kind == "screw-urdf":  # its screw has 1.6e-3 m/rad, the bound is 1e-3
            rules.append((2, "above --max-pitch"))
    if command == "calibrate" and option == "--urdf-output":
        if kind not in ("urdf", "screw-urdf", "prismatic-urdf"):
            rules.append((2, "needs a URDF"))
        elif kind in HELICAL_KINDS:
            rules.append((2, "URDF has no helical joint"))
    # --unit mm relabels a table written in m: its robot is then 1000 times smaller than the measured
    # (calibrate: no fit explains them) or than the same file read as it is (compare: DIFFERENT).
    if option in ("--unit", "--unit-a", "--unit-b") and kind == "dh-json" and command in ("calibrate", "compare"):
        rules.append((1, ""))
    refusals = [w for rc, w in rules if rc == 2]
    if refusals:
        return 2, refusals
    return (1, []) if rules else (0, [])


def test_sample_table_covers_every_option():
    """Adding an option that takes a free value means adding its sample value here (one line)."""
    missing = sorted({f"{cmd} {o}" for cmd, p in SUBCOMMANDS.items() for o, a in options(p)[1]
                      if takes_value(a) and not a.choices and o not in SAMPLE_VALUES})
    assert not missing, f"options without a sample value in SAMPLE_VALUES: {missing}"
    # Each command has a matrix to walk.
    assert {"convert", "dh2poe", "verify", "compare", "show", "plot", "identifiability", "simulate",
            "calibrate"} <= set(SUBCOMMANDS)


@pytest.mark.parametrize("command", sorted(SUBCOMMANDS))
def test_cli_matrix(command, kinds, fast, tmp_path, monkeypatch):
    if command == "plot":
        pytest.importorskip("matplotlib")
    monkeypatch.delenv("POE2DH_DEBUG", raising=False)
    parser = SUBCOMMANDS[command]
    failures, outcomes, succeeded, plain_ok, choices_ok = [], {0: 0, 1: 0, 2: 0}, set(), set(), set()
    chosen = [o for o, a in options(parser)[1] if a.choices and not a.required]
    t0, c0 = time.perf_counter(), time.process_time()
    for kind in kinds:
        for label, argv, case, option in cases(command, parser, kind, tmp_path):
            rc, out, err = run(argv)
            problem = check(argv, rc, out, err)
            if problem:
                failures.append(f"{label}: {' '.join(map(str, argv))}\n    {problem}")
                continue
            outcomes[rc] += 1
            if rc == 0:
                succeeded.add(option)
            values = {} if option is not None else dict(zip(chosen, values_of(argv, chosen)))
            want, words = expected(command, kind.name, option, values)
            if rc != want:
                failures.append(f"{label}: expected exit {want}, got {rc}: {err.strip()[:300]}")
            elif rc == 2 and not any(w in err for w in words):
                failures.append(f"{label}: the refusal names none of {words}: {err.strip()[:300]}")
            elif option is None and rc == 0:
                plain_ok.add(kind.name)
                choices_ok.update(values.items())
    print(f"matrix {command}: {sum(outcomes.values()) + len(failures)} cases, exits {outcomes}, "
          f"{time.perf_counter() - t0:.2f} s wall, {time.process_time() - c0:.2f} s CPU")
    assert not failures, f"{len(failures)} failing cases:\n" + "\n".join(failures)
    # Refusals are allowed (urdf output has no degrees; MATLAB has no screw joint), but not everywhere:
    # every input kind runs plainly, and every choice value works on some input.
    plain = {k.name for k in kinds if command != "dh2poe" or k.name in TABLES}
    assert plain_ok == plain, f"{command}: no plain run succeeded on {sorted(plain - plain_ok)}"
    never = [(o, v) for o, a in options(parser)[1] if o in chosen for v in a.choices
             if (o, v) not in choices_ok]
    assert not never, f"{command}: choice values that never succeeded: {never}"
    # Every optional option works on at least one kind of input: its sample value is a real one.
    _, opts = options(parser)
    dead = [o for o, a in opts if not a.required and not a.choices and o not in ALWAYS and o not in succeeded]
    assert not dead, f"{command}: options that never succeeded on any input kind: {dead}"


def test_simulate_to_stdout_pipes_into_calibrate_in_process(kinds, tmp_path, monkeypatch):
    """simulate without -o prints the CSV only (its report is on stderr); calibrate reads it from '-'."""
    urdf = ROBOTS / "ur5e.urdf"
    rc, csv, err = run(["simulate", urdf, "--perturb", "1e-3", "--noise", "1e-5", "--samples", "20"])
    assert rc == 0 and csv.startswith("# ") and "q1,q2" in csv and "poe2dh: simulated 20 poses" in err
    assert csv.count("\n") == 20 + 4  # comment, length and angle unit comments, header, 20 rows
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(csv.encode())))
    out_file = tmp_path / "actual.json"
    rc, out, err = run(["calibrate", urdf, "--measurements", "-", "-o", out_file])
    assert rc == 0, err
    assert "20 measurements" in out and out_file.read_text().lstrip().startswith("{")
    # -o - puts the table on stdout, so the report moves to stderr.
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(csv.encode())))
    rc, out, err = run(["calibrate", urdf, "--measurements", "-", "-o", "-", "--format", "json"])
    assert rc == 0 and out == out_file.read_text(), err
    assert json.loads(err)["samples"] == 20


@pytest.mark.parametrize("command", sorted(c for c, p in SUBCOMMANDS.items()
                                          if "--samples" in dict(options(p)[1])))
def test_samples_beyond_any_use_are_refused(command, kinds):
    """--samples 1e20 used to reach numpy ('Maximum allowed dimension exceeded', exit 70)."""
    parser = SUBCOMMANDS[command]
    pos, opts = options(parser)
    kind = kinds[0]
    case = Case(Path(tempfile.mkdtemp(dir=kind.measurements.parent)), command)
    argv = [command] + [kind.path] * len(pos)
    for o, a in opts:
        if a.required:
            argv += sample(o, kind, case)
    if command == "convert":
        argv.append("--verify")
    rc, out, err = run(argv + ["--samples", str(10 ** 20)])
    assert rc == 2 and err.startswith("poe2dh: error: --samples must be at most"), err


def test_measurements_from_stdin_are_checked_and_named(monkeypatch, tmp_path):
    urdf = ROBOTS / "ur5e.urdf"
    for data, needle in [(b"", "empty"), (b"\0\1", "binary"), (b"q1,x\n", "missing column"),
                         (b"\xff\xfe", "UTF-8")]:
        monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(data)))
        rc, out, err = run(["calibrate", urdf, "--measurements", "-", "-o", tmp_path / "x.json"])
        assert rc == 2 and err.startswith("poe2dh: error: <stdin>") and needle in err, err
        assert not (tmp_path / "x.json").exists()
    # The file bound holds for a stream too, without reading all of it.
    from poe2dh.textio.files import MAX_BYTES

    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(b"1" * (MAX_BYTES + 10))))
    rc, out, err = run(["calibrate", urdf, "--measurements", "-", "-o", tmp_path / "x.json"])
    assert rc == 2 and "<stdin>" in err and "byte limit" in err, err


def test_simulate_pipe_into_calibrate_for_real(tmp_path):
    """One real pipeline: poe2dh simulate ... | poe2dh calibrate NOMINAL --measurements -."""
    cmd = [sys.executable, "-m", "poe2dh.cli"]
    urdf = str(ROBOTS / "scara.urdf")
    sim = subprocess.Popen(cmd + ["simulate", urdf, "--perturb", "1e-3", "--noise", "1e-6", "--samples", "30"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    cal = subprocess.run(cmd + ["calibrate", urdf, "--measurements", "-", "-o", str(tmp_path / "actual.json")],
                         stdin=sim.stdout, capture_output=True, text=True, timeout=120)
    sim.stdout.close()
    sim_err = sim.stderr.read().decode()
    assert sim.wait(timeout=60) == 0, sim_err
    assert cal.returncode == 0, cal.stderr
    assert "simulated 30 poses" in sim_err
    assert "30 measurements" in cal.stdout and (tmp_path / "actual.json").stat().st_size > 0
