"""A second zoo: every hinge/slide chain of every MJCF model gymnasium-robotics ships, against MuJoCo itself.

gymnasium-robotics' models (the Shadow hand and its manipulation scenes, the Fetch robot, the Adroit
hands with two top-level <default> blocks, the Franka kitchen whose includes leave the model's
folder, point and ant mazes) are MJCF no test here was written for.  Chains: from MuJoCo's own
compile of each file by path (``MjModel.from_xml_path``, which opens the file, its includes and
meshes itself: nothing of poe2dh's reader), one per leaf body, from the last body above it that
moves on a ball or free joint (or the world) to the leaf, kept when it has a hinge or slide joint,
one per (joint sequence, last moving body).  Each goes through ``load`` (with ``--root`` on the
package, as a user would pass for the kitchen) and its POE model and D-H table must have MuJoCo's
FK (mj_kinematics on that own compile) to 1e-12 of the reach (the D-H table: or its documented
error bound, near-parallel axes).  gymnasium-robotics' copies of gymnasium's models (envs/mujoco)
are left to test_mjcf.
"""

from __future__ import annotations

import functools
import importlib.util
import warnings
from pathlib import Path

import numpy as np
import pytest

from poe2dh.conversion.standard import error_bound
from poe2dh.core.dh import fk as dh_fk
from poe2dh.core.poe import fk as poe_fk, length_scale
from poe2dh.io import convert, load

mujoco = pytest.importorskip("mujoco", reason="mujoco is a test dependency (pip install -e '.[test]')")

from poe2dh.checks.mujoco import mujoco_fk  # noqa: E402  (needs mujoco)

TOL = 1e-12
SAMPLES = 12


def _package() -> Path | None:
    spec = importlib.util.find_spec("gymnasium_robotics")  # found, not imported (its import registers envs)
    return None if spec is None or spec.origin is None else Path(spec.origin).parent


@functools.lru_cache(maxsize=None)
def _own(path: str):
    """MuJoCo's own compile of the file by path, or None when MuJoCo refuses it (a part, not a model)."""
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(lambda msg: None)  # its deprecation notes (settotalmass), not a log file
    try:
        return mujoco.MjModel.from_xml_path(path)
    except ValueError:
        return None
    finally:
        mujoco.set_mju_user_warning(previous)


def _name(m, b: int) -> str:
    return "world" if b == 0 else (mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) or f"body#{b}")


def _chains(m) -> list[tuple[str, str, tuple]]:
    """(base body, tip body, joint names) of every chain of MuJoCo's compiled model, as the module docstring says."""
    movable = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
    joints = lambda b: range(m.body_jntadr[b], m.body_jntadr[b] + m.body_jntnum[b])  # noqa: E731
    parents = set(int(p) for p in m.body_parentid[1:])
    out, seen = [], set()
    for leaf in range(1, m.nbody):
        if leaf in parents:
            continue
        path, b = [], leaf
        while b:
            path.append(b)
            b = int(m.body_parentid[b])
        path.reverse()
        base = max([0] + [b for b in path if any(int(m.jnt_type[j]) not in movable for j in joints(b))])
        chain = path[path.index(base) + 1:] if base else path
        js = tuple(j for b in chain for j in joints(b))
        if not js:
            continue
        key = (js, max(b for b in chain if m.body_jntnum[b]))
        if key in seen:
            continue
        seen.add(key)
        names = tuple(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) or
                      f"{_name(m, int(m.jnt_bodyid[j]))}:joint{j - m.body_jntadr[m.jnt_bodyid[j]]}" for j in js)
        out.append((_name(m, base), _name(m, leaf), names))
    return out


def _models() -> list[Path]:
    pkg = _package()
    if pkg is None:
        return []
    return [p for p in sorted((pkg / "envs").glob("**/*.xml")) if "mujoco" not in p.relative_to(pkg).parts[:2]
            and "<mujocoinclude" not in p.read_text(errors="replace")[:4000]]


MODELS = _models()


def test_second_zoo_is_there_and_big_enough():
    if _package() is None:
        pytest.skip("gymnasium-robotics is a test dependency (pip install -e '.[test]')")
    chains = sum(len(_chains(m)) for m in map(_own, map(str, MODELS)) if m is not None)
    assert len(MODELS) >= 25 and chains >= 100, (len(MODELS), chains)


@pytest.mark.parametrize("path", MODELS, ids=[str(p.relative_to(p.parents[2])) for p in MODELS])
def test_every_chain_is_mujocos(path):
    m = _own(str(path))
    if m is None:
        pytest.skip("MuJoCo itself refuses this file (a part of a model)")
    rng = np.random.default_rng(7)
    for base, tip, names in _chains(m):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            src = load(str(path), base=base, tip=tip, roots=(_package(),))
            conv = convert(src, warn=False)
        assert src.model.names == names, (tip, src.model.names, names)
        Q = src.chain.lower + (src.chain.upper - src.chain.lower) * rng.random((SAMPLES, len(names)))
        T = mujoco_fk(m, base, tip, Q)
        L = length_scale(src.model)
        poe = float(np.abs(poe_fk(src.model, Q) - T).max()) / L
        dh = float(np.abs(dh_fk(conv.dh, Q) - T).max()) / L
        assert poe <= TOL and dh <= max(TOL, 2 * error_bound(conv) / L), (tip, poe, dh)
