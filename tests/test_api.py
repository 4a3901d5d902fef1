"""The library in a notebook: poe2dh.load/convert/export/verify, how models print and show, to_dataframe,
plot.figure, and the CLI's --version, --view, --dpi and help texts.

Expected values come from UR's published UR5e D-H table, Pinocchio's parse of the URDF, the JSON
document (full precision, read back with the json module) and the numpy arrays of the models.
"""

from __future__ import annotations

import argparse
import html.parser
import json
import math
import re
import struct
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import poe2dh
from poe2dh import cli
from poe2dh.conversion import poe_to_hayati
from poe2dh.core import render as _render
from poe2dh.core.dh import DHModel, fk as dh_fk
from poe2dh.core.hayati import rows as hayati_rows
from poe2dh.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
UR5E = str(ROOT / "robots" / "ur5e.urdf")
PUMA = str(ROOT / "robots" / "puma560_nominal_poe.txt")

#: UR's published UR5e standard D-H table: |d| and |a| of the six joints (m), signs aside.
UR5E_D = [0.1625, 0, 0, 0.1333, 0.0997, 0.0996]
UR5E_A = [0, 0.425, 0.3922, 0, 0, 0]


@pytest.fixture(scope="module")
def ur5e():
    src = poe2dh.load(UR5E)
    return src, poe2dh.convert(src)


def pinocchio_tool(urdf_text, tip, Q):
    pm = pin.buildModelFromXML(urdf_text)
    data = pm.createData()
    fid = pm.getFrameId(tip)
    out = []
    for q in Q:
        pin.framesForwardKinematics(pm, data, q)
        out.append(data.oMf[fid].homogeneous.copy())
    return np.array(out)


# ------------------------------------------------------------------------------------ load / convert
def test_load_and_convert_give_the_published_table_and_pinocchios_fk(ur5e, rng):
    src, conv = ur5e
    assert isinstance(src, poe2dh.Source) and isinstance(src.model, poe2dh.POEModel)
    dh = conv.dh
    np.testing.assert_allclose(np.abs(dh.joints[:, 1]), UR5E_D, atol=1e-12)
    np.testing.assert_allclose(np.abs(dh.joints[:, 3]), UR5E_A, atol=1e-12)
    Q = rng.uniform(-np.pi, np.pi, (20, 6))
    T_ref = pinocchio_tool(src.chain.urdf_text, "tool0", Q)
    reach = 0.85
    assert np.abs(dh_fk(dh, Q) - T_ref)[:, :3, 3].max() < 1e-13 * reach


def test_load_takes_paths_and_the_input_options():
    src = poe2dh.load(Path(UR5E), tip="wrist_2_link")
    assert src.model.n == 5 and src.model.tip_link == "wrist_2_link"
    puma = poe2dh.load(PUMA, types="RRRRRR", unit="cm")
    assert puma.kind == "matrix" and puma.model.types == tuple("RRRRRR") and puma.model.length_unit == "cm"
    with pytest.raises(InputError, match="--types"):
        poe2dh.load(UR5E, types="RRRRRR")


def test_convert_takes_a_source_or_a_model_and_keeps_a_table_as_read(ur5e, tmp_path):
    src, conv = ur5e
    again = poe2dh.convert(src.model)
    assert np.array_equal(again.dh.joints, conv.dh.joints) and np.array_equal(again.dh.base, conv.dh.base)
    path = tmp_path / "ur5e.json"
    path.write_text(poe2dh.export(conv, "json"))
    table = poe2dh.load(path)
    assert table.kind == "dh-json"
    assert poe2dh.convert(table).dh is table.dh  # a table read in is not re-derived
    assert poe2dh.convert(src, target=1e-3).target == 1e-3 == poe2dh.convert(src.model, 1e-3).target
    assert poe2dh.convert(src).target == poe2dh.conversion.standard.DEFAULT_TARGET
    with pytest.raises(InputError, match="DHModel"):
        poe2dh.convert(conv.dh)
    with pytest.raises(InputError):
        poe2dh.convert("robots/ur5e.urdf")


