"""``poe2dh convert --format ...`` and ``poe2dh show``: every export, checked against an oracle.

Expected values are never produced by the code under test:

* machine-readable exports (json, csv, yaml) are read back and their FK is
  compared with Pinocchio's FK of the source (Pinocchio's own parse of the
  URDF; for inputs Pinocchio cannot parse, a Pinocchio model built from the
  source's POE twists);
* the D-H URDF is parsed by Pinocchio and compared with Pinocchio's parse of
  the source URDF (1e-12 x reach);
* the rtb script is executed with roboticstoolbox-python where installed
  (a separate venv is fine: $POE2DH_RTB_PYTHON, default /tmp/rtbvenv/bin/python);
* the MATLAB script is evaluated by a small model of the documented
  rigidBodyTree rules (setFixedTransform "dh": standard D-H, "mdh": modified,
  rows [a alpha d theta], theta of a revolute and d of a prismatic joint
  replaced by the joint variable), MATLAB not being available;
* text renderings are compared with golden files, checked by hand (see GOLDEN).
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from poe2dh import cli
import poe2dh.io as exporters
from poe2dh.formats.urdf import urdf_limits
from poe2dh.core import lie
from poe2dh.io import convert
from poe2dh.errors import InputError
from poe2dh.io import load
from poe2dh.core.poe import length_scale
from poe2dh.checks.verify import pinocchio_from_poe, quiet_stderr as quiet_fd2
from test_golden import POE_ACTUAL as _ACTUAL, POE_NOMINAL as _NOMINAL, matrix_text

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = sorted((ROOT / "robots").glob("*.urdf"))
GOLDEN = ROOT / "tests" / "data" / "golden"
PINOCCHIO_READABLE = [p for p in ROBOTS if p.stem != "screw_chain"]  # urdfdom rejects Drake's screw joint

# SPEC section 5: the nominal PUMA 560 POE matrix (mm) and the actual one (helical joints, scales).
POE_NOMINAL, POE_ACTUAL = matrix_text(_NOMINAL), matrix_text(_ACTUAL)


def pin_fk_urdf(urdf_text: str, base: str, tip: str, names, Q) -> np.ndarray:
    """Pinocchio's own parse of a URDF: placement of tip relative to base at each q (joints by name)."""
    with quiet_fd2():
        pm = pin.buildModelFromXML(urdf_text)
    return pin_placements(pm, pm.createData(), base, tip, names, Q)


def pin_placements(pm, data, base: str, tip: str, names, Q) -> np.ndarray:
    """(N, 4, 4) placement of frame tip relative to frame base in Pinocchio model pm at each q (joints by name)."""
    fb, ft = pm.getFrameId(base), pm.getFrameId(tip)
    slots = [(pm.joints[pm.getJointId(n)].idx_q, pm.joints[pm.getJointId(n)].nq) for n in names]
    out = np.empty((len(Q), 4, 4))
    for k, q in enumerate(Q):
        qp = pin.neutral(pm)
        for (iq, nq), x in zip(slots, q):
            if nq == 2:  # continuous joint: (cos, sin)
                qp[iq], qp[iq + 1] = math.cos(x), math.sin(x)
            else:
                qp[iq] = x
        pin.framesForwardKinematics(pm, data, qp)
        out[k] = data.oMf[fb].actInv(data.oMf[ft]).homogeneous
    return out


def pin_fk_poe(model, Q) -> np.ndarray:
    pm, s = pinocchio_from_poe(model)
    data = pm.createData()
    fid = pm.getFrameId("tool")
    out = np.empty((len(Q), 4, 4))
    for k, q in enumerate(Q):
        pin.framesForwardKinematics(pm, data, s * q)
        out[k] = data.oMf[fid].homogeneous
    return out


def oracle(src, Q):
    """Pinocchio FK of a loaded source: its own URDF parse when it can, else built from the POE twists."""
    if src.chain is not None and "H" not in src.model.types:
        return pin_fk_urdf(src.chain.urdf_text, src.model.base_link, src.model.tip_link, src.model.names, Q)
    return pin_fk_poe(src.model, Q)


