"""The hayati table in identifiability and calibration.

Expected values: the count C3 = 5h + 4r + 2t + n + 6 from the joint types;
rank losses derived by hand from the products (written out at each test);
finite differences of the table's own FK (core.hayati.fk, which shares no
code with the Jacobian) for the Jacobian; the fitted POE model's FK
(core.poe.fk) for the table's FK.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import replace

import numpy as np
import pytest

from conftest import ROBOTS, cli_run
from poe2dh import cli
from poe2dh.calibration.fit import calibrate
from poe2dh.calibration.identifiability import identifiability, numerical_rank, parallel_steps
from poe2dh.calibration.jacobians import hayati_jacobian, scaled
from poe2dh.calibration.measurements import perturb, simulate
from poe2dh.conversion.hayati import poe_to_hayati
from poe2dh.conversion.standard import poe_to_dh
from poe2dh.core import hayati as hy
from poe2dh.core import lie, poe
from poe2dh.io import load

from test_identification import counts, fd_twists, random_chain

POE_NOMINAL_FILE = ROBOTS / "puma560_nominal_poe.txt"
POE_ACTUAL_FILE = ROBOTS / "puma560_actual_poe.txt"


def tilted_ur5e():
    """The UR5e on a base turned 0.37 rad off vertical and moved, with a tool 36 mm off the flange axis.

    Base: B = exp(xi_B) applied to the whole chain (twists Ad(B) xi, M -> B M);
    tool: M -> M Tx Ty Tz, a pure offset (the tool z stays parallel to joint 6).
    """
    m = load(str(ROBOTS / "ur5e.urdf")).model
    B = lie.exp(np.r_[0.3, -0.2, 0.5, 0.1, 0.05, 0.2])
    tool = lie.exp(np.r_[0, 0, 0, 0.03, -0.02, 0.05])
    return replace(m, twists=lie.adjoint_apply(B, m.twists), M=B @ m.M @ tool)


def hayati_rank(model, Q):
    J, names, kinds = hayati_jacobian(poe_to_hayati(model), Q)
    return len(names), numerical_rank(scaled(J, kinds, poe.length_scale(model)))[0]


# --------------------------------------------------------------------------- the Jacobian
def _moved(table: hy.HayatiModel, name: str, h: float) -> hy.HayatiModel:
    """The table with the parameter `name` (row.parameter) moved by h, by the table's own definition."""
    base, joints, tool = table.base.copy(), table.joints.copy(), table.tool.copy()
    pitch, scale = table.pitch.copy(), table.scale.copy()
    row, par = name.rsplit(".", 1)
    if row == "base":
        base[hy.PARAMETERS[table.kinds[0]].index(par)] += h
    elif row == "tool":
        tool[("theta", "d").index(par)] += h
    else:
        i = table.names.index(row)
        if par == "pitch":
            pitch[i] += h
        elif par == "scale":
            scale[i] += h
        else:
            joints[i, hy.PARAMETERS[table.kinds[i + 1]].index(par)] += h
    return replace(table, base=base, joints=joints, tool=tool, pitch=pitch, scale=scale)


@pytest.mark.parametrize("which", ["RHRP", "HPRPH", "RRRRRR", "ur5e-tilted", "ur5e"])
def test_hayati_jacobian_against_finite_differences(which):
    if which.startswith("ur5e"):
        model = tilted_ur5e() if which == "ur5e-tilted" else load(str(ROBOTS / "ur5e.urdf")).model
    else:
        model = random_chain(5, which)
        tw = model.twists.copy()
        w0 = tw[0, :3] if which[0] != "P" else tw[0, 3:]
        u = w0 / np.linalg.norm(w0) + np.r_[0.05, -0.03, 0.02]  # joint 2 near-parallel to joint 1: a Hayati step
        u /= np.linalg.norm(u)
        tw[1] = np.r_[0, 0, 0, u] if which[1] == "P" else np.r_[u, np.cross([0.3, -0.2, 0.1], u)]
        model = replace(model, twists=tw)
    table = poe_to_hayati(model)
    assert hy.HAYATI_STEP in table.kinds and hy.DH_STEP in table.kinds
    Q = np.random.default_rng(4).uniform(-2, 2, (6, table.n))
    J, names, _ = hayati_jacobian(table, Q)
    T = hy.fk(table, Q)
    for k, name in enumerate(names):
        fd = fd_twists(lambda h, name=name: hy.fk(_moved(table, name, h), Q), T)
        np.testing.assert_allclose(J[:, :, k], fd, atol=1e-7, err_msg=name)