# ------------------------------------------------------------------------------------ export
def test_export_options_and_inputs(ur5e):
    src, conv = ur5e
    doc = json.loads(poe2dh.export(src, "json", convention="modified", angle_unit="deg"))
    assert doc["convention"] == "modified" and doc["angle_unit"] == "deg"
    # Modified row 2 carries alpha_1 = pi/2 of the standard table, in degrees.
    assert doc["joints"][1]["alpha"] == pytest.approx(90.0, abs=1e-12)
    full = poe2dh.export(conv, "json")
    assert poe2dh.export(conv.dh, "json") == full
    # The table converted from a URDF carries the URDF's joint limits; a bare POE model has none.
    assert '"lower": -6.283185307179586' in full and '"lower"' not in poe2dh.export(src.model, "json")
    assert poe2dh.export(poe2dh.to_modified(conv.dh), "json") == full
    assert "0.3922" in poe2dh.export(conv, "text") and "0.392" in poe2dh.export(conv, "text", precision=3)
    assert "0.3922" not in poe2dh.export(conv, "text", precision=3)
    # A URDF source hands its joint limits (+-2 pi, 150 Nm, pi rad/s) to the URDF writer; a bare POE model has none.
    assert poe2dh.export(src, "urdf").count('<limit lower="-6.283185307179586"') == 6
    assert "<limit" not in poe2dh.export(src.model, "urdf")
    with pytest.raises(InputError, match="unknown format"):
        poe2dh.export(conv, "docx")
    with pytest.raises(InputError, match="export takes"):
        poe2dh.export(np.zeros(3), "json")


def test_export_of_an_mjcf_source_carries_its_ranges():
    """The MJCF leg's knee has range="0 150" (degrees, the file's compiler default): every writer that holds
    limits gets [0, 150 deg] from the Source itself, as from a URDF Source."""
    src = poe2dh.load(str(Path(__file__).parent / "data" / "mjcf" / "leg.xml"))
    knee = src.model.names.index("knee")
    doc = json.loads(poe2dh.export(src, "json"))
    assert doc["joints"][knee]["lower"] == 0.0 and doc["joints"][knee]["upper"] == pytest.approx(math.radians(150), abs=1e-15)
    urdf = poe2dh.export(src, "urdf")
    assert f'<limit lower="0.0" upper="{math.radians(150)!r}"' in urdf


# ------------------------------------------------------------------------------------ verify
def test_verify_returns_the_report():
    report = poe2dh.verify(UR5E, samples=50, seed=1)
    assert report.ok and report.samples == 50 and report.seed == 1
    assert report.dh.max_position_relative < 1e-12 and report.oracle.startswith("pinocchio-urdf")
    assert str(report) == report.to_text().rstrip("\n")
    short = poe2dh.verify(UR5E, samples=5, tip="wrist_3_link")
    assert short.tip_link == "wrist_3_link"
    # An unreachable tolerance fails: the report is not always OK.
    assert not poe2dh.verify(UR5E, samples=5, tolerance=1e-30).ok


# ------------------------------------------------------------------------------------ repr / str
def test_repr_is_one_short_line(ur5e):
    src, conv = ur5e
    tail = ": base_link -> tool0, 6 joints (RRRRRR), m>"
    assert repr(conv.dh) == "<DHModel ur5e" + tail
    assert repr(poe2dh.to_modified(conv.dh)) == "<ModifiedDHModel ur5e" + tail
    assert repr(src.model) == "<POEModel ur5e" + tail
    assert repr(poe_to_hayati(src.model)) == "<HayatiModel ur5e" + tail
    assert repr(conv) == "<Conversion ur5e" + tail
    assert repr(src) == f"<Source urdf {UR5E!r}: <POEModel ur5e{tail}>"
    bare = DHModel(np.zeros(4), np.array([[0, 0.1, 0, 0.2]]), np.zeros(2), ("P",))
    assert repr(bare) == "<DHModel: base -> tool, 1 joint (P)>"
    assert "array" not in repr(conv) + repr(src) and len(repr(src)) < 120


def _numbers(line):
    return [float(t) for t in line.split() if re.fullmatch(r"-?[\d.]+(e[-+]\d+)?", t)]


def test_str_is_the_aligned_table(ur5e):
    src, conv = ur5e
    lines = str(conv.dh).splitlines()
    assert lines[0].startswith("# ur5e: base_link -> tool0, 6 joints, standard D-H")
    assert len(lines) == 2 + 8  # header, column names, base, 6 joints, tool
    row4 = lines[2 + 4]  # wrist_1: d = 0.1333 (published)
    assert "wrist_1_joint" in row4 and 0.1333 in _numbers(row4)
    assert "modified D-H" in str(poe2dh.to_modified(conv.dh)).splitlines()[0]
    # The POE model's twist table: its numbers are the twists, to 6 digits.
    poe = str(src.model).splitlines()
    for i in range(6):
        np.testing.assert_allclose(_numbers(poe[2 + i])[1:], src.model.twists[i], atol=1e-5)
    np.testing.assert_allclose([_numbers(x) for x in poe[-3:]], src.model.M[:3], atol=1e-5)
    hay = str(poe_to_hayati(src.model)).splitlines()
    assert len(hay) == 10 and {"dh", "hayati"} <= {r.split()[3] for r in hay[2:9]}
    text = str(conv)
    assert text.startswith(str(conv.dh)) and "conversion error bound" in text