def errors(T, T_ref, reach):
    dp = np.linalg.norm(T[:, :3, 3] - T_ref[:, :3, 3], axis=1).max() / reach
    R = np.einsum("nji,njk->nik", T_ref[:, :3, :3], T[:, :3, :3])
    rot = np.linalg.norm(lie.log3(R), axis=1).max()
    return dp, rot


def configurations(src, n=200, seed=7):
    rng = np.random.default_rng(seed)
    if src.chain is not None:
        lo, up = src.chain.lower, src.chain.upper
    else:
        lo, up = np.full(src.model.n, -math.pi), np.full(src.model.n, math.pi)
    return lo + (up - lo) * rng.random((n, src.model.n))


@pytest.fixture
def puma_nominal(tmp_path):
    p = tmp_path / "puma560_nominal.txt"
    p.write_text(POE_NOMINAL)
    return p


@pytest.fixture
def puma_actual(tmp_path):
    p = tmp_path / "puma560_actual.txt"
    p.write_text(POE_ACTUAL)
    return p


def sources(puma_nominal, puma_actual):
    out = [(str(p), None) for p in ROBOTS]
    return out + [(str(puma_nominal), "mm"), (str(puma_actual), "mm")]


# ------------------------------------------------------------------ machine-readable: read back, FK vs Pinocchio

@pytest.mark.parametrize("fmt", ["json", "csv", "yaml"])
@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize("angles", ["rad", "deg"])
def test_machine_formats_read_back_reproduce_fk(fmt, convention, angles, puma_nominal, puma_actual, tmp_path):
    for path, unit in sources(puma_nominal, puma_actual):
        src = load(path, unit=unit)
        dh = convert(src.model, warn=False).dh
        out = tmp_path / f"{Path(path).stem}.{fmt}"
        out.write_text(exporters.export(dh, fmt, convention, angles))
        back = load(str(out))
        assert back.kind == f"dh-{fmt}"
        assert back.model.names == src.model.names and back.model.types == src.model.types
        Q = configurations(src)
        reach = length_scale(src.model)
        # Pinocchio's parse of the source vs FK of what we read back (through D-H -> POE).
        from poe2dh.core.poe import fk

        dp, rot = errors(fk(back.model, Q), oracle(src, Q), reach)
        # (the actual PUMA's near-parallel joints 2-3, |d| ~ 560 mm, cost only ~eps |d| / reach ~ 2e-16)
        assert dp < 1e-12 and rot < 1e-12, (path, dp, rot)


def test_precision_rounds_machine_formats(tmp_path):
    src = load(str(ROOT / "robots" / "ur5e.urdf"))
    dh = convert(src.model).dh
    text = exporters.export(dh, "csv", precision=4)
    numbers = [c for line in text.splitlines() if not line.startswith(("#", "row")) for c in line.split(",")[4:] if c]
    assert numbers and all(len(re.sub(r"[-.]|e.*$", "", c).lstrip("0")) <= 4 for c in numbers), numbers
    out = tmp_path / "ur5e.csv"
    out.write_text(text)
    Q = configurations(src, 50)
    from poe2dh.core.poe import fk

    dp, _ = errors(fk(load(str(out)).model, Q), oracle(src, Q), length_scale(src.model))
    assert dp < 1e-3  # 4 digits of pi/2 and the offsets: a millimetre-class error, not an exact table
    doc = json.loads(exporters.export(dh, "json", precision=3))
    assert doc["joints"][0]["alpha"] == 1.57


def test_yaml_numbers_are_floats_for_pyyaml():
    import yaml

    from poe2dh.core.dh import DHModel

    # 1e-05 is a string in YAML 1.1 (PyYAML) unless written 1.0e-05.
    m = DHModel([1e-5, 2e20, 0, 0], [[1e-5, -3e-7, 1e-300, 5e-324]], [0, 0], ("R",))
    doc = yaml.safe_load(exporters.export(m, "yaml"))
    assert doc["base"]["theta"] == 1e-5 and doc["base"]["d"] == 2e20
    assert [doc["joints"][0][k] for k in ("theta", "d", "alpha", "a")] == [1e-5, -3e-7, 1e-300, 5e-324]


