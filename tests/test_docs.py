"""The documentation: the mkdocs site builds without warnings, every Python example runs as written,
and no user-facing text cites project-internal notes."""

from __future__ import annotations

import contextlib
import importlib.util
import os
import re
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOC_FILES = [ROOT / "README.md", ROOT / "ARCHITECTURE.md", *sorted((ROOT / "docs").rglob("*.md"))]
FENCE = re.compile(r"^```python[ \t]*\n(.*?)^```[ \t]*$", re.S | re.M)


def python_blocks():
    for path in DOC_FILES:
        text = path.read_text(encoding="utf-8")
        for m in FENCE.finditer(text):
            line = text.count("\n", 0, m.start()) + 1
            yield pytest.param(m.group(1), id=f"{path.relative_to(ROOT)}:{line}")


def test_there_are_examples():
    """The runner below must not pass vacuously: README and the guides carry Python examples."""
    ids = [p.id for p in python_blocks()]
    assert any(i.startswith("README.md") for i in ids)
    assert len(ids) >= 4


@pytest.mark.parametrize("code", list(python_blocks()))
def test_python_example_runs(code, tmp_path, monkeypatch):
    """Each block is self-contained: it runs in a fresh namespace, from a scratch folder in which
    robots/ is the repository's (so the examples' relative paths work and nothing is written to the tree)."""
    (tmp_path / "robots").symlink_to(ROOT / "robots", target_is_directory=True)
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "__main__"}
    with warnings.catch_warnings(), contextlib.redirect_stdout(open(os.devnull, "w")):
        warnings.simplefilter("ignore")
        exec(compile(code, "<doc example>", "exec"), namespace)


def test_mkdocs_build_strict(tmp_path):
    """The site builds with --strict: a broken link, a missing page or an unresolvable ::: directive fails."""
    if importlib.util.find_spec("mkdocs") is None or importlib.util.find_spec("mkdocstrings") is None:
        pytest.skip("mkdocs/mkdocstrings not installed (pip install -e '.[docs]')")
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1")
    r = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict",
                        "--config-file", str(ROOT / "mkdocs.yml"), "--site-dir", str(tmp_path / "site")],
                       cwd=ROOT, capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    api = (tmp_path / "site" / "api" / "conversion" / "index.html").read_text(encoding="utf-8")
    assert "error_bound" in api and "dh_to_poe" in api  # the docstrings were rendered, not just the title
    # the interactive pages' screenshots: made by the build's hook (or the committed ones, where it cannot)
    page = (tmp_path / "site" / "interactive" / "index.html").read_text(encoding="utf-8")
    for shot in ("robot_page.png", "report_page.png"):
        assert f"img/{shot}" in page
        assert (tmp_path / "site" / "img" / shot).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "docs screenshots:" in r.stdout + r.stderr  # the hook said which screenshots the site has


def test_docs_screenshots_fall_back_to_the_committed_ones(tmp_path, monkeypatch):
    """Without Chromium the hook writes nothing and says why; the committed screenshots are in docs/img."""
    spec = importlib.util.spec_from_file_location("docs_screenshots", ROOT / "scripts" / "docs_screenshots.py")
    hook = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(hook)
    monkeypatch.setenv("POE2DH_CHROMIUM", "")
    assert hook.make(tmp_path / "img") == "chromium not found"
    assert not (tmp_path / "img").exists()
    for shot in hook.SHOTS:
        assert (ROOT / "docs" / "img" / shot).stat().st_size > 10_000


# Project-internal notes a user does not have.  "seed" alone is fine (the random seed, --seed S).
INTERNAL = re.compile(r"\bSPEC\b|(?i:spec\.md|spec section|\bseed's\b|\bthe seed\b|\bseed/|\.\./shared|/work/)")


def user_facing_files():
    yield from DOC_FILES
    yield ROOT / "mkdocs.yml"
    yield from sorted((ROOT / "src").rglob("*.py"))
    yield from sorted(p for p in (ROOT / "robots").iterdir() if p.is_file())


def test_internal_pattern_catches_what_it_must():
    for bad in ("see SPEC section 3", "the seed's matrix", "../shared/SPEC.md", "Spec.md", "as in the seed"):
        assert INTERNAL.search(bad), bad
    for ok in ("--seed S", "(seed 0)", "seed: int", "_TEX_SPECIAL", "random seed"):
        assert not INTERNAL.search(ok), ok


def test_no_internal_references():
    hits = []
    for path in user_facing_files():
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if INTERNAL.search(line):
                hits.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()}")
    assert not hits, "\n".join(hits)


def test_readme_is_short_and_keeps_the_ci_command():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(readme.splitlines()) <= 200
    assert "pip install -e . && poe2dh convert robots/ur5e.urdf" in readme
    test_cmd = 'pip install -e ".[test,xacro,plot]" && python -m pytest'
    assert test_cmd in readme
    assert test_cmd in (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert "docs/frames_ur5e.png" in readme


def test_calibrate_help_points_at_the_calibration_page():
    from poe2dh.cli import build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    helps = " ".join(a.help or "" for a in sub.choices["calibrate"]._actions)
    pages = re.findall(r"docs/[\w/-]+\.md", helps)
    assert pages, helps
    for page in pages:
        assert (ROOT / page).exists(), page
    assert "## The measurements file" in (ROOT / "docs" / "calibration.md").read_text(encoding="utf-8")


def test_commands_page_lists_every_option():
    """docs/commands.md has a table row for every option of every subcommand (it must follow the parser)."""
    import argparse

    from poe2dh.cli import build_parser

    page = (ROOT / "docs" / "commands.md").read_text(encoding="utf-8")  # regenerate: python scripts/gen_commands_doc.py
    sections = dict(re.findall(r"^## (\S+)\n(.*?)(?=^## |\Z)", page, re.S | re.M))
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    assert set(sections) == set(sub.choices)
    for name, parser in sub.choices.items():
        for action in parser._actions:
            for opt in action.option_strings:
                if opt not in ("-h", "--help"):
                    assert f"`{opt}`" in sections[name], f"{name} {opt}"
            if action.choices and action.option_strings:
                for choice in action.choices:
                    assert f"`{choice}`" in sections[name], f"{name} {action.option_strings[0]} {choice}"
