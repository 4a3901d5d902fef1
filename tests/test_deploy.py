"""From calibration to a deployed robot: --fix-scale, --as-revolute, --like, --urdf-output, robust losses.

References: Pinocchio (FK of URDFs), the vendors' published D-H tables
(UR5e, Panda, typed in below from the vendors' documentation), and the D-H
algebra of an x-flip written out here independently of poe2dh.signs.
"""

from __future__ import annotations

import difflib
import json
import math

import numpy as np
import pytest

from conftest import ROBOTS
from test_api import pinocchio_tool
from poe2dh import cli
from poe2dh.core import lie, poe
from poe2dh.core import dh as dhmod
from poe2dh.calibration.fit import calibrate
from poe2dh.calibration.measurements import perturb, simulate
from poe2dh.core.dh import DHModel
from poe2dh.errors import InputError
from poe2dh.core.poe import sample_configurations
from poe2dh.conversion.nearest import as_revolute, fk_change
from poe2dh.conversion.signs import like
from poe2dh.io import read_table
from poe2dh.formats.dh_json import from_dict
from poe2dh.formats.urdf.reader import load_chain
from poe2dh.formats.urdf.calibrated import calibrated_urdf

VENDOR = ROBOTS.parent / "tests" / "data" / "vendor"
H = math.pi / 2




def _rel_err(Ta, Tb, L):
    dp = np.linalg.norm(Ta[:, :3, 3] - Tb[:, :3, 3], axis=1).max() / L
    dr = np.linalg.norm(lie.log3(np.swapaxes(Ta[:, :3, :3], 1, 2) @ Tb[:, :3, :3]), axis=1).max()
    return max(dp, dr)


# --- 1. calibrate --fix-scale -------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["ur5e.urdf", "puma560_nominal_poe.txt", "panda.urdf"])
def test_fix_scale_cli_and_exports(name, tmp_path, capsys):
    src = str(ROBOTS / name)
    meas, actual = str(tmp_path / "m.csv"), str(tmp_path / "a.json")
    # the truth's scales are 1 (simulate --fix-scale), the robot calibrate --fix-scale fits
    assert cli.main(["simulate", src, "--perturb", "0.002", "--noise", "1e-5", "--samples", "40", "-o", meas,
                     "--fix-scale"]) == 0
    assert cli.main(["calibrate", src, "--measurements", meas, "-o", actual, "--fix-scale"]) == 0
    report = capsys.readouterr().out
    assert "joint scales: held at exactly 1 (--fix-scale)" in report
    doc = json.load(open(actual))
    table = from_dict(doc, actual)
    assert all(s == 1.0 for s in table.scale)  # exactly, not to rounding
    assert all(t == "R" for t in table.types) and all(p == 0.0 for p in table.pitch)
    for fmt in ("urdf", "rtb", "matlab"):
        assert cli.main(["convert", actual, "--format", fmt, "-o", str(tmp_path / f"out.{fmt}")]) == 0, fmt
    # the default still fits the scales, and says so; rtb then refuses
    assert cli.main(["calibrate", src, "--measurements", meas, "-o", str(tmp_path / "b.json")]) == 0
    assert "joint scales: fitted per joint" in capsys.readouterr().out
    fitted = from_dict(json.load(open(tmp_path / "b.json")), "b")
    assert any(s != 1.0 for s in fitted.scale)
    assert cli.main(["convert", str(tmp_path / "b.json"), "--format", "rtb"]) == 2


def test_fix_scale_reaches_noise_level():
    """With scales truly 1, --fix-scale fits fewer parameters and still predicts held-out poses to noise level."""
    chain = load_chain(str(ROBOTS / "ur5e.urdf"))
    g = np.random.default_rng(3)
    truth = perturb(chain.model, 1e-3, g, scale=False)
    noise = 1e-6
    Q = sample_configurations(chain.model, 80, g, chain.lower, chain.upper)
    cal = calibrate(chain.model, simulate(truth, Q, noise, rng=g), fix_scale=True)
    assert cal.converged and not any(n.endswith(".scale") for n in cal.names)
    Qh = sample_configurations(chain.model, 100, g, chain.lower, chain.upper)
    dp = np.linalg.norm(poe.fk(cal.actual, Qh)[:, :3, 3] - poe.fk(truth, Qh)[:, :3, 3], axis=1)
    assert dp.max() <= 2 * noise


