"""Files written read back as the same robot, byte for byte on a second pass; exact scales; matrix headers."""

from __future__ import annotations

from dataclasses import replace
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from poe2dh import cli
import poe2dh.io as exporters
from poe2dh.core.dh import DHModel, fk as dh_fk
from poe2dh.errors import InputError
from poe2dh.io import convert, load
from poe2dh.core.poe import fk as poe_fk
from poe2dh.formats.poe_matrix import matrix_text
from poe2dh.formats.poe_json import poe_json_text

DATA = Path(__file__).resolve().parent / "data"
ROBOTS = Path(__file__).resolve().parents[1] / "robots"


def run(*argv):
    assert cli.main([str(a) for a in argv]) == 0


# ----------------------------------------------------------------------------- scale within rounding of 1

#: A twist scaled by this is off unit length by ~2**-49 whatever the platform's rounding of the axis before:
#: beyond the last bits of any |w| a reader computes, inside the conversion's 16 eps snap of a scale to 1.
NUDGE = 1 + 2**-50


def _exact_norm2(v) -> Fraction:
    """|v|^2 of float components in exact rational arithmetic: no platform rounding in the precondition."""
    return sum(Fraction(float(x)) ** 2 for x in v)


def _nudged(model, i: int):
    """The model with joint i's twist scaled by NUDGE, after checking the precondition that builds."""
    twists = model.twists.copy()
    twists[i] *= NUDGE
    w2 = _exact_norm2(twists[i, :3])
    assert 1 < w2 < (1 + Fraction(16, 2**52)) ** 2, float(w2 - 1)  # off 1, and within the snap
    return replace(model, twists=twists)


def test_urdf_scale_within_rounding_of_one_is_one():
    src = load(str(DATA / "scale_ulp.urdf"))
    for model in (src.model, _nudged(src.model, 0)):  # as read (rotated axis), and explicitly off unit length
        dh = convert(model).dh
        assert dh.scale[0] == 1.0  # exactly
        assert '"scale": 1.0,' in exporters.export(dh, "json")
        for fmt in ("urdf", "rtb", "matlab"):  # these refuse any scale != 1
            assert exporters.export(dh, fmt).strip()


def test_table_with_generic_alpha_keeps_exact_scales():
    src = load(str(DATA / "scale_ulp.csv"))
    assert np.all(convert(src.model).dh.scale == 1.0)  # re-derived: still exact
    assert np.all(convert(src).dh.scale == 1.0)
    assert np.all(convert(_nudged(src.model, 1)).dh.scale == 1.0)
    assert exporters.export(convert(src).dh, "urdf").strip()


def test_scale_written_within_rounding_of_one_reads_as_one(tmp_path):
    text = exporters.export(convert(load(str(DATA / "scale_ulp.csv")).model).dh, "json")
    p = tmp_path / "a.json"
    p.write_text(text.replace('"scale": 1.0', '"scale": 0.9999999999999999', 1))
    assert load(str(p)).dh.scale[0] == 1.0


def test_scale_error_prints_a_plain_float():
    dh = DHModel(np.zeros(4), np.array([[0.0, 0.1, 0.2, 0.3]]), np.zeros(2), ("R",), scale=np.array([2.5]),
                 names=("j1",))
    for fmt in ("urdf", "rtb", "matlab"):
        with pytest.raises(InputError) as e:
            exporters.export(dh, fmt)
        assert "has scale 2.5;" in str(e.value) and "np." not in str(e.value)


# ----------------------------------------------------------------------------- second read and write

@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize("angles", ["rad", "deg"])
@pytest.mark.parametrize("fmt", ["json", "csv", "yaml"])
def test_convert_of_its_own_table_is_byte_identical(fmt, convention, angles, tmp_path):
    a, b = tmp_path / f"a.{fmt}", tmp_path / f"b.{fmt}"
    run("convert", ROBOTS / "ur5e.urdf", "--format", fmt, "--convention", convention, "--angles", angles, "-o", a)
    run("convert", a, "--format", fmt, "--convention", convention, "--angles", angles, "-o", b)
    assert b.read_text() == a.read_text()


@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize("angles", ["rad", "deg"])
@pytest.mark.parametrize("fmt", ["json", "csv", "yaml"])
def test_convert_of_a_generic_table_is_byte_identical(fmt, convention, angles, tmp_path):
    # table -> POE -> table changed the last digits, and degrees read with math.radians too
    a, b = tmp_path / f"a.{fmt}", tmp_path / f"b.{fmt}"
    opts = ("--format", fmt, "--convention", convention, "--angles", angles)
    run("convert", DATA / "scale_ulp.csv", *opts, "-o", a)
    run("convert", a, *opts, "-o", b)
    assert b.read_text() == a.read_text()


@pytest.mark.parametrize("kind,form", [("txt", "base"), ("txt", "tool"), ("json", "base"), ("json", "tool"),
                                       ("json", "local")])
def test_poe_files_read_and_written_again_are_byte_identical(kind, form, tmp_path):
    a = tmp_path / f"a.{kind}"
    run("dh2poe", DATA / "scale_ulp.csv", "--form", form, "--format", kind, "-o", a)
    back = load(str(a), types="RR" if kind == "txt" else None)
    again = matrix_text(back.model, form) if kind == "txt" else poe_json_text(back.model, form)
    assert again == a.read_text()


# ----------------------------------------------------------------------------- matrix form and unit headers

def test_tool_form_matrix_says_so_and_reads_back_as_the_same_robot(tmp_path, rng):
    table, t = tmp_path / "ur5e.json", tmp_path / "t.txt"
    run("convert", ROBOTS / "ur5e.urdf", "--format", "json", "-o", table)
    run("dh2poe", table, "--form", "tool", "--format", "txt", "-o", t)
    text = t.read_text()
    assert "# form: tool\n" in text and "# length_unit: m\n" in text
    Q = rng.uniform(-np.pi, np.pi, (50, 6))
    T_ref = dh_fk(load(str(table)).dh, Q)
    back = load(str(t))
    assert back.model.length_unit == "m"
    assert np.abs(poe_fk(back.model, Q) - T_ref).max() < 1e-12
    # the same numbers without the form line are a base-form model: another robot
    bare = tmp_path / "bare.txt"
    bare.write_text(text.replace("# form: tool\n", ""))
    assert np.abs(poe_fk(load(str(bare)).model, Q) - T_ref).max() > 1e-3


def test_matrix_unit_header_survives_and_an_empty_one_is_empty(tmp_path):
    src = load(str(DATA / "scale_ulp.csv"), unit="mm")
    p = tmp_path / "a.txt"
    p.write_text(matrix_text(src.model))
    assert "# length_unit: mm\n" in p.read_text()
    assert load(str(p)).model.length_unit == "mm"
    out = tmp_path / "t.txt"
    run("convert", p, "-o", out)
    assert "lengths in mm" in out.read_text()
    from dataclasses import replace

    q = tmp_path / "b.txt"
    q.write_text(matrix_text(replace(src.model, length_unit="")))
    assert "# length_unit:\n" in q.read_text()
    assert load(str(q)).model.length_unit == ""  # not the next line's text


def test_matrix_form_local_or_unknown_is_refused(tmp_path):
    text = matrix_text(load(str(DATA / "scale_ulp.csv")).model)
    for bad in ("local", "body"):
        p = tmp_path / f"{bad}.txt"
        p.write_text(text.replace("# form: base", f"# form: {bad}"))
        with pytest.raises(InputError, match="form"):
            load(str(p))
