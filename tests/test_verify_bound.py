"""verify holds the D-H table to its documented bound when near-parallel axes put the tolerance out of reach.

The two URDFs are as exact as a standard D-H table allows (a rounded rpy leaves
two axes 1e-9 rad from parallel); verify must pass them and name the limit, and
still fail a table or a loader that really disagrees with Pinocchio.
"""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import pytest

from poe2dh.conversion.standard import rotation_bound
from poe2dh.io import convert
from poe2dh.errors import ConditioningWarning
from poe2dh.io import Source, load
from poe2dh.checks.verify import verify_source

DATA = Path(__file__).parent / "data"


def _verify(path, conv=None, src=None):
    src = src or load(str(path))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConditioningWarning)
        conv = conv or convert(src.model)
        return verify_source(src, conv, samples=200), conv


@pytest.mark.parametrize("name, limit", [("near_parallel_tool.urdf", "joint 2 ('pitch') and the tool z-axis"),
                                         ("near_parallel_hobby.urdf", "joint 3 ('j3') and joint 4 ('j4')")])
def test_within_bound_passes_and_names_the_limit(name, limit):
    rep, conv = _verify(DATA / name)
    # The table misses 1e-9 (what the old verify failed on) but stays within the bound.
    assert rep.dh.max_position_relative > 1e-9 or rep.dh.max_rotation > 1e-9
    assert rep.dh.max_rotation <= rotation_bound(conv)
    assert rep.ok and rep.within_bound_only
    text = rep.to_text()
    assert "no standard D-H table does better than" in text and limit in text


def test_rotation_bound_covers_the_tilt():
    rep, conv = _verify(DATA / "near_parallel_tool.urdf")
    tilt = rep.dh.max_rotation  # 3.2e-9 rad: pi/2 - 1.57079633
    assert 3e-9 < tilt < 3.4e-9
    assert rotation_bound(conv) >= tilt


@pytest.mark.parametrize("name", ["near_parallel_tool.urdf", "near_parallel_hobby.urdf"])
def test_mutated_table_still_fails(name):
    src = load(str(DATA / name))
    _, conv = _verify(DATA / name)
    joints = conv.dh.joints.copy()
    joints[0, 3] += 1e-6 * conv.length_scale  # a = 1e-6 x reach off: far above the bound
    bad = dataclasses.replace(conv, dh=dataclasses.replace(conv.dh, joints=joints))
    rep, _ = _verify(DATA / name, conv=bad, src=src)
    assert not rep.ok


def test_loader_dropping_a_fixed_joint_fails(tmp_path):
    path = DATA / "near_parallel_tool.urdf"
    src = load(str(path))
    text = path.read_text().replace('xyz="0.09 0 -0.02" rpy="-1.57079633 0 0"', 'xyz="0 0 0" rpy="0 0 0"')
    assert text != path.read_text()
    dropped = tmp_path / "dropped.urdf"
    dropped.write_text(text)
    # The model as a loader that skipped the fixed gripper joint would read it; Pinocchio reads the original.
    fake = Source(load(str(dropped)).model, "urdf", str(path), src.chain)
    rep, _ = _verify(path, src=fake)
    assert not rep.ok
    assert rep.poe.max_position_relative > 1e-3