# --- 2. convert --as-revolute ---------------------------------------------------------------------

def test_as_revolute_single_helical_joint():
    """One helical joint of pitch h about z: dropping it moves the tool by exactly h q along z, no rotation."""
    h, s = 0.3, 1.7
    M = np.eye(4)
    M[:3, 3] = [1.0, 0.5, 0.0]
    m = poe.POEModel(np.array([[0, 0, s, s * 0.2, 0, s * h]]), M, ("H",), ("screw",), length_unit="m")
    r = as_revolute(m)
    assert r.types == ("R",)
    _, scale, pitch = poe.normalised(r)
    assert pitch[0] == 0.0 and scale[0] == pytest.approx(s, rel=1e-15)
    Q = np.linspace(-1, 1, 21)[:, None]
    ch = fk_change(m, r, Q)
    assert ch.position == pytest.approx(h * s * 1.0, rel=1e-12) and ch.rotation <= 1e-15
    with pytest.raises(InputError, match=r"joint 1 \('screw'\) has pitch 0.3 m/rad, above --max-pitch 0.1"):
        as_revolute(m, max_pitch=0.1)


def test_as_revolute_cli_puma_actual(tmp_path, capsys):
    src = str(ROBOTS / "puma560_actual_poe.txt")
    assert cli.main(["convert", src, "--as-revolute", "--max-pitch", "1e-3"]) == 2
    err = capsys.readouterr().err
    assert "joint 3 ('joint3') has pitch 0.0796887 mm/rad" in err and err.count("\n") == 1  # one line, before any note
    out = str(tmp_path / "puma.py")
    assert cli.main(["convert", src, "--as-revolute", "--unit-scale", "--format", "rtb", "-o", out]) == 0
    err = capsys.readouterr().err
    # joint 6's pitch 2.874 mm/rad over |q6| <= pi: the tool moves by about pi * 2.874 = 9.03 mm or more
    val = float(err.split("max position ")[1].split()[0])
    assert 8.5 < val < 10.0, err
    assert cli.main(["convert", src, "--max-pitch", "1"]) == 2


# --- 3. convert --like ----------------------------------------------------------------------------

UR5E = {  # UR's published table: (theta, d, alpha, a) per joint, standard D-H
    "d": [0.1625, 0, 0, 0.1333, 0.0997, 0.0996], "a": [0, -0.425, -0.3922, 0, 0, 0],
    "alpha": [H, 0, 0, H, -H, 0]}
PANDA = {  # Franka's published table, modified D-H: (a_{i-1}, d_i, alpha_{i-1}); flange d = 0.107
    "a": [0, 0, 0, 0.0825, -0.0825, 0, 0.088], "d": [0.333, 0, 0.316, 0, 0.384, 0, 0],
    "alpha": [0, -H, H, H, -H, H, H]}


def test_like_ur5e_published_table(tmp_path, capsys):
    out = str(tmp_path / "ur.json")
    assert cli.main(["convert", str(ROBOTS / "ur5e.urdf"), "--like", str(VENDOR / "ur5e_dh.csv"),
                     "--format", "json", "-o", out]) == 0
    t = from_dict(json.load(open(out)), out)
    np.testing.assert_array_equal(t.joints[:, 0], 0.0)
    np.testing.assert_array_equal(t.joints[:, 1], UR5E["d"])
    np.testing.assert_array_equal(t.joints[:, 2], UR5E["alpha"])
    np.testing.assert_array_equal(t.joints[:, 3], UR5E["a"])
    Q = np.random.default_rng(0).uniform(-math.pi, math.pi, (200, 6))
    text = open(ROBOTS / "ur5e.urdf").read()
    assert _rel_err(dhmod.fk(t, Q), pinocchio_tool(text, "tool0", Q), 1.0) <= 1e-13