# --------------------------------------------------------------------------- ranks
def test_tilted_ur5e_hayati_rank_is_c3_dh_rank_loses_one_per_parallel_step():
    """C3 = 4 * 6 + 6 + 6 = 36.  The tilted base leaves base z skew to joint 1 and the tool offset moves
    the tool z off joint 6's line (parallel, not coincident): no coincident pair.  Parallel pairs:
    joints 2-3, 3-4 and joint 6-tool; a D-H step Rz Tz(d) Rx(0) Tx then lets d and the next row's
    Tz act along one axis (one rank each), a Hayati step has no d (none)."""
    model = tilted_ur5e()
    rep = identifiability(model, samples=60, seed=2)
    d = rep.to_dict()
    c3, _ = counts(model.types)
    assert d["formula_count"] == c3 == 36
    assert d["hayati_parameter_count"] == 36 and d["hayati_rank"] == c3
    steps = parallel_steps(poe_to_dh(model, warn=False), poe.length_scale(model))
    assert len(steps) == 3 and all("(parallel" in s for s in steps)
    assert d["dh_rank"] == c3 - 3
    assert d["poe_rank"] == c3


def test_bundled_ur5e_coincident_pairs_cost_each_convention():
    """The UR5e as shipped: base z on joint 1's line and the tool z on joint 6's (coincident), joints
    2-3-4 parallel.  D-H: 2 per coincident pair (d merges with the next d, theta with the next
    theta), 1 per parallel one: 36 - 2 - 1 - 1 - 2 = 30.  Hayati: the step to a coincident axis has
    its crossing point at the origin, x = y = 0, a regular point of Tx(x) Ty(y) (a polar angle
    there would turn the frame as the next row's theta does): 0 per coincident or parallel pair, 36."""
    rep = identifiability(load(str(ROBOTS / "ur5e.urdf")).model, samples=60, seed=2)
    d = rep.to_dict()
    assert (d["dh_rank"], d["hayati_rank"], d["formula_count"]) == (30, 36, 36)
    text = rep.to_text()
    for pair, cost in (("base -> shoulder_pan_joint", "coincident, costs the standard D-H table 2 ranks, the "
                                                      "hayati table 0"),
                       ("wrist_3_joint -> tool", "coincident, costs the standard D-H table 2 ranks, the hayati "
                                                 "table 0"),
                       ("shoulder_lift_joint -> elbow_joint", "parallel, costs the standard D-H table 1 rank, "
                                                              "the hayati table 0")):
        assert f"  {pair}: {cost}" in text
    assert "hayati (parallel-safe) table at this robot" in text


@pytest.mark.parametrize("name,opts", [("ur5e.urdf", {}), ("panda.urdf", {}), ("puma560.urdf", {}),
                                       ("stanford_arm.urdf", {}), ("scara.urdf", {}), ("screw_chain.urdf", {}),
                                       ("puma560_nominal_poe.txt", {"unit": "mm"}),
                                       ("puma560_actual_poe.txt", {"unit": "mm"})])
