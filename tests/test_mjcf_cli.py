"""MJCF through the CLI: every model command reads .xml, verify uses MuJoCo, --format mjcf reads back exactly.

* Acceptance: UR5e, Panda, SCARA (a slide joint) and a leg (euler frames, <default> classes, an
  include, a <frame>) in MJCF give the same D-H table through ``convert`` as their URDF twins (1e-12),
  and ``verify`` holds them to MuJoCo's own FK at 1e-12 of the reach; gymnasium's models too.
* verify fails (exit 1) when the table is not MuJoCo's robot: a reader that ignores a perturbed
  quaternion.  Pinocchio's MJCF parse is a cross-check line, never the verdict.
* ``--format mjcf``: MuJoCo compiles it with the table's FK, it reads back as the same table digit for
  digit (the table it carries), and a second read and write is byte-identical.
* Hostile MJCF (tests/data/bad_mjcf, see its README.md) with test_hostile's assertions.
"""

from __future__ import annotations

import json
import os
import re
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from poe2dh import cli
from poe2dh.core import dh as dh_mod
from poe2dh.core.poe import length_scale
from poe2dh.io import convert, load, read_table

from test_hostile import (SECRET, _limit_memory, forked_cli, one_line_error_problems, readme_listing, report, run_cli,
                          run_main, run_parallel)

mujoco = pytest.importorskip("mujoco", reason="mujoco is a test dependency (pip install -e '.[test]')")

from poe2dh.checks.mujoco import mujoco_fk  # noqa: E402  (needs mujoco)

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
MJ = DATA / "mjcf"
BADM = DATA / "bad_mjcf"
TWINS = {"ur5e": ROOT / "robots" / "ur5e.urdf", "panda": ROOT / "robots" / "panda.urdf",
         "scara": ROOT / "robots" / "scara.urdf", "leg": MJ / "leg.urdf"}
PINOCCHIO_READS = {"ur5e", "panda", "scara"}  # Pinocchio 3/4 cannot read leg.xml's <include>
CORPUS = sorted(p.name for p in BADM.iterdir() if p.is_file() and p.name != "README.md")
TOL = 1e-12


def _same_table(a, b, L):
    """Two standard D-H tables equal to TOL (angles in rad, lengths relative to L)."""
    assert a.types == b.types and a.names == b.names and (a.base_link, a.tip_link) == (b.base_link, b.tip_link)
    for x, y in ((a.joints, b.joints), (a.base[None], b.base[None])):
        assert np.abs(x[:, [0, 2]] - y[:, [0, 2]]).max() <= TOL
        assert np.abs(x[:, [1, 3]] - y[:, [1, 3]]).max() <= TOL * L
    assert abs(a.tool[0] - b.tool[0]) <= TOL and abs(a.tool[1] - b.tool[1]) <= TOL * L


def _verify(capsys, path, *extra):
    rc, out, err = run_main(["verify", path, "--format", "json", "--samples", "200", "--tolerance", "1e-12",
                             *extra], capsys)
    return rc, (json.loads(out) if out.strip() else None), err


@pytest.mark.parametrize("name", sorted(TWINS))
def test_twin_same_table_through_convert_and_verify_against_mujoco(tmp_path, capsys, name):
    a, b = tmp_path / "mjcf.json", tmp_path / "urdf.json"
    assert cli.main(["convert", str(MJ / f"{name}.xml"), "--format", "json", "-o", str(a)]) == 0
    assert cli.main(["convert", str(TWINS[name]), "--format", "json", "-o", str(b)]) == 0
    ta, tb = read_table(str(a)), read_table(str(b))
    _same_table(ta, tb, length_scale(load(str(TWINS[name])).model))
    rc, rep, err = _verify(capsys, MJ / f"{name}.xml")
    assert rc == 0, err
    assert rep["oracle"].startswith("mujoco")
    assert rep["dh"]["max_position_relative"] <= TOL and rep["dh"]["max_rotation"] <= TOL
    assert rep["poe"]["max_position_relative"] <= TOL and rep["poe"]["max_rotation"] <= TOL
    [line] = rep["cross_checks"]
    if name in PINOCCHIO_READS:
        assert line.startswith("Pinocchio's MJCF parse agrees with MuJoCo"), line
    else:
        assert line.startswith("Pinocchio cannot parse this file"), line


GYM_TIPS = {"ant.xml": [("torso", "body#4")], "half_cheetah.xml": [(None, "bfoot"), (None, "ffoot")],
            "humanoid.xml": [("torso", "left_shin"), ("torso", "right_lower_arm")],
            "humanoidstandup.xml": [("torso", "right_shin")], "reacher.xml": [(None, "fingertip")],
            "walker2d.xml": [(None, "foot_left")], "walker2d_v5.xml": [(None, "foot")]}