def test_csv_poe_matrix_still_a_matrix(tmp_path):
    p = tmp_path / "puma.csv"
    p.write_text("\n".join(",".join(line.split()) for line in POE_NOMINAL.splitlines()) + "\n")
    assert load(str(p), unit="mm").kind == "matrix"


def test_csv_reader_messages(tmp_path):
    def read(text):
        p = tmp_path / "t.csv"
        p.write_text(text)
        return load(str(p))

    head = "theta [rad],d [m],alpha [rad],a [m]\n0,0.1,pi/2,0\n"
    with pytest.raises(InputError, match="convention"):
        read(head)
    with pytest.raises(InputError, match="angle unit"):
        read("# convention: standard\ntheta,d,alpha,a\n0,0.1,1,0\n")
    with pytest.raises(InputError, match="unknown column 'offset'"):
        read("# convention: standard\ntheta [rad],d,alpha,a,offset\n0,0.1,1,0,3\n")
    with pytest.raises(InputError, match=r"t\.csv:3: theta: not a number: 'x'"):
        read("# convention: standard\n" + head.replace("0,0.1", "x,0.1"))
    with pytest.raises(InputError, match="has no alpha"):
        read("# convention: modified\nrow,theta [rad],d,alpha,a\nbase,0,0,1,0\n1,0,0,0,0\n")
    # pi expressions and degrees: the same robot
    a = read("# convention: standard\n" + head).model
    b = read("# convention: standard\ntheta [deg],d [m],alpha [deg],a [m]\n0,0.1,90,0\n").model
    assert np.allclose(a.twists, b.twists, atol=1e-15) and np.allclose(a.M, b.M, atol=1e-15)


def test_yaml_without_pyyaml_is_a_clear_error(tmp_path, monkeypatch):
    p = tmp_path / "t.yaml"
    p.write_text("schema: poe2dh/general-dh/v1\n")
    monkeypatch.setitem(sys.modules, "yaml", None)  # makes 'import yaml' raise ImportError
    with pytest.raises(InputError, match=re.escape("pip install 'poe2dh[yaml]'")):
        load(str(p))


# ------------------------------------------------------------------ URDF: Pinocchio parses the export

def _erd_chains(erd):
    return [(erd / "ur_description/urdf/ur5_robot.urdf", None),
            (erd / "panda_description/urdf/panda.urdf", "panda_link8"),
            (erd / "kinova_description/robots/kinova.urdf", None)]


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_urdf_export_parsed_by_pinocchio_matches_source(convention, erd, tmp_path):
    cases = [(p, None) for p in PINOCCHIO_READABLE] + _erd_chains(erd)
    for path, tip in cases:
        src = load(str(path), tip=tip)
        dh = convert(src.model, warn=False).dh
        text = exporters.export(dh, "urdf", convention, limits=urdf_limits(src.chain.urdf_text))
        Q = configurations(src)
        T = pin_fk_urdf(text, src.model.base_link, src.model.tip_link, src.model.names, Q)
        dp, rot = errors(T, oracle(src, Q), length_scale(src.model))
        assert dp < 1e-12 and rot < 1e-12, (path, dp, rot)
        # the source's limits survive (Pinocchio's reading of both files)
        with quiet_fd2():
            a, b = pin.buildModelFromXML(src.chain.urdf_text), pin.buildModelFromXML(text)
        for name in src.model.names:
            ja, jb = a.joints[a.getJointId(name)], b.joints[b.getJointId(name)]
            assert ja.nq == jb.nq
            if ja.nq == 1:
                assert a.lowerPositionLimit[ja.idx_q] == b.lowerPositionLimit[jb.idx_q]
                assert a.upperPositionLimit[ja.idx_q] == b.upperPositionLimit[jb.idx_q]