def test_like_panda_published_table(tmp_path):
    out = str(tmp_path / "panda.json")
    assert cli.main(["convert", str(ROBOTS / "panda.urdf"), "--tip", "panda_link8", "--like",
                     str(VENDOR / "panda_dh.csv"), "--format", "json", "--convention", "modified", "-o", out]) == 0
    doc = json.load(open(out))
    t = dhmod.to_modified(from_dict(doc, out))
    np.testing.assert_array_equal(t.joints[:, 0], PANDA["alpha"])
    np.testing.assert_array_equal(t.joints[:, 1], PANDA["a"])
    np.testing.assert_array_equal(t.joints[:, 2], 0.0)
    np.testing.assert_array_equal(t.joints[:, 3], PANDA["d"])
    np.testing.assert_array_equal(t.tool, [0, 0, 0, 0.107])
    Q = np.random.default_rng(1).uniform(-math.pi, math.pi, (200, 7))
    text = open(ROBOTS / "panda.urdf").read()
    assert _rel_err(dhmod.fk(t, Q), pinocchio_tool(text, "panda_link8", Q), 1.0) <= 1e-13


def _flipped(dh: DHModel, flips):
    """The test's own x-flip algebra: flip k turns row k by Rz(pi): (theta + pi, d, -alpha, -a), next theta + pi."""
    rows = np.vstack([dh.base, dh.joints]).copy()
    tool = dh.tool.copy()
    for k, f in enumerate(flips):
        if f:
            rows[k] = [rows[k, 0] + math.pi, rows[k, 1], -rows[k, 2], -rows[k, 3]]
            if k + 1 < len(rows):
                rows[k + 1, 0] += math.pi
            else:
                tool[0] += math.pi
    return DHModel(rows[0], rows[1:], tool, dh.types, dh.pitch, dh.scale, dh.names)


def test_like_recovers_random_flips():
    """Random generic tables, randomly x-flipped: like() finds the flips (values to rounding) and keeps FK."""
    g = np.random.default_rng(11)
    for _ in range(30):
        n = int(g.integers(2, 8))
        types = tuple(g.choice(["R", "P", "H"], n))
        rows = np.column_stack([g.uniform(-3, 3, n + 1), g.uniform(-1, 1, n + 1), g.uniform(0.2, 2.9, n + 1)
                                * g.choice([-1, 1], n + 1), g.uniform(0.1, 1, n + 1) * g.choice([-1, 1], n + 1)])
        pitch = np.where(np.array(types) == "H", g.uniform(-0.1, 0.1, n), 0.0)
        dh = DHModel(rows[0], rows[1:], g.uniform(-1, 1, 2), types, pitch, g.uniform(0.5, 2, n))
        flips = g.integers(0, 2, n + 1)
        ref = _flipped(dh, flips)
        got = like(dh, ref, 3.0)
        for a, b in ((got.base, ref.base), (got.joints, ref.joints), (got.tool, ref.tool)):
            # angles compared modulo 2 pi; lengths differ by far less than pi, so the same wrap leaves them
            assert np.abs(np.remainder(np.asarray(a) - np.asarray(b) + math.pi, 2 * math.pi) - math.pi).max() <= 1e-12
        Q = g.uniform(-1, 1, (50, n))
        assert _rel_err(dhmod.fk(got, Q), dhmod.fk(dh, Q), 3.0) <= 1e-13


def test_like_refuses_other_robots():
    with pytest.raises(InputError, match="reference has 6 joints, the model 7"):
        ref = read_table(str(VENDOR / "ur5e_dh.csv"))
        from poe2dh.conversion.standard import poe_to_dh

        like(poe_to_dh(load_chain(str(ROBOTS / "panda.urdf")).model), ref, 1.0)


# --- 4. calibrate --urdf-output -------------------------------------------------------------------