def test_gymnasium_models_through_verify(capsys, tmp_path, monkeypatch):
    gym = pytest.importorskip("gymnasium")
    monkeypatch.chdir(tmp_path)  # MuJoCo's warnings (half_cheetah's settotalmass) must not make MUJOCO_LOG.TXT
    files = sorted((Path(gym.__file__).parent / "envs" / "mujoco" / "assets").glob("*.xml"))
    assert len(files) >= 10
    worst, count = 0.0, 0
    for f in files:
        for base, tip in GYM_TIPS.get(f.name, [(None, None)]):
            chain = [x for k, v in (("--base", base), ("--tip", tip)) if v for x in (k, v)]
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                rc, rep, err = _verify(capsys, f, "--samples", "50", *chain)
            assert rc == 0 and rep["oracle"].startswith("mujoco"), (f.name, err, rep)
            worst = max(worst, rep["dh"]["max_position_relative"], rep["poe"]["max_position_relative"])
            count += 1
    assert count >= 15 and worst <= TOL
    assert not list(tmp_path.iterdir())


def test_verify_fails_when_the_table_is_not_mujocos_robot(tmp_path, capsys, monkeypatch):
    """A reader that misses a perturbed body quaternion: its table disagrees with MuJoCo, verify exits 1."""
    from poe2dh.formats.mjcf import reader

    src = (MJ / "ur5e.xml").read_text()
    bad = src.replace('quat="0.5 0.5 -0.5 -0.5"', 'quat="0.5 0.5 -0.5 -0.501"')
    assert bad != src
    p = tmp_path / "ur5e_bad.xml"
    p.write_text(bad)
    rc, rep, err = _verify(capsys, p)  # the honest reader sees the perturbation as MuJoCo does
    assert rc == 0, err
    honest = reader.load_chain(str(MJ / "ur5e.xml"))  # its chain, with the text MuJoCo is given the perturbed one
    monkeypatch.setattr(reader, "load_chain", lambda path, base=None, tip=None, **kw: replace(honest, path=path,
                                                                                          mjcf_text=bad))
    rc, rep, err = _verify(capsys, p)
    assert rc == 1 and rep["ok"] is False
    assert rep["dh"]["max_position_relative"] > 1e-5 and rep["poe"]["max_position_relative"] > 1e-5


@pytest.mark.parametrize("name", sorted(TWINS))
@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_export_mjcf_reads_back_exactly(tmp_path, capsys, name, convention):
    out, again = tmp_path / "a.xml", tmp_path / "b.xml"
    assert cli.main(["convert", str(TWINS[name]), "--format", "mjcf", "--convention", convention,
                     "-o", str(out)]) == 0
    src = load(str(TWINS[name]))
    dh = convert(src, warn=False).dh
    L = length_scale(src.model)
    rng = np.random.default_rng(5)
    Q = src.chain.lower + (src.chain.upper - src.chain.lower) * rng.random((100, src.model.n))
    # MuJoCo's own compile of the written file has the table's FK ...
    T = mujoco_fk(str(out), dh.base_link, dh.tip_link, Q)
    assert np.abs(T - dh_mod.fk(dh, Q)).max() <= TOL * L
    # ... it reads back as the same table, digit for digit, with the source's limits ...
    back = load(str(out))
    assert back.kind == "mjcf" and back.dh is not None
    assert np.array_equal(back.dh.joints, dh.joints) and np.array_equal(back.dh.base, dh.base)
    assert np.array_equal(back.dh.tool, dh.tool) and back.dh.names == dh.names
    np.testing.assert_array_equal(back.chain.lower, src.chain.lower)
    np.testing.assert_array_equal(back.chain.upper, src.chain.upper)
    # ... and a second read and write is byte-identical.
    assert cli.main(["convert", str(out), "--format", "mjcf", "--convention", convention, "-o", str(again)]) == 0
    assert again.read_bytes() == out.read_bytes()
    rc, rep, err = _verify(capsys, out)
    assert rc == 0 and rep["cross_checks"][0].startswith("Pinocchio's MJCF parse agrees"), (err, rep)


def test_an_edited_file_is_converted_from_its_bodies(tmp_path):
    """The carried table is kept only while it matches the bodies: an edited body pose wins (with a note)."""
    out = tmp_path / "a.xml"
    assert cli.main(["convert", str(TWINS["ur5e"]), "--format", "mjcf", "-o", str(out)]) == 0
    text = out.read_text()
    edited = re.sub(r'(<body name="dh_joint_3" pos=")([-0-9.e]+)', lambda m: m.group(1) + "0.25", text, count=1)
    assert edited != text
    out.write_text(edited)
    with pytest.warns(UserWarning, match="differs from the bodies"):
        src = load(str(out))
    assert src.dh is None
    rng = np.random.default_rng(1)
    Q = rng.uniform(-3, 3, (50, 6))
    L = length_scale(src.model)
    T = mujoco_fk(str(out), src.model.base_link, src.model.tip_link, Q)
    assert np.abs(dh_mod.fk(convert(src, warn=False).dh, Q) - T).max() <= TOL * L
    assert np.abs(dh_mod.fk(read_table_of(text, tmp_path), Q) - T).max() > 1e-3  # the edit is real