def test_urdf_export_every_link_frame_is_a_dh_frame():
    """Every movable joint turns about z of its child (axis 0 0 1); the standard frames are dh_frame_i."""
    src = load(str(ROOT / "robots" / "ur5e.urdf"))
    dh = convert(src.model).dh
    text = exporters.export(dh, "urdf", "standard")
    assert text.count('<axis xyz="0 0 1"/>') == dh.n
    with quiet_fd2():
        pm = pin.buildModelFromXML(text)
    data = pm.createData()
    pin.framesForwardKinematics(pm, data, pin.neutral(pm))
    from poe2dh.conversion.standard import joint_frames

    # dh_frame_{i-1} has z on joint i's axis: compare with the joint axis of the source (base frame, q = 0)
    frames = joint_frames(src.model)
    for i in range(dh.n):
        F = data.oMf[pm.getFrameId(f"dh_frame_{i}")].homogeneous
        assert np.allclose(F, frames[i], atol=1e-12)


def test_urdf_export_mm_to_metres_and_helical(puma_nominal, tmp_path):
    src = load(str(puma_nominal), unit="mm")
    text = exporters.export(convert(src.model).dh, "urdf")
    Q = configurations(src, 50)
    T = pin_fk_urdf(text, "base", "tool", src.model.names, Q)
    ref = pin_fk_poe(src.model, Q)
    ref[:, :3, 3] /= 1000.0
    dp, rot = errors(T, ref, length_scale(src.model) / 1000)
    assert dp < 1e-12 and rot < 1e-12
    # screw joints: Drake's extension, which our loader reads (urdfdom cannot)
    src = load(str(ROOT / "robots" / "screw_chain.urdf"))
    for convention in ("standard", "modified"):
        out = tmp_path / f"screw_{convention}.urdf"
        out.write_text(exporters.export(convert(src.model).dh, "urdf", convention))
        assert 'type="screw"' in out.read_text()
        back = load(str(out))
        Q = configurations(src, 100)
        from poe2dh.core.poe import fk

        dp, rot = errors(fk(back.model, Q), pin_fk_poe(src.model, Q), length_scale(src.model))
        assert dp < 1e-12 and rot < 1e-12


def test_urdf_export_refuses_what_urdf_cannot_say(puma_actual):
    dh = convert(load(str(puma_actual), unit="mm").model, warn=False).dh
    with pytest.raises(InputError, match=r"joint 1 \('joint1'\) has scale"):
        exporters.export(dh, "urdf")
    ur = convert(load(str(ROOT / "robots" / "ur5e.urdf")).model).dh
    with pytest.raises(InputError, match="radians"):
        exporters.export(ur, "urdf", angle_unit="deg")


# ------------------------------------------------------------------ rtb: run it with roboticstoolbox-python

