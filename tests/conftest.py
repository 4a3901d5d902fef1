"""Shared fixtures: bundled robots, example-robot-data's URDFs, random generators."""

from __future__ import annotations

import os
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings

# The default run is deterministic: the same examples every time, so a red CI run
# means a change broke something, never that the dice found an old corner.
# POE2DH_HYPOTHESIS_EXPLORE=1 draws fresh examples (run it when hunting for bugs).
settings.register_profile("deterministic", derandomize=True, print_blob=True)
settings.register_profile("explore", derandomize=False, print_blob=True)
settings.load_profile("explore" if os.environ.get("POE2DH_HYPOTHESIS_EXPLORE") else "deterministic")


def _import_the_package() -> None:
    """Every poe2dh module, imported before the first test: Hypothesis draws some values from the
    literals of the project modules loaded at that moment, so without this a test's "deterministic"
    examples would depend on which tests ran before it (a selection, or another order)."""
    import importlib
    import pkgutil

    import poe2dh

    for mod in pkgutil.walk_packages(poe2dh.__path__, "poe2dh."):
        if mod.name.endswith("__main__"):  # runs the command line when imported
            continue
        try:
            importlib.import_module(mod.name)
        except ImportError:  # an optional extra that is not installed: its module is not loaded anywhere
            pass


_import_the_package()

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "robots"


def erd_robots_dir() -> Path | None:
    """example-robot-data's robots/ folder (installed from PyPI as a cmeel wheel), or None."""
    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError:
        return None
    p = Path(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))
    return p if p.is_dir() else None


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


@pytest.fixture(scope="session")
def erd():
    p = erd_robots_dir()
    if p is None:
        pytest.fail("example-robot-data is a test dependency (pip install -e '.[test]')")
    return p


def cli_run(*args, cwd=None):
    """poe2dh ARGS in this process (cli.main, what the console script calls) -> its exit status and output.

    In-process for speed (bulk checks); the process-level behaviour (exit codes of the interpreter,
    signals, pipes, start-up) is tested in subprocesses in test_hostile*.py and test_startup.py.
    A fresh warnings state per call, so a warning shows as in a new process.
    """
    import contextlib
    import io
    import subprocess
    import warnings

    from poe2dh import cli

    out, err = io.StringIO(), io.StringIO()
    here = os.getcwd()
    try:
        if cwd is not None:
            os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), warnings.catch_warnings():
            warnings.simplefilter("default")
            try:
                rc = cli.main([str(a) for a in args])
            except SystemExit as e:  # argparse: usage errors and --help
                rc = e.code if isinstance(e.code, int) else 0 if e.code is None else 2
    finally:
        os.chdir(here)
    return subprocess.CompletedProcess(["poe2dh", *map(str, args)], rc, out.getvalue(), err.getvalue())