def read_table_of(text, tmp_path):
    p = tmp_path / "orig.xml"
    p.write_text(text)
    return load(str(p)).dh


def test_missing_meshes_convert_and_verify(tmp_path, capsys):
    """scara.xml names a mesh file that is not shipped: MuJoCo refuses the file, the oracle a mesh-free copy."""
    path = MJ / "scara.xml"
    with pytest.raises(ValueError):
        mujoco.MjModel.from_xml_path(str(path))
    rc, out, err = run_main(["convert", path, "--format", "json", "-o", tmp_path / "s.json"], capsys)
    assert rc == 0, err
    rc, rep, err = _verify(capsys, path)
    assert rc == 0 and rep["oracle"].startswith("mujoco"), err
    assert rep["dh"]["max_position_relative"] <= TOL


def test_limits_carry_over_to_urdf_and_mjcf(tmp_path):
    from poe2dh.formats.urdf.writer import urdf_limits

    out = tmp_path / "s.urdf"
    assert cli.main(["convert", str(MJ / "scara.xml"), "--format", "urdf", "-o", str(out)]) == 0
    lim = urdf_limits(out.read_text())
    ch = load(str(MJ / "scara.xml")).chain
    assert all(ch.limited)
    assert [lim[n][:2] for n in ch.model.names] == [(float(a), float(b)) for a, b in zip(ch.lower, ch.upper)]


def test_compare_base_tip_apply_to_mjcf(capsys):
    rc, out, err = run_main(["compare", MJ / "ur5e.xml", TWINS["ur5e"], "--format", "json"], capsys)
    assert rc == 0 and json.loads(out)["same"], err
    rc, out, err = run_main(["compare", MJ / "leg.xml", TWINS["leg"], "--tip", "shin", "--format", "json"], capsys)
    res = json.loads(out)
    assert rc == 0 and res["chain_a"] == ["pelvis", "shin"] == res["chain_b"], err
    rc, out, err = run_main(["compare", MJ / "leg.xml", TWINS["leg"], "--tip", "shin", "--tip-b", "foot"], capsys)
    assert rc == 1
    rc, out, err = run_main(["compare", MJ / "leg.xml", TWINS["leg"], "--tip", "nope"], capsys)
    assert rc == 2 and "'nope' is not a body" in err


def test_every_model_command_reads_mjcf(tmp_path, capsys):
    scara = MJ / "scara.xml"
    rc, out, err = run_main(["show", scara], capsys)
    assert rc == 0 and "MJCF joint frames" in out, err
    rc, out, err = run_main(["identifiability", scara, "--samples", "30", "--format", "json"], capsys)
    assert rc == 0 and json.loads(out), err
    meas, table = tmp_path / "m.csv", tmp_path / "t.json"
    rc, out, err = run_main(["simulate", scara, "--samples", "40", "--perturb", "1e-3", "--noise", "1e-5", "-o", meas], capsys)
    assert rc == 0, err
    rc, out, err = run_main(["calibrate", scara, "--measurements", meas, "-o", table], capsys)
    assert rc == 0 and table.exists(), err
    rc, out, err = run_main(["calibrate", scara, "--measurements", meas, "-o", tmp_path / "u.json",
                             "--urdf-output", tmp_path / "u.urdf", "--fix-scale"], capsys)
    assert rc == 2 and "needs a URDF" in err
    rc, out, err = run_main(["plot", scara, "-o", tmp_path / "p.png"], capsys)
    assert rc == 0 and (tmp_path / "p.png").stat().st_size > 1000, err
    rc, out, err = run_main(["convert", scara, "--types", "RRPR"], capsys)
    assert rc == 2 and "--types" in err


# --------------------------------------------------------------------------- hostile MJCF


def _convert(base: Path, name: str):
    folder = base / name
    folder.mkdir()
    out_file = folder / "table.out"
    rc, out, err, _ = forked_cli(["convert", BADM / name, "-o", out_file], cwd=BADM, timeout=60)
    return name, rc, out, err, sorted(os.listdir(folder))


@pytest.fixture(scope="module")
def convert_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("bad_mjcf")
    return {r[0]: r for r in run_parallel(lambda n: _convert(base, n), CORPUS)}