def test_bundled_robots_hayati_rank_is_the_poe_rank(name, opts):
    """Every bundled robot at its own table, within its joint limits: hayati rank = POE rank = C3, coincident
    base and tool steps included (UR5e, Panda, PUMA: base z on joint 1's line); the D-H rank is lower
    wherever the table has parallel or coincident pairs."""
    src = load(str(ROBOTS / name), **opts)
    rep = identifiability(src.model, samples=24, seed=2, lower=src.limits[0], upper=src.limits[1])
    d = rep.to_dict()
    assert d["hayati_rank"] == d["poe_rank"] == d["formula_count"] == counts(src.model.types)[0], d
    assert d["dh_rank"] < d["poe_rank"] or not rep.parallel_steps
    assert ", the hayati table 1" not in rep.to_text()


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("types", ["RRRRR", "RRHRP", "RRRRRR"])
def test_coincident_revolute_axes_cost_dh_two_and_hayati_nothing(types, seed):
    """Joint 3 on joint 2's line (and, for 6 joints, joint 6 on joint 5's): per coincident pair the
    D-H table loses 2 and the hayati table nothing (see the test above); nor does the POE chart."""
    model = random_chain(seed, types)
    tw = model.twists.copy()
    pairs = [(1, 2)] + ([(4, 5)] if len(types) == 6 else [])
    for i, j in pairs:
        tw[j] = 1.3 * tw[i] / np.linalg.norm(tw[i, :3])
    model = replace(model, twists=tw)
    Q = np.random.default_rng(1).uniform(-3, 3, (60, model.n))
    c3, _ = counts(types)
    p, rank = hayati_rank(model, Q)
    assert rank == c3
    rep = identifiability(model, samples=60, seed=1)
    assert rep.blocks["dh"].rank == c3 - 2 * len(pairs)
    assert rep.blocks["hayati"].rank == rank and rep.blocks["poe"].rank == c3
    assert rep.to_text().count(": coincident, costs the standard D-H table 2 ranks, the hayati table 0") == len(pairs)


@pytest.mark.parametrize("seed", range(3))
def test_parallel_revolute_axes_cost_hayati_nothing(seed):
    """Joint 3 parallel to joint 2, 0.4 L off its line: D-H loses 1, hayati none (rank C3)."""
    model = random_chain(seed, "RRRRR")
    tw = model.twists.copy()
    u = tw[1, :3] / np.linalg.norm(tw[1, :3])
    r = np.cross(u, tw[1, 3:]) + 0.4 * np.cross(u, [0.3, 0.8, -0.5]) / np.linalg.norm(np.cross(u, [0.3, 0.8, -0.5]))
    tw[2] = np.r_[u, np.cross(r, u)]
    model = replace(model, twists=tw)
    rep = identifiability(model, samples=60, seed=1)
    c3, _ = counts(model.types)
    assert rep.blocks["hayati"].rank == c3 and rep.blocks["dh"].rank == c3 - 1


# --------------------------------------------------------------------------- calibration
@pytest.fixture(scope="module")
def puma_loop():
    """The PUMA 560 loop: 100 noisy (0.01 mm) poses of the actual POE model, calibrated from the nominal
    one with joints 3-6 helical (as the actual robot's)."""
    types = ("R", "R", "H", "H", "H", "H")
    nominal = load(str(POE_NOMINAL_FILE), types="".join(types)).model
    truth = load(str(POE_ACTUAL_FILE), types="".join(types)).model
    g = np.random.default_rng(2019)
    meas = simulate(truth, g.uniform(-math.pi, math.pi, (100, 6)), 0.01, rng=g)
    return calibrate(nominal, meas), g.uniform(-math.pi, math.pi, (200, 6))


@pytest.fixture(scope="module")
def ur5e_loop():
    """simulate --perturb 1e-3 --noise 1e-5 on the UR5e, then calibrate (as the CLI does, seed 0)."""
    src = load(str(ROBOTS / "ur5e.urdf"))
    g = np.random.default_rng(0)
    truth = perturb(src.model, 1e-3, g)
    q = poe.sample_configurations(src.model, 100, g, *src.limits)
    return calibrate(src.model, simulate(truth, q, 1e-5, None, g)), g.uniform(-math.pi, math.pi, (200, 6))


