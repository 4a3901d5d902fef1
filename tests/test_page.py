"""The interactive pages in a real browser (headless Chromium): they open without a JavaScript error,
their own FK of the table equals the library's (so a JavaScript FK bug fails), the sliders and links
move the robot, the frames are drawn, no request leaves the machine, and the calibration report
shows its plots and tables.  One browser for the module; each page is loaded once and then driven
(a new #q needs no reload)."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

import _browser as br
from conftest import ROBOTS, cli_run
from poe2dh.core import dh as dhmod
from poe2dh.core import hayati as hymod
from poe2dh.core import poe
from poe2dh.core.poe import length_scale
from poe2dh.formats.dh_json import from_dict
from poe2dh.io import convert, hayati_source, load

pytest.importorskip("plotly")

#: Every bundled robot once, each convention twice, degrees on half of them: prismatic (scara,
#: stanford_arm) and helical (screw_chain) joints, parallel axes (ur5e, puma560), 7 joints (panda).
#: The last is the page the tests after these drive further (open already: no reload).
CASES = [("puma560", "modified", "rad"), ("panda", "hayati", "deg"), ("scara", "standard", "rad"),
         ("stanford_arm", "hayati", "deg"), ("screw_chain", "modified", "rad"), ("ur5e", "standard", "deg")]


@pytest.fixture(scope="module")
def browser():
    driver = br.start()
    yield driver
    br.stop(driver)


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    """page(name, convention, angles) -> the page written by 'poe2dh plot' (once per module, so a test that
    opens a page an earlier one opened changes only its #q: no reload)."""
    folder, made = tmp_path_factory.mktemp("pages"), {}

    def page(name, convention, angles):
        key = (name, convention, angles)
        if key not in made:
            made[key] = page_of(folder, name, convention, angles)
        return made[key]

    return page


def table_fk(src, convention):
    """The library's FK of the table the page was written from (the reference the page must meet)."""
    dh = convert(src, warn=False).dh
    if convention == "hayati":
        table = hayati_source(src)
        return lambda q: hymod.fk(table, q)
    table = dhmod.to_modified(dh) if convention == "modified" else dh
    return lambda q: dhmod.fk(table, q)


def random_q(src, rng, deg: bool):
    """(q for the FK, the same joints as written in a #q link): within the limits, degrees where asked."""
    lo, up = src.limits
    q = lo + (up - lo) * rng.random(src.model.n)
    shown = [float(np.rad2deg(x)) if deg and t != "P" else float(x) for x, t in zip(q, src.model.types)]
    q = np.array([np.deg2rad(x) if deg and t != "P" else x for x, t in zip(shown, src.model.types)])
    return q, "#q=" + ",".join(repr(x) for x in shown)


def page_of(tmp_path, name, convention, angles, *extra):
    out = tmp_path / f"{name}-{convention}-{angles}.html"
    r = cli_run("plot", ROBOTS / f"{name}.urdf", "-o", out, "--convention", convention, "--angles", angles, *extra)
    assert r.returncode == 0, r.stderr
    return out


def assert_pose(driver, want, L, element="tool-pose"):
    got = br.pose(driver, element)
    err = np.abs(got - want).max()
    assert err <= 1e-12 * L, f"{element}: {err / L:.3g} x reach\n{got}\n{want}"


@pytest.mark.parametrize("name,convention,angles", CASES, ids=lambda x: x)
def test_page_fk_is_the_tables(browser, pages, name, convention, angles):
    """No JavaScript error, no request off the machine; at random #q links the page's tool pose is the
    library's FK of the table to 1e-12 of the reach."""
    src = load(str(ROBOTS / f"{name}.urdf"))
    L = length_scale(src.model)
    fk = table_fk(src, convention)
    rng = np.random.default_rng(sum(map(ord, name + convention)))
    path = pages(name, convention, angles)
    q, frag = random_q(src, rng, angles == "deg")
    br.open_page(browser, path, frag)
    assert_pose(browser, fk(q), L)
    for _ in range(2):
        q, frag = random_q(src, rng, angles == "deg")
        br.set_fragment(browser, frag)
        assert_pose(browser, fk(q), L)
    assert br.errors(browser) == []
    assert br.remote(br.requests(browser)) == []
    # a broken link is a note, not an error: the pose stays
    from selenium.webdriver.support.ui import WebDriverWait

    notes = "return document.querySelectorAll('#page-notes li').length"
    for bad in ("#q=1,2", "#q=%E0%A4%A", "#q=" + ",".join(["x"] * src.model.n)):
        n = browser.execute_script(notes)
        browser.execute_script("window.location.hash = arguments[0];", bad)
        WebDriverWait(browser, 10).until(lambda d: d.execute_script(notes) == n + 1)
        assert_pose(browser, fk(q), L)
    assert br.errors(browser) == []


def test_a_javascript_fk_bug_fails(browser, pages):
    """The check above has the power to fail: with the page's cosine off by 1e-9 its FK misses."""
    src = load(str(ROBOTS / "ur5e.urdf"))
    br.open_page(browser, pages("ur5e", "standard", "deg"), "#q=0,0,0,0,0,0")
    browser.execute_script("window.__cos = Math.cos; Math.cos = function (x) { return window.__cos(x * (1 + 1e-9)); };")
    try:
        q, frag = random_q(src, np.random.default_rng(3), True)
        br.set_fragment(browser, frag)
        with pytest.raises(AssertionError, match="x reach"):
            assert_pose(browser, table_fk(src, "standard")(q), length_scale(src.model))
    finally:
        browser.execute_script("Math.cos = window.__cos;")
    br.set_fragment(browser, "#q=0,0,0,0,0,0")
    assert_pose(browser, table_fk(src, "standard")(np.zeros(6)), length_scale(src.model))


def test_sliders_hover_and_screenshot(browser, pages):
    """Keys on a slider move the robot as the library's FK says and rewrite the #q link; hovering a
    row marks its frame and hovering a frame its row; the screenshot shows links and all three axis colours."""
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.keys import Keys

    src = load(str(ROBOTS / "ur5e.urdf"))
    L = length_scale(src.model)
    fk = table_fk(src, "standard")
    shown = [10.0, -70.0, 60.0, -40.0, 50.0, 30.0]
    br.open_page(browser, pages("ur5e", "standard", "deg"), "#q=" + ",".join(map(repr, shown)))
    slider = browser.find_element("id", "q2")
    n = br.rendered(browser)
    slider.send_keys(Keys.ARROW_RIGHT, Keys.ARROW_RIGHT, Keys.ARROW_RIGHT)
    br.wait_rendered(browser, n + 1)
    value = float(slider.get_property("value"))
    assert value != -70.0
    assert float(browser.find_element("id", "q2-value").get_property("value")) == value
    shown[1] = value
    assert_pose(browser, fk(np.deg2rad(shown)), L)
    link = browser.execute_script("return window.location.hash")
    assert [float(x) for x in re.match(r"#q=(.*)", link).group(1).split(",")] == shown

    # row -> frame: the marked point is the origin of the frame after that row
    n = br.rendered(browser)
    ActionChains(browser).move_to_element(browser.find_element("id", "row-3")).perform()
    br.wait_rendered(browser, n + 1)
    mark = browser.execute_script("var d = document.getElementById('view').data; var t = d[d.length - 1];"
                                  "return [t.x[0], t.y[0], t.z[0]];")
    from poe2dh.views.plot import frames_at

    want = frames_at(convert(src, warn=False).dh, np.deg2rad(shown)).standard[3][:3, 3]
    assert np.abs(np.array(mark) - want).max() < 1e-12 * L
    assert "hl" in browser.find_element("id", "row-3").get_attribute("class")
    # frame -> row: plotly's hover event on the frame markers (customdata: chain, frames there)
    browser.execute_script("document.getElementById('view').emit('plotly_hover', {points: [{data: {meta: 'frames'},"
                           " customdata: [0, '5']}]});")
    assert "hl" in browser.find_element("id", "row-5").get_attribute("class")
    assert "hl" not in browser.find_element("id", "row-3").get_attribute("class")

    # the picture: the legend hidden (its swatches have the axis colours too), then count pixels
    n = br.rendered(browser)
    browser.execute_script("Plotly.relayout('view', {showlegend: false}).then(function () {"
                           "document.body.setAttribute('data-rendered', String(Number(document.body.getAttribute("
                           "'data-rendered')) + 1)); });")
    br.wait_rendered(browser, n + 1)
    rect = browser.find_element("id", "view").rect
    img = br.screenshot(browser)
    ratio = img.shape[1] / browser.execute_script("return window.innerWidth")
    x0, y0 = int(rect["x"] * ratio), int(rect["y"] * ratio)
    view = img[y0:y0 + int(rect["height"] * ratio), x0:x0 + int(rect["width"] * ratio)].astype(int)
    assert view.std() > 5  # not blank

    def near(hex_colour, tol=40):
        rgb = np.array([int(hex_colour[i:i + 2], 16) for i in (1, 3, 5)])
        return int((np.abs(view - rgb).sum(axis=2) < tol).sum())

    axes = {c: near(c) for c in ("#d62728", "#2ca02c", "#1f77b4")}  # x, y, z: the frames
    assert all(v >= 80 for v in axes.values()), axes
    assert near("#4d4d4d", 12) >= 300  # the links (the axis titles' grey is darker)
    assert br.errors(browser) == []
    assert br.remote(br.requests(browser)) == []


def test_request_log_sees_a_remote_load(browser, tmp_path):
    """The network check can fail: a page that loads an image from an address is caught by it."""
    page = tmp_path / "remote.html"
    page.write_text('<!DOCTYPE html><html><body data-rendered="1"><img src="http://127.0.0.1:9/x.png">'
                    "</body></html>", encoding="utf-8")
    br.requests(browser)  # drop what came before
    br.open_page(browser, page)
    assert br.remote(br.requests(browser)) == ["http://127.0.0.1:9/x.png"]
    br.errors(browser)


def test_hostile_names_and_meshes(browser, tmp_path, erd):
    """ERD's UR5 with its meshes and hostile robot and joint names: no error, no injected element, the
    names shown as text, one mesh trace per visual."""
    from test_page_data import HOSTILE, hostile_urdf

    src_path = erd / "ur_description" / "urdf" / "ur5_robot.urdf"
    folder = tmp_path / "urdf"
    folder.mkdir()
    path = hostile_urdf(folder, src_path)
    out = tmp_path / "hostile.html"
    r = cli_run("plot", path, "-o", out, "--tip", "tool0", "--package", f"example-robot-data={erd.parent}")
    assert r.returncode == 0, r.stderr
    br.open_page(browser, out)
    assert br.errors(browser) == []
    assert browser.execute_script("return window.PWNED === undefined && document.images.length === 0")
    assert browser.execute_script("return document.scripts.length") == 3  # data, plotly, viewer: nothing else
    assert browser.find_element("id", "title").get_property("textContent").startswith(HOSTILE)
    assert browser.find_element("css selector", "label[for=q1]").get_property("textContent") == "q1 pan " + HOSTILE
    meshes = browser.execute_script("return document.getElementById('view').data.filter("
                                    "function (t) { return t.type === 'mesh3d'; }).length")
    assert meshes == 7
    assert br.remote(br.requests(browser)) == []


def calibration(tmp_path, model, perturb, noise, **kw):
    """simulate + calibrate --report through the CLI -> (report page, actual table, calibration JSON, samples)."""
    meas, actual, report = tmp_path / "m.csv", tmp_path / "actual.json", tmp_path / "report.html"
    assert cli_run("simulate", model, "--perturb", perturb, "--noise", noise, "--samples", 40, "--seed", 4,
                   "-o", meas).returncode == 0
    args = ["calibrate", model, "--measurements", meas, "-o", actual, "--report", report, "--format", "json"]
    for k, v in kw.items():
        args += [f"--{k}", v]
    r = cli_run(*args)
    assert r.returncode == 0, r.stderr
    return report, from_dict(json.loads(actual.read_text()), str(actual)), json.loads(r.stdout), 40


@pytest.mark.parametrize("model,perturb,noise,kw", [
    ("ur5e.urdf", 0.003, 1e-5, {"angles": "deg"}),
    ("puma560_nominal_poe.txt", 0.01, 0.01, {"convention": "hayati"}),
], ids=["ur5e", "puma560"])
def test_report_page(browser, tmp_path, model, perturb, noise, kw):
    """The report shows its plots (residuals before and after for every pose, histograms, parameters
    with 1-sigma bars) and its tables (every calibrated parameter, fragile ones marked); its 3D view
    draws the actual robot (the table written by -o) over the nominal one."""
    report, actual_table, cal, N = calibration(tmp_path, ROBOTS / model, perturb, noise, **kw)
    src = load(str(ROBOTS / model))
    L = length_scale(src.model)
    q = np.random.default_rng(5).uniform(-1, 1, src.model.n)
    deg = kw.get("angles") == "deg"
    # opened from a shared link: the #q in the address sets the joints
    br.open_page(browser, report, "#q=" + ",".join(repr(float(np.rad2deg(x)) if deg else float(x)) for x in q), link=True)
    assert br.errors(browser) == []
    assert browser.execute_script("return document.body.getAttribute('data-report')") == "1"
    for plot, traces in (("residual-plot", 2), ("rotation-plot", 2), ("histogram-plot", 2)):
        got = browser.execute_script(f"var d = document.getElementById('{plot}'); return d.querySelector('.main-svg')"
                                     f" ? d.data.map(function (t) {{ return (t.y || t.x).length; }}) : null")
        assert got == [N] * traces, plot
    shown = browser.execute_script("return Array.from(document.querySelectorAll('#parameter-plots .plot')).map("
                                   "function (d) { return d.querySelector('.main-svg') ? d.id : null; })")
    assert "parameter-plot-angle" in shown and "parameter-plot-length" in shown
    rows = browser.execute_script("return Array.from(document.querySelectorAll('#param-table tbody tr')).map("
                                  "function (r) { return [r.cells[0].textContent, r.className]; })")
    assert [r[0] for r in rows] == [p["name"] for p in cal["dh"]]
    assert sorted(r[0] for r in rows if r[1] == "fragile") == sorted(cal["fragile"])
    hrows = browser.execute_script("return document.querySelectorAll('#hayati-param-table tbody tr').length")
    assert hrows == len(cal["hayati"])
    assert "converged" in browser.find_element("id", "verdict").text
    # the 3D view: the actual robot is the -o table, the nominal one the input model
    if deg:
        q = np.deg2rad(np.rad2deg(q))
    fk = hymod.fk if isinstance(actual_table, hymod.HayatiModel) else dhmod.fk
    assert_pose(browser, fk(actual_table, q), L)
    assert_pose(browser, poe.fk(src.model, q), L, "tool-pose-nominal")
    assert br.remote(br.requests(browser)) == []