def test_urdf_output_fk_and_surgical_diff(tmp_path, capsys):
    src = ROBOTS / "panda.urdf"
    meas, actual, poe_out, urdf_out = (str(tmp_path / f) for f in ("m.csv", "a.json", "a.txt", "cal.urdf"))
    assert cli.main(["simulate", str(src), "--perturb", "0.003", "--noise", "1e-5", "--samples", "50", "-o", meas,
                     "--seed", "4", "--fix-scale"]) == 0
    assert cli.main(["calibrate", str(src), "--measurements", meas, "-o", actual, "--urdf-output", urdf_out]) == 2
    assert "needs --fix-scale" in capsys.readouterr().err
    assert not (tmp_path / "a.json").exists()
    assert cli.main(["calibrate", str(src), "--measurements", meas, "-o", actual, "--fix-scale",
                     "--urdf-output", urdf_out]) == 0
    new = open(urdf_out).read()
    old = open(src).read()
    cal = from_dict(json.load(open(actual)), actual)
    Q = np.random.default_rng(2).uniform(-2, 2, (100, 7))
    reach = poe.length_scale(load_chain(str(src)).model)
    assert _rel_err(pinocchio_tool(new, "panda_link8", Q), dhmod.fk(cal, Q), reach) <= 1e-12
    changed = [ln for ln in difflib.unified_diff(old.splitlines(), new.splitlines(), n=0, lineterm="")
               if ln[:1] in "+-" and not ln.startswith(("+++", "---"))]
    assert changed and all(ln[1:].strip().startswith("<origin ") for ln in changed), changed
    assert len(changed) == 2 * 8  # joints 1-7 and the flange joint panda_joint8, each one line out, one in
    # the hand's joints and every link are untouched
    assert old.count("<link") == new.count("<link") and old.count("<inertial") == new.count("<inertial")


def test_urdf_writer_tip_on_last_movable_joint(tmp_path):
    """No fixed joint after the last movable one: the tool offset has no URDF home unless it is on the axis."""
    chain = load_chain(str(ROBOTS / "panda.urdf"), tip="panda_link7")
    g = np.random.default_rng(5)
    truth = perturb(chain.model, 1e-3, g, scale=False)
    with pytest.raises(InputError, match="add a fixed tool joint"):
        calibrated_urdf(chain, truth)


# --- 5. robust losses, hold-out, report units -----------------------------------------------------

def test_robust_loss_lists_outliers_and_holdout():
    chain = load_chain(str(ROBOTS / "ur5e.urdf"))
    g = np.random.default_rng(8)
    truth = perturb(chain.model, 1e-3, g, scale=False)
    Q = sample_configurations(chain.model, 120, g, chain.lower, chain.upper)
    meas = simulate(truth, Q, 1e-5, rng=g)
    bad = [4, 50, 97]  # 0-based rows given a 5 mm position error
    p = meas.p.copy()
    p[bad] += [0.005, -0.003, 0.004]
    from dataclasses import replace

    meas = replace(meas, p=p)
    lin = calibrate(chain.model, meas, fix_scale=True)
    rob = calibrate(chain.model, meas, fix_scale=True, loss="soft_l1")
    assert rob.outliers == [b + 1 for b in bad]
    Qh = sample_configurations(chain.model, 100, g, chain.lower, chain.upper)
    e_lin = fk_change(truth, lin.actual, Qh).position
    e_rob = fk_change(truth, rob.actual, Qh).position
    assert e_rob < e_lin / 10
    assert "3 outlier pose(s)" in rob.to_text() and "measurement rows 5, 51, 98" in rob.to_text()
    ho = calibrate(chain.model, simulate(truth, Q, 1e-5, rng=g), fix_scale=True, holdout=0.25)
    assert ho.holdout_count == 30 and ho.samples == 90
    assert 1e-6 < ho.holdout.position_rms < 1e-4  # noise 1e-5 per axis
    assert "held-out residuals (30 poses not fitted)" in ho.to_text()
    with pytest.raises(InputError, match="--holdout"):
        calibrate(chain.model, meas, holdout=1.5)


def test_report_in_degrees_with_units(tmp_path, capsys):
    src = str(ROBOTS / "ur5e.urdf")
    meas = str(tmp_path / "m.csv")
    assert cli.main(["simulate", src, "--perturb", "0", "--noise", "0", "--samples", "40", "-o", meas]) == 0
    assert cli.main(["calibrate", src, "--measurements", meas, "-o", str(tmp_path / "a.json"), "--fix-scale",
                     "--angles", "deg"]) == 0
    out = capsys.readouterr().out
    row = next(ln for ln in out.splitlines() if ln.startswith("shoulder_pan_joint.alpha"))
    assert float(row.split()[1]) == pytest.approx(90.0, abs=1e-9) and " deg " in row
    row = next(ln for ln in out.splitlines() if ln.startswith("shoulder_pan_joint.d "))
    assert float(row.split()[1]) == pytest.approx(0.1625, abs=1e-12) and " m " in row


