"""Hostile SDFormat (tests/data/bad_sdf, see its README.md) with test_hostile's assertions, and the guard pass itself.

Every corpus file runs through ``convert`` in a process of its own (forked from a warmed interpreter, under a
memory limit: a guard that failed could let Drake stop the process, or expand a bomb) and through ``verify``
in-process; the guard pass runs before Drake sees a byte.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from conftest import cli_run
from test_hostile import SECRET, forked_cli, one_line_error_problems, readme_listing, report, run_main, run_parallel

pytest.importorskip("pydrake", reason="drake is a test dependency (pip install -e '.[test]')")

ROOT = Path(__file__).resolve().parents[1]
BAD = ROOT / "tests" / "data" / "bad_sdf"
CORPUS = sorted(p.name for p in BAD.iterdir() if p.is_file() and p.name != "README.md")
ARM = ('<link name="a"/><link name="b"><pose relative_to="j"/></link><joint name="j" type="revolute">'
       '<pose relative_to="a">0 0 0.3 0 0 0</pose><parent>a</parent><child>b</child><axis><xyz>0 0 1</xyz></axis>'
       "</joint>")


def _model(body: str = "", name: str = "m") -> str:
    return f'<?xml version="1.0"?>\n<sdf version="1.9"><model name="{name}">{ARM}{body}</model></sdf>\n'


def _convert(base: Path, name: str):
    folder = base / name
    folder.mkdir()
    rc, out, err, _ = forked_cli(["convert", BAD / name, "-o", folder / "table.out"], cwd=BAD, timeout=60)
    return name, rc, out, err, sorted(os.listdir(folder))


@pytest.fixture(scope="module")
def convert_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("bad_sdf")
    return {r[0]: r for r in run_parallel(lambda n: _convert(base, n), CORPUS)}


def test_corpus_is_documented():
    listed = readme_listing(BAD)
    assert listed == set(CORPUS), (sorted(listed - set(CORPUS)), sorted(set(CORPUS) - listed))
    assert len(CORPUS) >= 40


@pytest.mark.parametrize("name", CORPUS)
def test_corpus_convert_refused(convert_runs, name):
    """convert FILE -o OUT in a process of its own: exit 2, one line naming the file, nothing written or left."""
    _, rc, out, err, left = convert_runs[name]
    problems = one_line_error_problems(rc, out, err, expect_in_line=[str(BAD / name)])
    if left:
        problems.append(f"output written or left behind: {left}")
    assert not problems, report(problems, out, err)


def test_corpus_verify_refused(capsys, monkeypatch):
    """verify FILE in-process for every file but the bombs (the guards run before Drake)."""
    monkeypatch.chdir(BAD)
    for name in CORPUS:
        if "bomb" in name:
            continue
        rc, out, err = run_main(["verify", BAD / name, "--samples", "20"], capsys)
        problems = one_line_error_problems(rc, out, err, expect_in_line=[str(BAD / name)])
        assert not problems, (name, report(problems, out, err))


def test_corpus_refused_for_the_right_reason(convert_runs):
    reasons = {"entity": "DOCTYPE|entity", "dtd": "DOCTYPE", "include_parent": "outside the model's folder .*--root",
               "include_absolute": "outside", "include_dotdot": "outside", "include_file_uri": "outside",
               "model_folder_escapes": "model.config names .*outside", "loop": "loop", "missing": "no such file",
               "no_uri": "without a <uri>", "https": "never fetched", "unknown_model": "--package no_such",
               "include_bomb": "expands to .* elements", "nan": "not a finite decimal number", "inf_pose": "finite",
               "hex": "not a finite decimal number: '0x10'", "two_models": "several models .*--model",
               "urdf_named": "name it .urdf", "mjcf_named": "name it .xml", "unknown_element": "namespace"}
    for name in CORPUS:
        err = convert_runs[name][3]
        assert SECRET not in err, name
        for key, pattern in reasons.items():
            if key in name:
                assert re.search(pattern, err), (name, err)


def test_guard_runs_before_drake(monkeypatch):
    """Drake is never handed a file the guards refuse: the corpus's include and entity files stop before it."""
    from poe2dh.formats.sdf import plant, reader

    def no_drake(*a, **k):
        raise AssertionError("Drake was called")

    monkeypatch.setattr(plant, "drake_plant", no_drake)
    monkeypatch.setattr(reader, "drake_plant", no_drake)
    for name in CORPUS:
        if any(k in name for k in ("entity", "dtd", "include", "nan", "inf", "hex", "1e999", "version")) \
                and "version_2" not in name:
            run = cli_run("convert", BAD / name, cwd=BAD)
            assert run.returncode == 2 and "Drake was called" not in run.stderr, (name, run.stderr)


