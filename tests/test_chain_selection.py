"""Choosing the chain in a tree: the default tip, mimic joints, several tool frames, compare's --base/--tip."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import pytest

from poe2dh.errors import InputError
from poe2dh.formats.urdf.reader import InputNote, load_chain

DATA = Path(__file__).parent / "data"


def _suggested(path):
    with pytest.raises(InputError) as e:
        load_chain(str(path))
    m = re.search(r"ending at (.*); pass --tip", str(e.value))
    return m.group(1).split(", ") if m else []


def test_default_tip_stops_before_mimic_joints():
    path = DATA / "mimic_gripper.urdf"
    chain = load_chain(str(path))  # the unique longest chain without a mimic joint
    assert chain.tip_link == "l_finger"
    assert chain.model.names == ("shoulder", "elbow", "l_finger_joint")


def test_mimic_error_names_the_link_before_it():
    path = DATA / "mimic_gripper.urdf"
    with pytest.raises(InputError, match=r"'r_finger_joint'.*mimic.*--tip palm\b"):
        load_chain(str(path), tip="r_tip")
    with pytest.raises(InputError, match=r"'l_tip_joint'.*mimic.*--tip l_finger\b"):
        load_chain(str(path), tip="l_tip")
    load_chain(str(path), tip="palm")  # the advice works


def test_several_fixed_children_are_listed():
    with pytest.warns(InputNote, match=r"wrist_3_link.*several fixed children \(ee_link, tool0\)"):
        chain = load_chain(str(DATA / "two_tool_frames.urdf"))
    assert chain.tip_link == "wrist_3_link"
    with warnings.catch_warnings():
        warnings.simplefilter("error", InputNote)
        assert load_chain(str(DATA / "two_tool_frames.urdf"), tip="tool0").tip_link == "tool0"


def test_every_suggested_tip_of_example_robot_data_loads(erd):
    """Every end that 'pass --tip' proposes on the stock robots is a chain poe2dh converts."""
    tried = 0
    for path in sorted(erd.glob("*/*/*.urdf")):
        if "<mimic" not in path.read_text(errors="replace"):
            continue  # only mimic joints made a suggested tip unloadable
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                load_chain(str(path))
            continue
        except InputError as e:
            if "pass --tip" not in str(e):
                continue
        for tip in _suggested(path):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                load_chain(str(path), tip=tip)
            tried += 1
    assert tried >= 20


def _cli(capsys, *args):
    from poe2dh.cli import main

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rc = main([str(a) for a in args])
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_compare_selects_the_chain_of_both_inputs(tmp_path, capsys):
    src = DATA / "two_tool_frames.urdf"
    export = tmp_path / "dh.urdf"
    assert _cli(capsys, "convert", src, "--tip", "tool0", "--format", "urdf", "-o", export)[0] == 0
    assert 'link name="tool0"' in export.read_text() and 'link name="base"' in export.read_text()
    rc, out, _ = _cli(capsys, "compare", src, export, "--tip", "tool0")
    assert rc == 0, out
    assert "chains: A base -> tool0; B base -> tool0" in out
    # The default tips differ (A stops at wrist_3_link, the export ends at tool0): say so, naming both.
    rc, out, _ = _cli(capsys, "compare", src, export)
    assert rc == 1 and "A base -> wrist_3_link; B base -> tool0" in out and "tip links differ" in out


def test_compare_tip_b_for_the_second_input(capsys):
    src = DATA / "two_tool_frames.urdf"
    rc, out, _ = _cli(capsys, "compare", src, src, "--tip", "ee_link", "--tip-b", "tool0", "--free-tool",
                          "--samples", "100")
    assert rc == 0, out
    assert "A base -> ee_link; B base -> tool0" in out
    rc, _, err = _cli(capsys, "compare", src, src, "--tip", "nowhere")
    assert rc == 2 and "--tip 'nowhere' is not a link" in err


def test_compare_chain_options_need_a_urdf(tmp_path, capsys):
    table = tmp_path / "t.json"
    assert _cli(capsys, "convert", DATA / "two_tool_frames.urdf", "--format", "json", "-o", table)[0] == 0
    rc, _, err = _cli(capsys, "compare", table, table, "--tip", "tool0")
    assert rc == 2 and "URDF" in err
    rc, _, err = _cli(capsys, "compare", DATA / "two_tool_frames.urdf", table, "--tip-b", "tool0")
    assert rc == 2 and "--tip-b" in err
    # A URDF against its own D-H table: --tip applies to the URDF only.
    rc, out, _ = _cli(capsys, "convert", DATA / "two_tool_frames.urdf", "--tip", "tool0", "--format", "json",
                      "-o", table, "--force")
    rc, out, _ = _cli(capsys, "compare", DATA / "two_tool_frames.urdf", table, "--tip", "tool0")
    assert rc == 0, out