@pytest.mark.parametrize("loop", ["puma_loop", "ur5e_loop"])
def test_calibrated_hayati_table(loop, request):
    cal, Q = request.getfixturevalue(loop)
    L = poe.length_scale(cal.actual)
    t, hp = cal.hayati, cal.hayati_params
    # the table is the fitted robot: FK to 1e-12 of L at fresh configurations
    T, T_poe = hy.fk(t, Q), poe.fk(cal.actual, Q)
    assert np.linalg.norm(T[:, :3, 3] - T_poe[:, :3, 3], axis=-1).max() <= 1e-12 * L
    assert np.abs(T[:, :3, :3] - T_poe[:, :3, :3]).max() <= 1e-12
    # every hayati length stays at the robot's size; the standard table's d runs off at the parallel pairs
    lengths = [abs(v) for n, k, v in zip(hp.names, hp.kinds, hp.values) if k == "length"]
    assert max(lengths) <= L
    assert cal.tables["dh"]["worst_d"] > 2 * L and cal.tables["hayati"]["worst_d"] <= L
    assert len([n for n in cal.fragile if n.endswith(".d")]) >= 2
    # The nominal models' base -> joint 1 steps are coincident (and the UR5e's joint 6 -> tool): after the
    # fit their crossing points are a few 1e-4 L off the axis, where a polar angle was fragile (sigma / a).
    # The Cartesian (x, y) are as well determined as any other parameter: nothing is fragile, nothing unknown.
    short = [k for k in range(t.n + 1)
             if t.kinds[k] == hy.HAYATI_STEP and 0 < math.hypot(*t.step(k)[1][:2]) < 1e-2 * L]
    assert short[:1] == [0] and (loop == "puma_loop" or short[-1] == t.n), short
    assert hp.fragile == [] and not hp.unidentified
    assert set(hp.status) <= {"ok", "convention"}
    assert all(math.isfinite(s) for s, st in zip(hp.std, hp.status) if st != "convention")
    text = cal.to_text()
    assert "actual parallel-safe table (hayati" in text and "hayati parameter" in text
    assert f"worst |d| {cal.tables['hayati']['worst_d']:.6g}" in text
    d = json.loads(cal.to_json())
    assert [r["name"] for r in d["hayati"]] == list(hp.names) and d["hayati_fragile"] == []


def test_calibrated_tilted_ur5e_has_no_fragile_hayati_parameter():
    """Tilted base, tool 36 mm off joint 6: no coincident pair.  The polar step's tool angle had a
    lever arm of 0.036 m (1-sigma ~ sigma / a); the Cartesian step has none.  The D-H table's fragile
    parameters include d at the parallel pairs 2-3-4."""
    model = tilted_ur5e()
    g = np.random.default_rng(0)
    truth = perturb(model, 1e-3, g)
    q = poe.sample_configurations(model, 100, g)
    cal = calibrate(model, simulate(truth, q, 1e-5, None, g))
    assert cal.hayati_params.fragile == []
    assert {"shoulder_lift_joint.d", "elbow_joint.d"} <= set(cal.fragile)


def test_cli_calibrate_leaves_no_fragile_hayati_parameter(tmp_path):
    """The two cases of the calibration workflow, as a user runs them: the actual PUMA 560 (poses simulated
    from its POE model, 0.01 mm noise, fitted from the nominal with --helical) and a calibrated UR5e
    (perturb 1e-3, noise 1e-5).  The JSON report lists no fragile hayati parameter, and the hayati table
    written (read back) has the FK of the fitted POE model (--poe-output) to 1e-12 of L."""
    cases = [(["simulate", POE_ACTUAL_FILE, "--unit", "mm", "--perturb", "0", "--noise", "0.01"],
              ["calibrate", POE_NOMINAL_FILE, "--unit", "mm", "--helical"]),
             (["simulate", ROBOTS / "ur5e.urdf", "--perturb", "1e-3", "--noise", "1e-5"],
              ["calibrate", ROBOTS / "ur5e.urdf"])]
    for k, (sim, cal) in enumerate(cases):
        meas, table, fitted = (tmp_path / f"{k}{n}" for n in ("m.csv", "table.json", "poe.json"))
        assert cli_run(*sim, "-o", meas).returncode == 0
        r = cli_run(*cal, "--measurements", meas, "--convention", "hayati", "--format", "json", "-o", table,
                    "--poe-output", fitted)
        assert r.returncode == 0, r.stderr
        rep = json.loads(r.stdout)
        assert rep["hayati_fragile"] == [], rep["hayati_fragile"]
        assert rep["fragile"], "the standard D-H table of the same fit has fragile parameters"
        back, actual = load(str(table)), load(str(fitted)).model
        assert back.hayati is not None
        L = poe.length_scale(actual)
        Q = np.random.default_rng(k).uniform(-math.pi, math.pi, (100, actual.n))
        T, T_poe = hy.fk(back.hayati, Q), poe.fk(actual, Q)
        assert np.abs(T[:, :3, 3] - T_poe[:, :3, 3]).max() <= 1e-12 * L
        assert np.abs(T[:, :3, :3] - T_poe[:, :3, :3]).max() <= 1e-12


