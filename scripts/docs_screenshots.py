"""Screenshots of the interactive pages for the docs, made from the bundled UR5e by headless Chromium.

Two uses:

* a mkdocs hook (``hooks:`` in mkdocs.yml): after each build it writes the pages and their screenshots
  into the built site's ``img/`` (over the committed copies, which the site has from ``docs/img/``).
  Where Chromium, plotly or the pages cannot be had, the committed screenshots stay, and the build
  log says so (at info level: the build stays clean under ``--strict``);
* a script: ``python scripts/docs_screenshots.py`` refreshes the committed copies in ``docs/img/``.

Chromium runs headless with its own screenshot option (no driver needed), on a fresh profile, with
its background networking off; the page itself fetches nothing.
"""

from __future__ import annotations

import logging
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
log = logging.getLogger("mkdocs.hooks.docs_screenshots")

#: (file, window size): the robot page, and the report's verdict, residuals and parameters.
SHOTS = {"robot_page.png": (1400, 740), "report_page.png": (1400, 1180)}

FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync", "--hide-scrollbars")


def chromium() -> str | None:
    """The Chromium to use: POE2DH_CHROMIUM if set (empty: none), else chromium on PATH."""
    if "POE2DH_CHROMIUM" in os.environ:
        path = os.environ["POE2DH_CHROMIUM"]
        return path if path and os.path.exists(path) else None
    return shutil.which("chromium") or shutil.which("chromium-browser")


def pages(folder: Path) -> dict:
    """{screenshot name: page} written by the CLI: the UR5e in degrees, and its calibration report."""
    from poe2dh.cli import main

    robot, meas = folder / "ur5e.html", folder / "ur5e_measurements.csv"
    ur5e = str(ROOT / "robots" / "ur5e.urdf")
    runs = [["plot", ur5e, "-o", str(robot), "--angles", "deg", "--q", "20", "-60", "70", "-40", "60", "10"],
            ["simulate", ur5e, "--perturb", "0.003", "--noise", "1e-5", "--samples", "60", "--seed", "7",
             "-o", str(meas)],
            ["calibrate", ur5e, "--measurements", str(meas), "-o", str(folder / "ur5e_actual.json"),
             "--report", str(folder / "report.html"), "--angles", "deg"]]
    with open(os.devnull, "w") as quiet:
        for args in runs:
            out, err = sys.stdout, sys.stderr
            sys.stdout = sys.stderr = quiet
            try:
                code = main(args)
            finally:
                sys.stdout, sys.stderr = out, err
            if code != 0:
                raise RuntimeError(f"poe2dh {args[0]} exited {code}")
    return {"robot_page.png": robot, "report_page.png": folder / "report.html"}


def make(out: Path) -> str | None:
    """Write the screenshots into out; None when done, else why not (the committed copies then stand)."""
    browser = chromium()
    if browser is None:
        return "chromium not found"
    try:
        import plotly  # noqa: F401
    except ImportError:
        return "plotly not installed (the plot extra)"
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="poe2dh-docs-") as tmp:
        folder = Path(tmp)
        try:
            made = pages(folder)
        except Exception as e:  # the docs must build whatever the pages do; the log says why
            return f"the pages could not be written ({type(e).__name__}: {e})"
        runs = {}
        for name, page in made.items():  # both at once: most of each run is waiting on the other core
            w, h = SHOTS[name]
            cmd = [browser, *FLAGS, f"--user-data-dir={folder / ('profile-' + name)}", f"--window-size={w},{h}",
                   "--virtual-time-budget=30000", f"--screenshot={folder / name}", page.as_uri()]
            try:
                runs[name] = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            except OSError as e:
                return f"chromium failed to start ({e})"
        for name, run in runs.items():
            try:
                run.wait(timeout=180)
            except subprocess.TimeoutExpired:
                run.kill()
                return "chromium took longer than 180 s"
            target = folder / name
            if not target.exists() or target.stat().st_size < 10_000:
                return "chromium wrote no screenshot"
        for name in runs:
            shutil.copyfile(folder / name, out / name)
    return None


def on_post_build(config, **kwargs):
    """mkdocs hook: fresh screenshots in the site's img/ (the committed ones where they cannot be made)."""
    why = make(Path(config["site_dir"]) / "img")
    if why:
        log.info("docs screenshots: %s; the committed docs/img/ screenshots are used", why)
    else:
        log.info("docs screenshots: made from robots/ur5e.urdf by headless Chromium")


if __name__ == "__main__":
    why = make(ROOT / "docs" / "img")
    print(why or f"wrote {', '.join(SHOTS)} to docs/img/")
    sys.exit(1 if why else 0)
