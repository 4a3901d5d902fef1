"""Start-up stays light, and the URDF reader's own XML pass reads every joint as yourdfpy does.

``import poe2dh.cli`` and a whole ``poe2dh convert robot.urdf`` run in a fresh
interpreter must not import Pinocchio, SciPy, Matplotlib, MuJoCo, yourdfpy or
trimesh (each costs 0.1-0.8 s of start-up): checked on ``sys.modules`` in a
subprocess.  The reader takes joint origins and axes from its own pass; the
optional strict mode has yourdfpy (an independent URDF parser) read the same
file and requires the same origin and axis, bit for bit, for every joint of
the chain: checked on every bundled and example-robot-data URDF.
"""

from __future__ import annotations

import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from conftest import erd_robots_dir
from poe2dh.errors import InputError
from poe2dh.formats.urdf.reader import load_chain

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("pinocchio", "scipy", "matplotlib", "mujoco", "yourdfpy", "trimesh")


def _imported_after(code: str) -> list[str]:
    probe = f"import sys\n{code}\nprint([m for m in {HEAVY!r} if m in sys.modules])"
    run = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True, cwd=ROOT)
    return eval(run.stdout.strip().splitlines()[-1])


def test_import_cli_loads_no_heavy_module():
    assert _imported_after("import poe2dh.cli") == []


def test_convert_urdf_in_process_loads_no_heavy_module(tmp_path):
    out = tmp_path / "ur5e.json"
    code = (f"from poe2dh.cli import main\nassert main(['convert', {str(ROOT / 'robots' / 'ur5e.urdf')!r}, "
            f"'-o', {str(out)!r}]) == 0")
    assert _imported_after(code) == []
    assert out.stat().st_size > 0  # the command did run


def _urdfs():
    files = sorted((ROOT / "robots").glob("*.urdf"))
    erd = erd_robots_dir()
    return files + (sorted(erd.glob("**/*.urdf")) if erd is not None else [])


def test_own_pass_reads_every_chain_as_yourdfpy():
    """strict=True raises if yourdfpy reads any chain joint's origin or axis differently (to the bit)."""
    pytest.importorskip("yourdfpy")
    checked = 0
    for path in _urdfs():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                load_chain(str(path), strict=True)
            except InputError as e:
                # several roots or no movable joint by default: not a chain to compare (never a mismatch)
                assert "yourdfpy" not in str(e), e
                continue
        checked += 1
    assert checked >= 10


def test_strict_mode_refuses_what_yourdfpy_cannot_read(tmp_path):
    pytest.importorskip("yourdfpy")
    text = (ROOT / "robots" / "scara.urdf").read_text(encoding="utf-8")
    bad = text.replace("<robot name=\"scara\">", "<robot name=\"scara\">\n  <link name=\"extra\"><inertial>"
                       "<mass value=\"heavy\"/></inertial></link>", 1)
    assert bad != text
    path = tmp_path / "bad_inertial.urdf"
    path.write_text(bad, encoding="utf-8")
    good = load_chain(str(ROOT / "robots" / "scara.urdf"))
    ends = dict(base=good.base_link, tip=good.tip_link)  # the extra link is a second root
    assert np.array_equal(load_chain(str(path), **ends).model.twists, good.model.twists)  # kinematics unaffected
    with pytest.raises(InputError, match="yourdfpy could not read"):
        load_chain(str(path), strict=True, **ends)
