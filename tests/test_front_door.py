"""What Pinocchio, yourdfpy and Drake read without risk, poe2dh reads too; Pinocchio still checks it.

Each file in tests/data/front_door_*.urdf and off_chain_ball.urdf was refused before; each must
load, and verify against Pinocchio's own parse of the (repaired) text.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from poe2dh.io import convert
from poe2dh.errors import InputError
from poe2dh.io import load
from poe2dh.formats.urdf.reader import load_chain
from poe2dh.checks.verify import verify_source

DATA = Path(__file__).parent / "data"
ACCEPTED = ["front_door_undeclared_drake.urdf", "front_door_xml_version_0.urdf", "front_door_trailing_nul.urdf",
            "front_door_implicit_world.urdf", "off_chain_ball.urdf"]


@pytest.mark.parametrize("name", ACCEPTED)
def test_accepted_and_verified_by_pinocchio(name):
    src = load(str(DATA / name))
    assert (src.model.base_link, src.model.tip_link) == ("world", "tool")
    assert src.model.names == ("j1", "j2")
    rep = verify_source(src, convert(src.model), samples=50)
    assert rep.oracle.startswith("pinocchio-urdf") and rep.ok, rep.to_text()


def test_any_xml_version_is_read_as_1_0(tmp_path):
    """Formerly tests/data/bad/urdf_xml_version_2.urdf: urdfdom ignores the version, so poe2dh does too."""
    text = (DATA / "front_door_xml_version_0.urdf").read_text().replace('version="0.0"', 'version="2.0"')
    p = tmp_path / "v2.urdf"
    p.write_text(text)
    assert load_chain(str(p)).model.names == ("j1", "j2")


def test_same_robot_whatever_the_front_door():
    """Every repaired file reads as the same chain as the well-formed one (the repairs add nothing)."""
    import numpy as np

    ref = load_chain(str(DATA / "front_door_implicit_world.urdf").replace("implicit_world", "xml_version_0"))
    for name in ACCEPTED:
        m = load_chain(str(DATA / name)).model
        assert np.array_equal(m.twists, ref.model.twists) and np.array_equal(m.M, ref.model.M)


def test_unknown_type_on_the_chain_is_still_refused(tmp_path):
    text = (DATA / "off_chain_ball.urdf").read_text()
    with pytest.raises(InputError, match=r"'cable_joint'.*unknown joint type 'ball'.*--tip upper"):
        load_chain(str(DATA / "off_chain_ball.urdf"), tip="cable")
    # drake:joint universal on the chain: named too
    with pytest.raises(InputError, match=r"'camera_joint'.*unknown joint type 'universal'"):
        load_chain(str(DATA / "off_chain_ball.urdf"), tip="camera")
    assert text


@pytest.mark.parametrize("body, fragment", [
    (b"<robot name='x'><link name='a'/>\0<link name='b'/></robot>", "NUL"),  # NUL inside: binary
    (b'<?xml version="1.0"?><!DOCTYPE robot [<!ENTITY e "x">]><robot name="x"/>', "DOCTYPE"),
])
def test_still_refused(tmp_path, body, fragment):
    p = tmp_path / "x.urdf"
    p.write_bytes(body)
    with warnings.catch_warnings(), pytest.raises(InputError, match=fragment):
        load(str(p))


def test_empty_robot_says_so(erd):
    # example-robot-data's ur3.urdf is an empty <robot> (was: "the joints form a cycle")
    with pytest.raises(InputError, match="no <link> elements"):
        load_chain(str(erd / "ur_description/urdf/ur3.urdf"))