def test_include_of_a_fifo_or_device_is_never_opened(tmp_path):
    fifo = tmp_path / "pipe.sdf"
    os.mkfifo(fifo)
    (tmp_path / "m.sdf").write_text(_model("<include><uri>pipe.sdf</uri></include>"))
    (tmp_path / "d.sdf").write_text(_model("<include><uri>/dev/zero</uri></include>"))
    rc, out, err, _ = forked_cli(["convert", tmp_path / "m.sdf"], timeout=30)
    assert not one_line_error_problems(rc, out, err, ["not a regular file"]), err
    rc, out, err, _ = forked_cli(["convert", tmp_path / "d.sdf", "--root", "/dev"], timeout=30)
    assert not one_line_error_problems(rc, out, err, ["not a regular file"]), err


def test_size_limit_on_the_model_and_its_includes(tmp_path):
    from poe2dh.textio.files import MAX_BYTES

    half = "x" * (MAX_BYTES // 2 + 10)
    for k in (1, 2):
        (tmp_path / f"part{k}.sdf").write_text(f'<sdf version="1.9"><model name="p{k}"><link name="l"/>'
                                                f"<!-- {half} --></model></sdf>")
    (tmp_path / "parts.sdf").write_text(_model("<include><uri>part1.sdf</uri></include>"
                                               "<include><uri>part2.sdf</uri></include>"))
    rc, out, err, _ = forked_cli(["convert", tmp_path / "parts.sdf"], timeout=60)
    assert not one_line_error_problems(rc, out, err, [str(tmp_path / "parts.sdf"), "byte limit"]), err


def test_includes_resolve_as_sdformat_says_and_stay_in_their_roots(tmp_path, monkeypatch):
    """Relative to the including file; model:// and package:// by --package, a root folder holding the name, the
    ROS paths (found there, read only inside a --root); a model folder's model.config picks the newest version."""
    models = tmp_path / "models"
    (models / "hand").mkdir(parents=True)
    hand = ('<sdf version="{v}"><model name="hand"><link name="palm"/><link name="finger"><pose>0 0 {z} 0 0 0</pose>'
            '</link><joint name="slide" type="prismatic"><parent>palm</parent><child>finger</child><axis>'
            "<xyz>1 0 0</xyz></axis></joint></model></sdf>")
    (models / "hand" / "old.sdf").write_text(hand.format(v="1.6", z="0.5"))
    (models / "hand" / "new.sdf").write_text(hand.format(v="1.9", z="0.1"))
    (models / "hand" / "model.config").write_text('<model><name>hand</name><sdf version="1.6">old.sdf</sdf>'
                                                  '<sdf version="1.9">new.sdf</sdf></model>')
    arm = tmp_path / "arm"
    arm.mkdir()

    def robot(uri, name="r.sdf"):
        (arm / name).write_text(_model(f'<include><uri>{uri}</uri><pose relative_to="b">0 0 0.2 0 0 0</pose>'
                                       "</include><joint name=\"w\" type=\"fixed\"><parent>b</parent>"
                                       "<child>hand::palm</child></joint>"))
        return arm / name

    run = cli_run("convert", robot("model://hand"), "--format", "json")
    assert run.returncode == 2 and "--package hand=DIR or --root DIR" in run.stderr, run.stderr
    for opts in (["--root", models], ["--package", f"hand={models / 'hand'}"]):
        run = cli_run("verify", robot("model://hand"), *opts, "--samples", "20", "--format", "json")
        assert run.returncode == 0 and '"tip_link": "hand::finger"' in run.stdout, run.stderr
    # the model.config's newest version (new.sdf: the finger 0.1 from the palm), as SDFormat picks it
    run = cli_run("compare", robot("model://hand"), robot("package://hand/new.sdf", "b.sdf"), "--root", models)
    assert run.returncode == 0, run.stdout + run.stderr
    run = cli_run("compare", robot("model://hand"), robot("package://hand/old.sdf", "b.sdf"), "--root", models)
    assert run.returncode == 1, run.stdout + run.stderr
    # a relative URI is relative to the including file; outside the model's folder it needs --root
    run = cli_run("convert", robot("../models/hand/new.sdf"))
    assert run.returncode == 2 and "outside the model's folder" in run.stderr, run.stderr
    assert cli_run("convert", robot("../models/hand/new.sdf"), "--root", models).returncode == 0
    # found on a ROS path (ament's index), said in a note, read only inside a --root
    share = tmp_path / "ros" / "share"
    (share / "ament_index" / "resource_index" / "packages").mkdir(parents=True)
    (share / "ament_index" / "resource_index" / "packages" / "hand").write_text("")
    (share / "hand").symlink_to(models / "hand")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path / "ros"))
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    run = cli_run("convert", robot("package://hand/new.sdf"))
    assert run.returncode == 2 and "outside the model's folder" in run.stderr, run.stderr
    run = cli_run("convert", robot("package://hand/new.sdf"), "--root", models / "hand")
    assert run.returncode == 0 and "found through AMENT_PREFIX_PATH" in run.stderr, run.stderr