# --- calibrated tables keep the nominal's joint limits; -o names the table format -------------------

def _urdf_limits(path):
    """{joint: (lower, upper)} straight from the URDF's <limit> elements (ElementTree, not poe2dh)."""
    import xml.etree.ElementTree as ET

    out = {}
    for j in ET.parse(path).getroot().iter("joint"):
        lim = j.find("limit")
        if j.get("type") in ("revolute", "prismatic") and lim is not None:
            out[j.get("name")] = (float(lim.get("lower")), float(lim.get("upper")))
    return out


@pytest.mark.parametrize("name", ["stanford_arm.urdf", "panda.urdf"])
def test_calibrated_tables_carry_the_limits_in_every_table_format(name, tmp_path, capsys):
    src = str(ROBOTS / name)
    expected = _urdf_limits(src)
    meas = str(tmp_path / "m.csv")
    assert cli.main(["simulate", src, "--perturb", "0.002", "--noise", "1e-5", "--samples", "30", "-o", meas]) == 0
    tables = {}
    for ext, conv in ((".json", "standard"), (".yaml", "standard"), (".csv", "standard"), (".json", "hayati"),
                      (".csv", "hayati")):
        out = str(tmp_path / f"a_{conv}{ext}")
        assert cli.main(["calibrate", src, "--measurements", meas, "-o", out, "--convention", conv]) == 0
        t = read_table(out)
        assert {nm: (lo, up) for nm, lo, up in zip(t.names, t.lower, t.upper)} == expected, out
        tables[(ext, conv)] = t
    ref = tables[(".json", "standard")]
    for key, t in tables.items():
        if key[1] == "standard":
            assert np.array_equal(t.joints, ref.joints) and np.array_equal(t.base, ref.base), key
    # a table as the nominal model: its limits carry over the same way
    nominal = str(tmp_path / "nominal.json")
    assert cli.main(["convert", src, "--format", "json", "-o", nominal]) == 0
    again = str(tmp_path / "again.yaml")
    assert cli.main(["calibrate", nominal, "--measurements", meas, "-o", again]) == 0
    t = read_table(again)
    assert {nm: (lo, up) for nm, lo, up in zip(t.names, t.lower, t.upper)} == expected
    capsys.readouterr()


@pytest.mark.parametrize("out", ["a.urdf", "a.txt", "a.m", "a.xml"])
def test_calibrate_refuses_an_export_name_before_fitting(out, tmp_path, capsys, monkeypatch):
    meas = str(tmp_path / "m.csv")
    assert cli.main(["simulate", str(ROBOTS / "ur5e.urdf"), "--perturb", "0.002", "--noise", "0", "--samples", "30", "-o", meas]) == 0
    capsys.readouterr()

    def no_fit(*a, **k):
        raise AssertionError("the fit ran before the output name was refused")

    monkeypatch.setattr("poe2dh.calibration.fit.calibrate", no_fit)
    monkeypatch.chdir(tmp_path)  # short names: the one line (at most 400 characters) keeps its advice in any folder
    assert cli.main(["calibrate", str(ROBOTS / "ur5e.urdf"), "--measurements", "m.csv", "-o", out]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "calibrate -o writes the actual table as .json, .csv or .yaml" in err
    assert "--urdf-output" in err and not (tmp_path / out).exists()


def test_a_table_source_samples_within_its_limits(tmp_path):
    """verify/simulate draw q from a table's own limits (an unbounded side at the default pi)."""
    from poe2dh.io import load

    doc = json.loads(cli_text(["convert", str(ROBOTS / "scara.urdf"), "--format", "json"]))
    for j in doc["joints"]:
        j.pop("lower", None), j.pop("upper", None)
    doc["joints"][0].update(lower=0.25, upper=0.5)
    doc["joints"][1].update(lower=-0.125)
    f = tmp_path / "t.json"
    f.write_text(json.dumps(doc))
    lo, up = load(str(f)).limits
    assert lo.tolist()[:2] == [0.25, -0.125] and up.tolist()[:2] == [0.5, math.pi]
    assert lo[2:].tolist() == [-x for x in up[2:].tolist()]


def cli_text(args):
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert cli.main(args) == 0
    return buf.getvalue()