def test_cli_calibrate_rejects_unknown_convention(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["calibrate", str(ROBOTS / "ur5e.urdf"), "--measurements", "x.csv", "-o",
                  str(tmp_path / "o.json"), "--convention", "craig"])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert "invalid choice: 'craig'" in err and "'hayati'" in err


def test_cli_calibrate_writes_the_hayati_table(tmp_path, capsys):
    meas, out = tmp_path / "m.csv", tmp_path / "actual.json"
    assert cli.main(["simulate", str(ROBOTS / "ur5e.urdf"), "--perturb", "1e-3", "--noise", "1e-5",
                     "--samples", "40", "-o", str(meas)]) == 0
    assert cli.main(["calibrate", str(ROBOTS / "ur5e.urdf"), "--measurements", str(meas), "-o", str(out),
                     "--convention", "hayati"]) == 0
    d = json.loads(out.read_text())
    assert d["convention"] == "hayati"
    assert any("beta" in row and "x" in row and "y" in row and "theta" not in row for row in d["joints"])
    assert "actual parallel-safe table (hayati" in capsys.readouterr().out


def test_dh_sign_flip_turns_the_hayati_rows_after_it():
    """Measured from the nominal UR5e itself, joints 1 and 2 still intersect (a = 0 within noise): the D-H
    sign rule may pick (theta + pi, -alpha, -a), i.e. the same step followed by Rz(pi), and Rz(pi) carried
    through a Hayati step Tx(x) Ty(y) Rx(alpha) Ry(beta) gives Tx(-x) Ty(-y) Rx(-alpha) Ry(-beta) Rz(pi)
    (both identities by plain products here).  So the Hayati rows up to the next D-H row are flagged with
    the D-H step, and that row's theta."""
    from test_hayati import plain_step, rot

    g = np.random.default_rng(5)
    th, d, al, a, x, y, al2, be = g.uniform(-1, 1, 8)
    np.testing.assert_allclose(plain_step("dh", (th + math.pi, d, -al, -a)), plain_step("dh", (th, d, al, a)) @
                               rot("z", math.pi), atol=1e-14)
    np.testing.assert_allclose(rot("z", math.pi) @ plain_step("hayati", (x, y, al2, be)),
                               plain_step("hayati", (-x, -y, -al2, -be)) @ rot("z", math.pi), atol=1e-14)
    model = load(str(ROBOTS / "ur5e.urdf")).model
    cal = calibrate(model, simulate(model, g.uniform(-math.pi, math.pi, (40, 6)), 1e-5, None, g))
    t, hp = cal.hayati, cal.hayati_params
    assert t.kinds[1:5] == ("dh", "hayati", "hayati", "dh")
    flagged = set(hp.fragile)
    assert {"shoulder_pan_joint.theta", "shoulder_pan_joint.alpha", "wrist_1_joint.theta"} <= flagged
    assert {f"{r}.{p}" for r in ("shoulder_lift_joint", "elbow_joint") for p in ("x", "y", "alpha", "beta")} <= flagged
    assert "turns the frames after it by pi" in hp.notes["elbow_joint.beta"]