def test_str_falls_back_to_repr_without_renderers(ur5e, monkeypatch):
    dh = ur5e[1].dh
    monkeypatch.setattr(_render, "_RENDERERS", {})
    assert str(dh) == repr(dh)
    assert dh._repr_html_() is None and dh._repr_markdown_() is None
    with pytest.raises(InputError, match="no table rows"):
        dh.to_dataframe()


# ------------------------------------------------------------------------------------ Jupyter
class _Cells(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.rows, self.tags = [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        if tag == "tr":
            self.rows.append([])
        elif tag in ("td", "th"):
            self.rows[-1].append("")

    def handle_data(self, data):
        if self.tags and self.tags[-1] in ("td", "th"):
            self.rows[-1][-1] += data

    def handle_endtag(self, tag):
        self.tags.pop()


def test_markdown_and_html_for_jupyter(ur5e):
    from poe2dh.formats.markdown import markdown_text

    src, conv = ur5e
    assert conv.dh._repr_markdown_() == markdown_text(conv.dh)
    p = _Cells()
    p.feed(conv.dh._repr_html_())
    assert p.rows[0] == ["row", "name", "type", "theta", "d", "alpha", "a"]
    assert len(p.rows) == 1 + 8 and p.rows[4][1] == "elbow_joint" and p.rows[4][6] == "0.3922"
    for obj in (src.model, poe_to_hayati(src.model), conv, poe2dh.to_modified(conv.dh)):
        assert obj._repr_html_().startswith("<table>") and "ur5e" in obj._repr_markdown_()


def test_hostile_names_are_escaped():
    dh = DHModel(np.zeros(4), np.array([[0, 0.1, 0, 0.2]]), np.zeros(2), ("R",), names=("<script>|x",),
                 robot="a&b")
    page = dh._repr_html_()
    assert "<script>" not in page and "&lt;script&gt;" in page and "a&amp;b" in page
    assert "<script>|x" not in dh._repr_markdown_()
    evil = DHModel(np.zeros(4), np.array([[0, 0.1, 0, 0.2]]), np.zeros(2), ("R",), robot="two\nlines\x1b[31m")
    assert repr(evil) == "<DHModel two\\nlines\\x1b[31m: base -> tool, 1 joint (R)>"


# ------------------------------------------------------------------------------------ to_dataframe
def test_dataframe_columns_and_values_are_the_json_documents(ur5e, erd):
    pytest.importorskip("pandas")
    for path, tip in ((UR5E, None), (str(erd / "panda_description/urdf/panda.urdf"), "panda_link8")):
        src = poe2dh.load(path, tip=tip)
        dh = poe2dh.convert(src, warn=False).dh
        doc = json.loads(poe2dh.export(dh, "json"))
        df = dh.to_dataframe()
        assert list(df.index) == ["base"] + [str(i) for i in range(1, dh.n + 1)] + ["tool"]
        assert set(doc["joints"][0]) <= set(df.columns)
        for i, j in enumerate(doc["joints"]):
            assert {k: df.loc[str(i + 1), k] for k in j} == j  # exact: full precision
        assert {k: df.loc["base", k] for k in doc["base"]} == doc["base"]
        assert {k: df.loc["tool", k] for k in doc["tool"]} == doc["tool"]
        mod = json.loads(poe2dh.export(dh, "json", convention="modified"))
        dfm = poe2dh.to_modified(dh).to_dataframe()
        assert all(dfm.loc[str(i + 1), k] == j[k] for i, j in enumerate(mod["joints"]) for k in j)
        poe = src.model.to_dataframe()
        assert np.array_equal(poe[["w_x", "w_y", "w_z", "v_x", "v_y", "v_z"]].to_numpy(), src.model.twists)
        assert list(poe["name"]) == list(src.model.names)
        table = poe_to_hayati(src.model)
        hdf = table.to_dataframe()
        rows = hayati_rows(table)
        assert list(hdf.index) == [r["row"] for r in rows]
        assert all(hdf.loc[r["row"], k] == v for r in rows for k, v in r.items() if k != "row")


def test_dataframe_without_pandas_says_how_to_install(ur5e, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas raises ImportError
    with pytest.raises(InputError, match=re.escape("pip install 'poe2dh[pandas]'")):
        ur5e[1].dh.to_dataframe()


# ------------------------------------------------------------------------------------ plot
def test_figure_takes_any_table_and_a_view(ur5e):
    pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure

    from poe2dh.views.plot import VIEWS, figure

    src, conv = ur5e
    fig = figure(conv, view="top")
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    assert (ax.elev, ax.azim) == (90.0, -90.0)
    ax2 = figure(src, q=[0.1] * 6, view=(30, -45)).axes[0]
    assert (ax2.elev, ax2.azim) == (30.0, -45.0)
    assert (figure(src.model, view="12,34").axes[0].elev, figure(conv.dh).axes[0].azim) == (12.0, VIEWS["iso"][1])
    # The same lines whichever form the table came in.
    lines = [[ln.get_data_3d() for ln in figure(t).axes[0].lines] for t in (conv.dh, poe2dh.to_modified(conv.dh))]
    assert all(np.array_equal(a, b) for a, b in zip(*lines))
    for bad in ("diagonal", "1,2,3", (1, float("nan"))):
        with pytest.raises(InputError):
            figure(conv, view=bad)


def _png_size(data: bytes) -> tuple[int, int]:
    return struct.unpack(">II", data[16:24])


def test_render_dpi_scales_the_png(ur5e):
    pytest.importorskip("matplotlib")
    from poe2dh.views.plot import render

    dh = ur5e[1].dh
    w1, h1 = _png_size(render(dh, "x.png", dpi=50))
    w2, h2 = _png_size(render(dh, "x.png", dpi=100))
    assert w2 / w1 == pytest.approx(2, rel=0.1) and h2 / h1 == pytest.approx(2, rel=0.1)
    with pytest.raises(InputError, match="--dpi"):
        render(dh, "x.png", dpi=0)


# ------------------------------------------------------------------------------------ CLI
def test_version(capsys, monkeypatch):
    from importlib import metadata

    from poe2dh.cli.parser import _version

    with pytest.raises(SystemExit) as e:
        cli.main(["--version"])
    assert e.value.code == 0
    try:
        expected = metadata.version("poe2dh")
    except metadata.PackageNotFoundError:
        expected = poe2dh.__version__
    assert capsys.readouterr().out == f"poe2dh {expected}\n"

    def missing(name):
        raise metadata.PackageNotFoundError(name)

    monkeypatch.setattr(metadata, "version", missing)
    assert _version() == poe2dh.__version__


def test_plot_view_and_dpi_options(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    out = tmp_path / "top.png"
    assert cli.main(["plot", UR5E, "-o", str(out), "--view", "top", "--dpi", "50"]) == 0
    small = _png_size(out.read_bytes())
    assert cli.main(["plot", UR5E, "-o", str(out), "--view", "top", "--dpi", "100", "--force"]) == 0
    assert _png_size(out.read_bytes())[0] / small[0] == pytest.approx(2, rel=0.1)
    for args in (["--view", "sideways"], ["--dpi", "0"], ["--dpi", "100000"]):
        bad = tmp_path / "bad.png"
        capsys.readouterr()
        assert cli.main(["plot", UR5E, "-o", str(bad), *args]) == 2
        err = capsys.readouterr().err
        assert err.startswith("poe2dh: error:") and err.count("\n") == 1 and not bad.exists()


def test_every_option_has_help():
    missing = []

    def walk(parser, name):
        for a in parser._actions:
            if isinstance(a, argparse._HelpAction):
                continue
            if not (a.help or "").strip():
                missing.append(f"{name} {a.option_strings or a.dest}")
            if isinstance(a, argparse._SubParsersAction):
                for sub, p in a.choices.items():
                    walk(p, f"{name} {sub}")

    walk(cli.build_parser(), "poe2dh")
    assert not missing, missing


def test_the_notebook_page_covers_the_face():
    page = (ROOT / "docs" / "notebook.md").read_text(encoding="utf-8")
    for call in ("poe2dh.load(", "poe2dh.convert(", "to_dataframe()", "poe2dh.export(", "poe2dh.verify(",
                 "figure(", "print("):
        assert call in page, call
    assert "notebook.md" in (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
