"""Start-up stays light: each input kind loads only its own reader's libraries; URDF goes through yourdfpy.

``import poe2dh.cli`` in a fresh interpreter imports none of Pinocchio, SciPy, Matplotlib, MuJoCo,
yourdfpy or trimesh (each costs 0.1-1.5 s of start-up).  A whole ``poe2dh convert`` of a D-H table or a
POE file imports none of them either; of a URDF, yourdfpy (its reader; trimesh comes with it) and not
MuJoCo, Pinocchio or Matplotlib; of an MJCF, MuJoCo (its parser) and not yourdfpy, trimesh, SciPy,
Pinocchio or Matplotlib.  Checked on ``sys.modules`` in a subprocess.  The URDF reader takes every joint
origin and axis from yourdfpy: a yourdfpy that reads them differently gives a different chain.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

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


#: input -> (libraries its convert must load, libraries it must not)
INPUTS = {
    "dh table": (ROOT / "tests" / "data" / "vendor" / "ur5e_dh.csv", set(), set(HEAVY)),
    "POE file": (ROOT / "robots" / "puma560_nominal_poe.txt", set(), set(HEAVY)),
    "URDF": (ROOT / "robots" / "ur5e.urdf", {"yourdfpy"}, {"pinocchio", "matplotlib", "mujoco"}),
    "MJCF": (ROOT / "tests" / "data" / "mjcf" / "ur5e.xml", {"mujoco"},
             {"pinocchio", "scipy", "matplotlib", "yourdfpy", "trimesh"}),
}


@pytest.mark.parametrize("kind", sorted(INPUTS))
def test_convert_loads_only_its_readers_libraries(tmp_path, kind):
    path, needed, barred = INPUTS[kind]
    if kind == "MJCF":
        pytest.importorskip("mujoco")
    out = tmp_path / "table.json"
    code = (f"from poe2dh.cli import main\nassert main(['convert', {str(path)!r}, '-o', {str(out)!r}]) == 0")
    loaded = set(_imported_after(code))
    assert out.stat().st_size > 0  # the command did run
    assert needed <= loaded and not (barred & loaded), (kind, sorted(loaded))


def test_joint_origins_and_axes_come_from_yourdfpy(monkeypatch):
    """A yourdfpy that reads every origin 1 mm further along x and every axis as z gives that chain."""
    import yourdfpy

    path = str(ROOT / "robots" / "scara.urdf")
    honest = load_chain(path)
    parse_origin = yourdfpy.URDF._parse_origin

    def shifted(el):
        T = parse_origin(el)
        if T is not None:
            T = T.copy()
            T[0, 3] += 1e-3
        return T

    monkeypatch.setattr(yourdfpy.URDF, "_parse_origin", staticmethod(shifted))
    monkeypatch.setattr(yourdfpy.URDF, "_parse_axis", staticmethod(lambda el: np.array([0.0, 0.0, 1.0])))
    moved = load_chain(path)
    assert len(moved.frames) == len(honest.frames) >= 4
    for (name, origin, axis), (_, origin0, axis0) in zip(moved.frames, honest.frames):
        assert origin[0, 3] == origin0[0, 3] + 1e-3, name
        assert (axis is None) == (axis0 is None) and (axis is None or np.array_equal(axis, [0.0, 0.0, 1.0])), name
    assert not np.array_equal(moved.model.twists, honest.model.twists)


def test_what_yourdfpy_cannot_read_is_refused(tmp_path):
    """yourdfpy reads the whole file: a malformed number anywhere (here a link's mass) is refused, naming the file."""
    text = (ROOT / "robots" / "scara.urdf").read_text(encoding="utf-8")
    bad = text.replace("<robot name=\"scara\">", "<robot name=\"scara\">\n  <link name=\"extra\"><inertial>"
                       "<mass value=\"heavy\"/></inertial></link>", 1)
    assert bad != text
    path = tmp_path / "bad_inertial.urdf"
    path.write_text(bad, encoding="utf-8")
    good = load_chain(str(ROOT / "robots" / "scara.urdf"))
    with pytest.raises(InputError, match=rf"{path}: yourdfpy could not read the URDF: .*'heavy'"):
        load_chain(str(path), base=good.base_link, tip=good.tip_link)