def rtb_fkine(exe: str, jobs, tmp_path) -> list:
    """[(script, Q (N, n))] -> per script, robot.fkine(q) of its 'robot' at each q, as (N, 4, 4) lists.

    One interpreter for all scripts (importing roboticstoolbox takes a second); each script runs as written."""
    runner = tmp_path / "rtb_run.py"
    runner.write_text(
        "import json, runpy, sys\n"
        "out = []\n"
        "for script, Q in json.load(open(sys.argv[1])):\n"
        "    robot = runpy.run_path(script)['robot']\n"
        "    out.append([robot.fkine(q).A.tolist() for q in Q])\n"
        "json.dump(out, sys.stdout)\n")
    spec = tmp_path / "rtb_jobs.json"
    spec.write_text(json.dumps([[str(script), np.asarray(Q).tolist()] for script, Q in jobs]))
    run = subprocess.run([exe, str(runner), str(spec)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    return [np.array(T) for T in json.loads(run.stdout)]


def _rtb_python():
    """A python that imports roboticstoolbox: this one, or $POE2DH_RTB_PYTHON (default /tmp/rtbvenv/bin/python)."""
    try:
        import roboticstoolbox  # noqa: F401

        return sys.executable
    except ImportError:
        pass
    exe = os.environ.get("POE2DH_RTB_PYTHON", "/tmp/rtbvenv/bin/python")
    if not os.path.exists(exe):
        return None
    ok = subprocess.run([exe, "-c", "import roboticstoolbox"], capture_output=True, timeout=120)
    return exe if ok.returncode == 0 else None


def test_rtb_script_executed_by_roboticstoolbox(tmp_path):
    """Every convention and angle unit, every Pinocchio-readable robot: one interpreter runs all the scripts."""
    exe = _rtb_python()
    if exe is None:
        pytest.fail("roboticstoolbox-python is a test dependency (pip install -e '.[test]', or set "
                    "POE2DH_RTB_PYTHON to a python that has it)")
    jobs = []
    for convention in ("standard", "modified"):
        for angles in ("rad", "deg"):
            for path in PINOCCHIO_READABLE:
                src = load(str(path))
                Q = configurations(src, 30)
                script = tmp_path / f"{path.stem}_{convention}_{angles}.py"
                script.write_text(exporters.export(convert(src.model).dh, "rtb", convention, angles))
                jobs.append((path, src, Q, script))
    for (path, src, Q, script), T in zip(jobs, rtb_fkine(exe, [(script, Q) for _, _, Q, script in jobs], tmp_path)):
        dp, rot = errors(T, oracle(src, Q), length_scale(src.model))
        assert dp < 1e-12 and rot < 1e-12, (script.name, dp, rot)


def test_rtb_helical_is_an_error_naming_the_joint():
    dh = convert(load(str(ROOT / "robots" / "screw_chain.urdf")).model).dh
    with pytest.raises(InputError, match=r"joint 2 \('joint2'\) is helical"):
        exporters.export(dh, "rtb")


# ------------------------------------------------------------------ MATLAB: the documented rigidBodyTree rules

def _rz(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def _rx(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def _tr(x, y, z):
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def _matlab_value(tok: str) -> float:
    m = re.fullmatch(r"deg2rad\((.+)\)", tok)
    return math.radians(float(m.group(1))) if m else float(tok)


def matlab_tree_fk(script: str, tip: str, Q) -> np.ndarray:
    """FK of a rigidBodyTree script per the toolbox's documentation of setFixedTransform.

    "dh": [a alpha d theta] -> Rz(theta) Tz(d) Tx(a) Rx(alpha) (joint motion about/along the parent z, then
    ChildToJointTransform); "mdh": Rx(alpha) Tx(a) Rz(theta) Tz(d).  For a revolute joint theta is ignored
    and replaced by q, for a prismatic joint d is.
    """
    bodies, order = {}, []
    cur, base, parent = {}, None, None
    for line in script.splitlines():
        line = line.split("%", 1)[0].strip()
        if m := re.fullmatch(r"robot\.BaseName = '(.*)';", line):
            base = m.group(1)
        elif m := re.fullmatch(r"body = rigidBody\('(.*)'\);", line):
            cur = {"name": m.group(1)}
        elif m := re.fullmatch(r"joint = rigidBodyJoint\('(.*)', '(fixed|revolute|prismatic)'\);", line):
            cur.update(joint=m.group(1), type=m.group(2))
        elif m := re.fullmatch(r"setFixedTransform\(joint, \[(.*)\], '(dh|mdh)'\);", line):
            cur.update(params=[_matlab_value(t) for t in m.group(1).split()], mode=m.group(2))
        elif m := re.fullmatch(r"setFixedTransform\(joint, \[(.*)\]\);", line):  # a 4x4 tform
            cur.update(tform=np.array([[float(t) for t in r.split()] for r in m.group(1).split(";")]), mode="tform")
        elif m := re.fullmatch(r"addBody\(robot, body, parent\);", line):
            bodies[cur["name"]] = dict(cur, parent=parent)
            order.append(cur["name"])
        elif m := re.fullmatch(r"parent = '(.*)';", line):
            parent = m.group(1)
        elif line and not line.startswith(("robot = rigidBodyTree(", "body.Joint = joint;")):
            raise AssertionError(f"unexpected MATLAB statement: {line}")
    movable = [b for b in order if bodies[b]["type"] != "fixed"]
    chain = []
    b = tip
    while b != base:
        chain.append(b)
        b = bodies[b]["parent"]
    chain.reverse()
    out = np.empty((len(Q), 4, 4))
    for k, q in enumerate(Q):
        T = np.eye(4)
        for b in chain:
            info = bodies[b]
            if info["mode"] == "tform":  # JointToParentTransform, then the joint's motion along/about its z
                x = q[movable.index(b)] if info["type"] != "fixed" else 0.0
                T = T @ info["tform"] @ (_rz(x) if info["type"] == "revolute" else _tr(0, 0, x))
                continue
            a, alpha, d, theta = info["params"]
            if info["type"] == "revolute":
                theta = q[movable.index(b)]
            elif info["type"] == "prismatic":
                d = q[movable.index(b)]
            if info["mode"] == "dh":
                T = T @ _rz(theta) @ _tr(0, 0, d) @ _tr(a, 0, 0) @ _rx(alpha)
            else:
                T = T @ _rx(alpha) @ _tr(a, 0, 0) @ _rz(theta) @ _tr(0, 0, d)
        out[k] = T
    return out


@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize("angles", ["rad", "deg"])
def test_matlab_script_by_the_documented_toolbox_rules(convention, angles, puma_nominal):
    for path, unit in [(str(p), None) for p in PINOCCHIO_READABLE] + [(str(puma_nominal), "mm")]:
        src = load(path, unit=unit)
        script = exporters.export(convert(src.model).dh, "matlab", convention, angles)
        assert "[a alpha d theta]" in script
        Q = configurations(src, 50)
        T = matlab_tree_fk(script, src.model.tip_link, Q)
        dp, rot = errors(T, oracle(src, Q), length_scale(src.model))
        assert dp < 1e-12 and rot < 1e-12, (path, dp, rot)
        # joint variables: the source's joint names, in order
        assert re.findall(r"rigidBodyJoint\('([^']*)', '(?:revolute|prismatic)'\)", script) == list(src.model.names)


def test_matlab_helical_is_an_error_naming_the_joint():
    dh = convert(load(str(ROOT / "robots" / "screw_chain.urdf")).model).dh
    with pytest.raises(InputError, match=r"joint 2 \('joint2'\) is helical"):
        exporters.export(dh, "matlab")


# ------------------------------------------------------------------ text formats: golden renderings
#
# The golden files were written once by the code and then checked by hand, value by value, against
# SPEC section 5's nominal PUMA table (rows base, 1-6, tool; theta d alpha a):
#   base 0 0 0 0 | 1: 0 0 pi/2 0 | 2: 0 0 0 100 | 3: 0 -50 pi/2 150 | 4: pi 20 pi/2 0 | 5: pi 0 pi/2 0 |
#   6: 0 0 pi 0 | tool 0 0
# with pi/2 = 1.5708 and pi = 3.14159 at 6 significant digits; for the modified form by SPEC section 2's
# regrouping (alpha'_1 = alpha_b = 0, a'_1 = a_b = 0, alpha'_(i+1) = alpha_i, a'_(i+1) = a_i, tool
# alpha'_t = alpha_6 = 180 deg, a'_t = 0; theta_i and d_i unchanged, so rows 4, 5 read q + 180 deg and row
# 3 d = -50).  Units (mm, rad/deg), convention and the joint-variable marking (the 'variable' column in
# text; 'q_i + offset' cells in markdown and latex) were checked too.  A change here must be re-checked.

GOLDEN_CASES = [(fmt, conv, au, f"puma560_nominal_{conv}_{au}.{ext}")
                for fmt, ext in (("text", "txt"), ("markdown", "md"), ("latex", "tex"))
                for conv, au in (("standard", "rad"), ("modified", "deg"))]


@pytest.mark.parametrize("fmt,convention,angles,golden", GOLDEN_CASES)
def test_text_formats_match_golden_renderings(fmt, convention, angles, golden, puma_nominal, tmp_path, capsys):
    out = tmp_path / "out"
    code = cli.main(["convert", str(puma_nominal), "--unit", "mm", "--format", fmt, "--convention", convention,
                     "--angles", angles, "-o", str(out)])
    assert code == 0
    assert out.read_text() == (GOLDEN / golden).read_text()


def test_markdown_and_latex_tables_are_well_formed():
    for path in ROBOTS:
        dh = convert(load(str(path)).model, warn=False).dh
        md = exporters.export(dh, "markdown", "modified", "deg").splitlines()
        rows = [line for line in md if line.startswith("|")]
        assert len(rows) == dh.n + 4  # header, rule, base, joints, tool
        assert len({line.count("|") - line.count("\\|") for line in rows}) == 1
        for i in range(1, dh.n + 1):  # each joint's variable appears once (helical: theta and d), in its own row
            want = 2 if dh.types[i - 1] == "H" else 1
            assert sum(len(re.findall(rf"\bq{i}\b", r)) for r in rows) == want
            assert len(re.findall(rf"\bq{i}\b", rows[2 + i])) == want
        tex = exporters.export(dh, "latex").splitlines()
        body = [line for line in tex if line.endswith(r"\\") and not line.startswith(r"\multicolumn")]
        assert len(body) == dh.n + 3
        assert len({line.count("&") for line in body}) == 1


# ------------------------------------------------------------------ show

def test_show_puts_the_three_forms_and_the_dh_row_side_by_side(puma_nominal, capsys):
    assert cli.main(["show", str(puma_nominal), "--unit", "mm"]) == 0
    text = capsys.readouterr().out
    P = np.array([[float(x) for x in line.split()] for line in POE_NOMINAL.splitlines()])
    M = pin.exp6(pin.Motion(P[3:, 6].copy(), P[:3, 6].copy()))
    blocks = text.split("\njoint ")[1:]
    assert len(blocks) == 6
    for i, block in enumerate(blocks):
        rows = [line for line in block.splitlines() if re.match(r"\s+[wv]_[xyz]\s", line)]
        cols = np.array([[float(x) for x in r.split("|")[0].split()[1:4]] for r in rows])
        assert np.allclose(cols[:, 0], P[:, i])  # base twist: SPEC's column
        # tool twist B_i = Ad(M^-1) xi_i, by Pinocchio (Motion is (linear, angular))
        mb = M.actInv(pin.Motion(P[3:, i].copy(), P[:3, i].copy()))
        assert np.allclose(cols[:, 1], np.concatenate([mb.angular, mb.linear]), atol=1e-4)
        # local twist in the D-H frame of a revolute joint: (0, 0, 1, 0, 0, 0)
        assert np.allclose(cols[:, 2], [0, 0, 1, 0, 0, 0])
    assert "alpha" in blocks[0] and "3.14159" in blocks[3]  # row 4: theta = pi (SPEC section 5)


# ------------------------------------------------------------------ CLI

def test_cli_every_format_writes_a_file(tmp_path):
    src = ROOT / "robots" / "stanford_arm.urdf"
    for fmt in exporters.FORMATS:
        out = tmp_path / f"x.{fmt}"
        assert cli.main(["convert", str(src), "--format", fmt, "-o", str(out)]) == 0
        assert out.stat().st_size > 200


def test_cli_refusals_exit_2(tmp_path, capsys):
    screw = str(ROOT / "robots" / "screw_chain.urdf")
    assert cli.main(["convert", screw, "--format", "rtb"]) == 2
    assert cli.main(["convert", screw, "--format", "urdf", "--angles", "deg"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(line.startswith("poe2dh: error: ") for line in err)


def test_importing_the_cli_stays_light():
    code = ("import sys, poe2dh.cli; heavy = [m for m in ('matplotlib', 'pinocchio', 'yourdfpy', 'yaml') "
            "if m in sys.modules]; print(heavy)")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert run.stdout.strip() == "[]"