def test_corpus_is_documented():
    listed = readme_listing(BADM)
    assert listed == set(CORPUS), (sorted(listed - set(CORPUS)), sorted(set(CORPUS) - listed))
    assert len(CORPUS) >= 30


@pytest.mark.parametrize("name", CORPUS)
def test_corpus_convert_refused(convert_runs, name):
    """convert FILE -o OUT in a subprocess: exit 2, one line naming the file, nothing written or left."""
    _, rc, out, err, left = convert_runs[name]
    problems = one_line_error_problems(rc, out, err, expect_in_line=[str(BADM / name)])
    if left:
        problems.append(f"output written or left behind: {left}")
    assert not problems, report(problems, out, err)


@pytest.mark.parametrize("name", CORPUS)
def test_corpus_verify_refused(capsys, monkeypatch, name):
    """verify FILE in-process (the parse guards run before MuJoCo or Pinocchio sees the file)."""
    if "bomb" in name:
        rc, out, err, _ = run_cli(["verify", BADM / name], cwd=BADM, preexec_fn=_limit_memory)
    else:
        monkeypatch.chdir(BADM)
        rc, out, err = run_main(["verify", BADM / name, "--samples", "20"], capsys)
    problems = one_line_error_problems(rc, out, err, expect_in_line=[str(BADM / name)])
    assert not problems, report(problems, out, err)


@pytest.mark.parametrize("name", [n for n in CORPUS if "entity" in n or "dtd" in n or "include" in n])
def test_corpus_refused_for_the_right_reason(convert_runs, name):
    err = convert_runs[name][3]
    assert re.search(r"DOCTYPE|outside the model's folder .*--root|loop|no such file|without a file", err), err
    assert SECRET not in err


def test_size_limit_on_the_model_and_its_includes(tmp_path):
    from poe2dh.textio.files import MAX_BYTES

    arm = '<worldbody><body name="a"><joint name="j"/><body name="b" pos="1 0 0"/></body></worldbody>'
    big = tmp_path / "big.xml"
    big.write_text(f"<mujoco><!-- {'x' * (MAX_BYTES + 10)} -->{arm}</mujoco>")
    half = "x" * (MAX_BYTES // 2 + 10)
    for k in (1, 2):
        (tmp_path / f"part{k}.xml").write_text(f"<mujoco><!-- {half} --></mujoco>")
    parts = tmp_path / "parts.xml"
    parts.write_text(f'<mujoco><include file="part1.xml"/><include file="part2.xml"/>{arm}</mujoco>')
    for path, what in ((big, "byte|MiB|large|size"), (parts, "byte limit")):
        out = tmp_path / "o.json"
        rc, o, err, _ = run_cli(["convert", path, "-o", out], preexec_fn=_limit_memory)
        problems = one_line_error_problems(rc, o, err, expect_in_line=[str(path)])
        assert not problems and not out.exists(), report(problems, o, err)
        assert re.search(what, err), err


def test_export_with_a_world_base(tmp_path):
    """A base link named 'world' is MuJoCo's worldbody (a reserved name): the chain hangs from it, and reads back."""
    from poe2dh.io import export

    dh = replace(convert(load(str(TWINS["panda"])), warn=False).dh, base_link="world")
    text = export(dh, "mjcf")
    p = tmp_path / "w.xml"
    p.write_text(text)
    back = load(str(p))
    assert (back.chain.base_link, back.chain.tip_link) == ("world", dh.tip_link)
    assert np.array_equal(back.dh.joints, dh.joints) and export(back.dh, "mjcf") == text
    Q = np.random.default_rng(2).uniform(-2, 2, (20, 7))
    assert np.abs(mujoco_fk(str(p), "world", dh.tip_link, Q) - dh_mod.fk(dh, Q)).max() <= TOL * length_scale(back.model)


def test_a_pinocchio_disagreement_is_reported_not_failed(capsys, monkeypatch):
    """MuJoCo is the authority: Pinocchio off by 1e-3 is a cross-check line, and verify still passes."""
    from poe2dh.checks import mujoco as mj

    real = mj.pinocchio_fk

    def off(*a):
        T = real(*a)
        T[:, 0, 3] += 1e-3
        return T

    monkeypatch.setattr(mj, "pinocchio_fk", off)
    rc, out, err = run_main(["verify", MJ / "ur5e.xml", "--samples", "50"], capsys)
    assert rc == 0, err
    [line] = [x for x in out.splitlines() if x.startswith("cross-check:")]
    m = re.fullmatch(r"cross-check: Pinocchio's MJCF parse disagrees with MuJoCo by (\S+) x reach, .*", line)
    assert m and float(m.group(1)) == pytest.approx(1e-3 / 0.852058, rel=1e-2), line
