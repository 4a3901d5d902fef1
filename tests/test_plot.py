"""``poe2dh plot``: a real image for every bundled robot, and the frames it draws are the robot's.

The geometry drawn is checked against Pinocchio's parse of the URDF: the
tool triad sits at Pinocchio's tool pose, and each joint's modified frame
lies on that joint's axis with z along it (Pinocchio's joint placement and
axis), at random q.
"""

from __future__ import annotations

import math
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from poe2dh import cli
from poe2dh.io import convert
from poe2dh.errors import InputError
from poe2dh.io import load

pytest.importorskip("matplotlib")

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = sorted((ROOT / "robots").glob("*.urdf"))


@pytest.mark.parametrize("path", ROBOTS, ids=lambda p: p.stem)
def test_plot_writes_a_real_image_for_every_robot(path, tmp_path):
    import matplotlib.image

    png, svg = tmp_path / "frames.png", tmp_path / "frames.svg"
    assert cli.main(["plot", str(path), "-o", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = matplotlib.image.imread(str(png))
    assert img.shape[0] > 300 and img.shape[1] > 300
    assert img[..., :3].std() > 0.05  # not a blank canvas
    n = load(str(path)).model.n
    q = ",".join(f"{0.3 * (-1) ** i:.2f}" for i in range(n))
    assert cli.main(["plot", str(path), "-o", str(svg), "--q", q, "--convention", "modified"]) == 0
    root = ET.parse(svg).getroot()
    assert root.tag.endswith("svg") and len(list(root.iter())) > 100


def test_plot_draws_hayati_frames(tmp_path):
    """--convention hayati: the frames after each hayati row are drawn and labelled H0..Hn (a PUMA, whose
    parallel shoulder axes put its standard D-H frames metres out)."""
    svg = tmp_path / "h.svg"
    q = "10 -20 30 -40 50 -60"
    assert cli.main(["plot", str(ROOT / "robots" / "puma560.urdf"), "-o", str(svg), "--convention", "hayati",
                     "--angles", "deg", "--q", q]) == 0
    text = svg.read_text(encoding="utf-8")
    for label in ("H0", "H3", "H6", "tool", "H_i: frame after row i"):
        assert label in text, label


def test_drawn_frames_are_the_robots(rng):
    from poe2dh.io import hayati_source
    from poe2dh.views.plot import _hayati_geometry, frames_at

    for path in ROBOTS:
        if path.stem == "screw_chain":  # urdfdom cannot parse Drake's screw joint
            continue
        src = load(str(path))
        dh = convert(src.model).dh
        pm = pin.buildModelFromXML(src.chain.urdf_text)
        data = pm.createData()
        reach = float(np.abs(src.model.M[:3, 3]).max()) + 1.0
        for _ in range(5):
            q = src.chain.lower + (src.chain.upper - src.chain.lower) * rng.random(dh.n)
            qp = pin.neutral(pm)
            for name, x in zip(src.model.names, q):
                jm = pm.joints[pm.getJointId(name)]
                if jm.nq == 2:
                    qp[jm.idx_q], qp[jm.idx_q + 1] = math.cos(x), math.sin(x)
                else:
                    qp[jm.idx_q] = x
            pin.framesForwardKinematics(pm, data, qp)
            fr = frames_at(dh, q)
            _, _, _, hayati_frames, _, hayati_tool = _hayati_geometry(hayati_source(src), q)
            base = data.oMf[pm.getFrameId(src.model.base_link)]
            tool = base.actInv(data.oMf[pm.getFrameId(src.model.tip_link)]).homogeneous
            assert np.allclose(fr.tool, tool, atol=1e-12 * reach)
            assert np.allclose(hayati_tool, tool, atol=1e-12 * reach)
            for i, name in enumerate(src.model.names):
                jid = pm.getJointId(name)
                oMi = base.actInv(data.oMi[jid])
                S = np.asarray(data.joints[jid].S).reshape(6)  # motion subspace (linear; angular), joint frame
                axis = oMi.rotation @ (S[:3] if src.model.types[i] == "P" else S[3:])
                # the modified frame i and the hayati frame after row i - 1 are on joint i's axis
                for G in (fr.modified[i], hayati_frames[i]):
                    assert abs(abs(float(G[:3, 2] @ axis)) - 1) < 1e-12  # z along the joint axis
                    if src.model.types[i] != "P":  # a revolute axis is a line: G's origin lies on it
                        off = G[:3, 3] - oMi.translation
                        assert np.linalg.norm(off - (off @ axis) * axis) < 1e-12 * reach


def test_bad_q_format_and_missing_matplotlib(tmp_path, monkeypatch, capsys):
    ur = str(ROOT / "robots" / "ur5e.urdf")
    assert cli.main(["plot", ur, "-o", str(tmp_path / "a.png"), "--q", "1", "2"]) == 2
    assert cli.main(["plot", ur, "-o", str(tmp_path / "a.gif")]) == 2
    assert cli.main(["plot", ur, "-o", str(tmp_path / "a.png"), "--q", "1,2,3,4,5,x"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 3 and all(e.startswith("poe2dh: error: ") for e in err)
    assert not any(tmp_path.iterdir())  # nothing half-written
    from poe2dh.views import plot

    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    with pytest.raises(InputError, match=r"pip install 'poe2dh\[plot\]'"):
        plot.render(convert(load(ur).model).dh, "x.png")
