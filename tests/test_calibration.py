"""POE calibration (the seed's Inferences): simulated poses -> actual POE -> actual D-H.

The truths are independent of the code under test: SPEC section 5's
POE_actual and its D-H table (typed in by hand in test_golden), or a random
perturbation whose forward kinematics (poe.fk) is the reference.  "Noise
level": the simulated noise is sigma per axis; a least-squares fit of p
parameters to N poses predicts a 3-D position with an RMS error of at most
sigma sqrt(p / N) (:func:`predicted_rms`); held-out errors are checked
against 1.5 times that (RMS) and against 2 sigma (max).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import ROBOTS
from poe2dh import cli
from poe2dh.core import lie, poe
from poe2dh.core import dh as dhmod
from poe2dh.calibration.measurements import (Measurements, matrix_to_quaternion, measurements_csv,
    parse_measurements, perturb, quaternion_to_matrix, read_measurements, simulate)
from poe2dh.calibration.fit import calibrate
from poe2dh.calibration.solve import residual
from poe2dh.calibration.uncertainty import residual_jacobian
from poe2dh.errors import InputError
from poe2dh.calibration.jacobians import chart_point, poe_chart, poe_fk_jacobian
from poe2dh.core.poe import sample_configurations
from poe2dh.formats.dh_json import from_dict
from poe2dh.formats.urdf.reader import load_chain

from test_golden import DH_ACTUAL, PITCH_ACTUAL, POE_ACTUAL, POE_NOMINAL, SCALE_ACTUAL, split

NAMES = tuple(f"j{i + 1}" for i in range(6))
TYPES = ("R", "R", "H", "H", "H", "H")  # the actual robot's types (SPEC section 5)
NOISE = 0.01  # mm per axis; rotation noise NOISE / L rad per axis (simulate's default)


def puma(P, types=TYPES):
    tw, M = split(P)
    return poe.POEModel(tw, M, types, NAMES, length_unit="mm")


def fk_error(a, b, Q):
    """(max position difference, max rotation difference in rad) of two POE models at Q."""
    dp, dr = fk_differences(a, b, Q)
    return float(dp.max()), float(dr.max())


def fk_differences(a, b, Q):
    """Per-configuration position and rotation (rad) differences of two POE models at Q."""
    Ta, Tb = poe.fk(a, Q), poe.fk(b, Q)
    dp = np.linalg.norm(Ta[:, :3, 3] - Tb[:, :3, 3], axis=1)
    dr = np.linalg.norm(lie.log3(np.swapaxes(Tb[:, :3, :3], 1, 2) @ Ta[:, :3, :3]), axis=1)
    return dp, dr


def predicted_rms(sigma, parameters, poses):
    """Bound on the RMS 3-D prediction error of a least-squares fit, per-axis noise sigma: sigma sqrt(p / N).

    The fitted poses' mean squared error is sigma^2 times the leverage of their position rows over N;
    all rows' leverages sum to p, so the position rows' to at most p.
    """
    return sigma * math.sqrt(parameters / poses)


def assert_noise_level(cal, truth, Q, sigma):
    """Held-out FK of the calibrated model vs the truth: RMS within 1.5x the prediction, max within 2 sigma."""
    L = poe.length_scale(truth)
    dp, dr = fk_differences(cal.actual, truth, Q)
    p = len(cal.names) - len(cal.held)
    assert math.sqrt(np.mean(dp**2)) <= 1.5 * predicted_rms(sigma, p, cal.samples), dp
    assert dp.max() <= 2 * sigma
    if not cal.position_only:
        assert math.sqrt(np.mean(dr**2)) <= 1.5 * predicted_rms(sigma / L, p, cal.samples)
        assert dr.max() <= 2 * sigma / L
    return dp, dr


@pytest.fixture(scope="module")
def seed_loop():
    """SPEC section 5: POE_nominal (joints 3-6 declared H, as the actual robot's) -> 100 noisy poses of POE_actual."""
    nominal, truth = puma(POE_NOMINAL), puma(POE_ACTUAL)
    g = np.random.default_rng(2019)
    Q = g.uniform(-math.pi, math.pi, (100, 6))
    meas = simulate(truth, Q, NOISE, rng=g)
    return nominal, truth, meas, calibrate(nominal, meas), g.uniform(-math.pi, math.pi, (100, 6))


class TestQuaternions:
    def test_against_axis_angle(self):
        g = np.random.default_rng(0)
        u = g.standard_normal((50, 3))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        t = g.uniform(0, math.pi, 50)
        t[:3] = [0.0, math.pi, math.pi - 1e-9]
        q = np.column_stack([np.cos(t / 2), np.sin(t / 2)[:, None] * u])
        R = lie.exp3(t[:, None] * u)
        np.testing.assert_allclose(quaternion_to_matrix(q), R, atol=1e-15)
        back = matrix_to_quaternion(R)
        # q and -q are the same rotation; ours has w >= 0
        np.testing.assert_allclose(np.abs(np.sum(back * q, axis=1)), 1.0, atol=1e-12)
        assert np.all(back[:, 0] >= 0)


class TestMeasurementsFile:
    def meas(self, position_only=False):
        g = np.random.default_rng(1)
        model = puma(POE_NOMINAL, ("R",) * 6)
        return simulate(model, g.uniform(-3, 3, (5, 6)), 0.1, rng=g, position_only=position_only)

    @pytest.mark.parametrize("position_only", [False, True])
    def test_round_trip(self, position_only):
        m = self.meas(position_only)
        back = parse_measurements(measurements_csv(m, "a comment"), "m.csv", 6)
        np.testing.assert_array_equal(back.q, m.q)
        np.testing.assert_array_equal(back.p, m.p)
        assert back.length_unit == "mm" and back.position_only == position_only
        if not position_only:
            np.testing.assert_allclose(back.R, m.R, atol=1e-15)

    def test_header_units_and_order(self):
        text = "x [mm],y [mm],z [mm],q2,q1\n1,2,3,0.5,0.25\n"
        m = parse_measurements(text, "m.csv", 2)
        assert m.length_unit == "mm" and m.position_only
        np.testing.assert_array_equal(m.q, [[0.25, 0.5]])
        np.testing.assert_array_equal(m.p, [[1, 2, 3]])

    @pytest.mark.parametrize("text, message", [
        ("q1,x,y,z\n1,2,3,4\n", "missing column 'q2'"),
        ("q1,q2,q3,x,y,z\n1,2,3,4,5,6\n", "column 'q3', but the model has 2 joints"),
        ("q1,q2,x,y,z,t\n1,2,3,4,5,6\n", "unknown column 't'"),
        ("q1,q2,x,y,z\n1,2,3,4\n", "m.csv:2: 4 fields, the header has 5"),
        ("q1,q2,x,y,z\n1,2,3,four,5\n", "m.csv:2: column 'y': not a number: 'four'"),
        ("q1,q2,x,y,z\n1,2,3,nan,5\n", "m.csv:2: column 'y': not a number: 'nan'"),
        ("q1,q2,x,y,z,qw,qx,qy,qz\n1,2,3,4,5,1,0.1,0,0\n", "m.csv:2: quaternion (qw, qx, qy, qz) has norm"),
        ("q1,q2,x,y,z,qw,qx\n1,2,3,4,5,1,0\n", "quaternion needs all of qw, qx, qy, qz"),
        ("# length_unit: m\nq1,q2,x [mm],y [mm],z [mm]\n1,2,3,4,5\n", "length unit 'mm' contradicts 'm'"),
        ("# only comments\n", "no header row"),
        ("q1,q2,x,y,z\n", "no measurement rows"),
    ])
    def test_errors(self, text, message):
        with pytest.raises(InputError) as e:
            parse_measurements(text, "m.csv", 2)
        assert message in str(e.value) and "\n" not in str(e.value)

    def test_unit_mismatch_with_model_is_converted(self):
        # Lengths in another known unit are converted (tests/test_units_limits.py checks the fit); an
        # unknown one is refused, naming the file.
        m = Measurements(np.zeros((40, 6)), np.zeros((40, 3)), None, "ell", "m.csv")
        with pytest.raises(InputError, match="m.csv: unknown length unit 'ell'"):
            calibrate(puma(POE_NOMINAL), m)


@pytest.mark.parametrize("position_only", [False, True])
def test_residual_jacobian_against_finite_differences(position_only):
    """The residual's analytic Jacobian (incl. Jr^-1 of the rotation error) vs central differences."""
    truth, nominal = puma(POE_ACTUAL), puma(POE_NOMINAL)
    g = np.random.default_rng(3)
    Q = g.uniform(-3, 3, (8, 6))
    meas = simulate(truth, Q, 0.0, rng=g, position_only=position_only)
    chart = poe_chart(nominal)
    x = 0.05 * g.standard_normal(chart.size)  # residuals far from 0: the Jr^-1 factor matters
    T, J = poe_fk_jacobian(chart, Q, x)
    A = residual_jacobian(T, J, meas, 200.0, position_only)
    for k in range(chart.size):
        e = np.zeros(chart.size)
        e[k] = 1e-6
        rp = residual(poe.fk(chart_point(chart, x + e), Q), meas, 200.0, position_only)
        rm = residual(poe.fk(chart_point(chart, x - e), Q), meas, 200.0, position_only)
        np.testing.assert_allclose(A[:, k], (rp - rm) / 2e-6, atol=1e-5 * np.abs(A).max(), err_msg=chart.names[k])


class TestSeedLoop:
    """nominal POE -> calibration -> actual POE -> actual D-H, against SPEC section 5's actual robot."""

    def test_converges_to_noise_level(self, seed_loop):
        nominal, truth, meas, cal, Qh = seed_loop
        assert cal.converged and cal.iterations <= 20
        assert cal.held == ()
        # 3 axes of N(0, NOISE^2): RMS distance NOISE sqrt(3); the fit absorbs a few percent (40 of 600 dof)
        assert 0.8 * NOISE * math.sqrt(3) <= cal.after.position_rms <= 1.1 * NOISE * math.sqrt(3)
        assert cal.before.position_rms > 1000 * cal.after.position_rms
        assert 0.8 * NOISE <= cal.sigma <= 1.2 * NOISE

    def test_recovers_truth_fk_on_held_out_configurations(self, seed_loop):
        nominal, truth, meas, cal, Qh = seed_loop
        assert_noise_level(cal, truth, Qh, NOISE)
        assert fk_error(nominal, truth, Qh)[0] > 10.0  # the nominal model is mm off: the test can fail
        # the D-H table of the calibrated robot has the same FK
        Td, Tt = dhmod.fk(cal.dh, Qh), poe.fk(truth, Qh)
        assert np.linalg.norm(Td[:, :3, 3] - Tt[:, :3, 3], axis=1).max() <= 2 * NOISE

    def test_dh_table_matches_spec(self, seed_loop):
        """Compare with SPEC section 5's actual table, parameter by parameter.

        Well-conditioned parameters (status ok): within 6 sigma of SPEC's value, and sigma itself at the
        noise level (lengths <= 3 NOISE, angles <= 3 NOISE / L).  Fragile ones are treated separately:
        their sigma is whatever the conversion makes it, so they are compared within 6 of their own sigma
        only, after mapping to SPEC's branch where SPEC's a = 0 (an intersecting step: the data pick the
        sign of a small a, so (theta, alpha) may come out as (theta + pi, -alpha), next theta + pi, the
        same frames); the FK test above checks them all together.  The SPEC's ill-conditioned pair,
        joints 2-3 (d ~ -+560 mm), must be flagged, and nothing outside the near-parallel steps may be.
        """
        _, truth, _, cal, _ = seed_loop
        L = poe.length_scale(truth)
        spec = {}
        for row, vals in zip(["base", *NAMES, "tool"], DH_ACTUAL):
            for par, v in zip(("theta", "d", "alpha", "a"), vals):
                spec[f"{row}.{par}"] = v
        for i, name in enumerate(NAMES):
            spec[f"{name}.scale"] = SCALE_ACTUAL[i]
            if TYPES[i] == "H":
                spec[f"{name}.pitch"] = PITCH_ACTUAL[i]
        got = dict(zip(cal.dh_names, cal.dh_values))
        std = dict(zip(cal.dh_names, cal.dh_std))
        status = dict(zip(cal.dh_names, cal.dh_status))
        assert set(got) == set(spec)
        rows = ["base", *NAMES]
        for k, row in enumerate(rows[:-1]):
            if DH_ACTUAL[k][3] == 0 and abs(_wrap(got[f"{row}.theta"] - spec[f"{row}.theta"])) > math.pi / 2:
                got[f"{row}.theta"] += math.pi
                got[f"{row}.alpha"] *= -1
                got[f"{rows[k + 1]}.theta"] += math.pi
        ok = [n for n in spec if status[n] == "ok"]
        fragile = [n for n in spec if status[n] == "fragile"]
        assert set(ok) | set(fragile) == set(spec)  # no parameter unidentified, no P-joint convention
        assert {"j2.d", "j3.d"} <= set(fragile)
        assert {"base.theta", "base.alpha", "j1.theta"} <= set(fragile)  # SPEC's base a = 0
        # Fragile can only be what SPEC's geometry makes ill-conditioned: theta and d of the rows on
        # either side of a near-parallel step (|sin alpha| < 0.2: base -> j1, j2 -> j3, j6 -> tool),
        # and the base's alpha (its a = 0 branch).
        near = [k for k, vals in enumerate(DH_ACTUAL[:-1]) if abs(math.sin(vals[2])) < 0.2]
        assert near == [0, 2, 6]
        rows_t = ["base", *NAMES, "tool"]
        candidates = {f"{rows_t[k + j]}.{p}" for k in near for j in (0, 1) for p in ("theta", "d")} | {"base.alpha"}
        assert set(fragile) <= candidates, set(fragile) - candidates
        for n in ok + fragile:
            diff = _wrap(got[n] - spec[n]) if n.endswith(("theta", "alpha")) else got[n] - spec[n]
            assert abs(diff) <= 6 * std[n] + 1e-9 * max(1.0, abs(spec[n])), (n, got[n], spec[n], std[n])
        for n in ok:
            cap = 3 * NOISE if n.endswith((".d", ".a", ".pitch")) else 3 * NOISE / L
            assert std[n] <= cap, (n, std[n])

    def test_report(self, seed_loop):
        cal = seed_loop[3]
        text = cal.to_text()
        assert "converged after" in text and "residuals before" in text and "residuals after" in text
        assert "fragile D-H parameters" in text and "j2.d" in text
        d = cal.to_dict()
        assert d["converged"] and d["iterations"] == cal.iterations
        assert {c["name"] for c in d["corrections"]} == set(cal.names)


def _wrap(x):
    return math.remainder(x, 2 * math.pi)


def test_position_only():
    """Positions only: the tool's orientation is invisible, the rest is recovered.

    The nominal PUMA's tool point lies on axes 4 and 6 (a spherical wrist), so at the nominal model the
    wrist axes' tilts are invisible too; at the actual robot (points a millimetre off) they are not:
    the calibration re-ranks at its solution and frees them.
    """
    nominal, truth = puma(POE_NOMINAL), puma(POE_ACTUAL)
    g = np.random.default_rng(7)
    meas = simulate(truth, g.uniform(-math.pi, math.pi, (100, 6)), NOISE, rng=g, position_only=True)
    assert meas.position_only
    cal = calibrate(nominal, meas)
    assert cal.converged and cal.position_only
    assert cal.held == ("tool.rx", "tool.ry", "tool.rz")
    assert cal.after.rotation_rms is None
    assert_noise_level(cal, truth, g.uniform(-math.pi, math.pi, (100, 6)), NOISE)
    assert "tool.theta" in cal.unidentified
    # the same measurements with quaternions and --position-only ignore the rotations
    full = simulate(truth, meas.q, NOISE, rng=g)
    assert calibrate(nominal, full, position_only=True).held == ("tool.rx", "tool.ry", "tool.rz")


def robot_loop(path, noise_rel=1e-5, perturb_sigma=1e-2, samples=150, seed=0, **kw):
    chain = load_chain(str(path))
    g = np.random.default_rng(seed)
    truth = perturb(chain.model, perturb_sigma, g)
    Q = sample_configurations(chain.model, samples, g, chain.lower, chain.upper)
    L = poe.length_scale(chain.model)
    cal = calibrate(chain.model, simulate(truth, Q, noise_rel * L, rng=g), **kw)
    Qh = sample_configurations(chain.model, 100, g, chain.lower, chain.upper)
    return chain, truth, cal, Qh, fk_error(chain.model, truth, Qh)[0], noise_rel * L


def test_prismatic_and_helical_chain():
    """screw_chain.urdf (R, H, R, P): scales, pitch and the P direction are recovered with the rest."""
    chain, truth, cal, Qh, dp0, noise = robot_loop(ROBOTS / "screw_chain.urdf")
    assert cal.converged and cal.held == ()
    assert_noise_level(cal, truth, Qh, noise)
    assert dp0 > 100 * noise
    _, s_true, h_true = poe.normalised(truth)
    _, s_cal, h_cal = poe.normalised(cal.actual)
    i = cal.names.index("joint2.pitch")
    assert abs(h_cal[1] - h_true[1]) <= 6 * cal.std[i]
    for j in range(4):
        k = cal.names.index(f"{chain.model.names[j]}.scale")
        assert abs(s_cal[j] - s_true[j]) <= 6 * cal.std[k]
    assert "convention" in cal.dh_status  # the step into the P joint has d = a = 0 by SPEC's rule


def test_bundled_urdf_robot():
    """The Stanford arm (RRPRRR, metres), from its URDF, with joint limits for the poses."""
    chain, truth, cal, Qh, dp0, noise = robot_loop(ROBOTS / "stanford_arm.urdf", seed=4)
    assert cal.converged and cal.held == ()
    assert_noise_level(cal, truth, Qh, noise)
    assert dp0 > 100 * noise
    assert cal.dh.names == chain.model.names and cal.dh.length_unit == "m"


def test_helical_option_and_finite_differences():
    """--helical identifies a pitch per revolute joint; a finite-difference Jacobian reaches the same fit."""
    path = ROBOTS / "ur5e.urdf"
    chain, truth, cal, Qh, _, noise = robot_loop(path, samples=80, seed=2, helical=True)
    assert set(cal.actual.types) == {"H"} and cal.converged
    assert_noise_level(cal, truth, Qh, noise)
    _, _, fd, *_ = robot_loop(path, samples=80, seed=2, helical=True, jacobian="finite-difference")
    assert fd.converged
    np.testing.assert_allclose(fd.corrections, cal.corrections, atol=1e-6 * np.abs(cal.corrections).max())


def test_cli_round_trip(tmp_path, capsys):
    """simulate -> calibrate through the CLI: the written D-H table has the truth's FK to noise level."""
    src = ROBOTS / "puma560_nominal_poe.txt"
    meas, truth, actual, poe_out = (str(tmp_path / f) for f in ("m.csv", "truth.json", "actual.json", "a.json"))
    assert cli.main(["simulate", str(src), "--perturb", "0.005", "--noise", "0.01", "--samples", "80",
                     "-o", meas, "--truth", truth, "--seed", "5"]) == 0
    assert read_measurements(meas, 6).length_unit == "mm"
    assert cli.main(["calibrate", str(src), "--measurements", meas, "-o", actual, "--poe-output", poe_out]) == 0
    out = capsys.readouterr().out
    assert "converged" in out
    import json

    t_truth = from_dict(json.load(open(truth)), truth)
    t_actual = from_dict(json.load(open(actual)), actual)
    Q = np.random.default_rng(0).uniform(-3, 3, (100, 6))
    dp = np.linalg.norm(dhmod.fk(t_truth, Q)[:, :3, 3] - dhmod.fk(t_actual, Q)[:, :3, 3], axis=1).max()
    assert dp <= 0.01
    assert json.load(open(poe_out))["schema"] == "poe2dh/poe/v1"
    # exists without --force: refused, one line, exit 2
    assert cli.main(["calibrate", str(src), "--measurements", meas, "-o", actual]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_cli_bad_measurements(tmp_path, capsys):
    bad = tmp_path / "m.csv"
    bad.write_text("q1,q2,q3,q4,q5,x,y,z\n" + "0,0,0,0,0,1,2,3\n" * 40)
    code = cli.main(["calibrate", str(ROBOTS / "puma560_nominal_poe.txt"), "--measurements", str(bad),
                     "-o", str(tmp_path / "out.json")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "missing column 'q6'" in err
    assert not (tmp_path / "out.json").exists()


def test_too_few_poses_and_bad_options():
    nominal = puma(POE_NOMINAL)
    g = np.random.default_rng(0)
    few = simulate(nominal, g.uniform(-3, 3, (6, 6)), 0.01, rng=g)  # 36 equations, 40 parameters
    with pytest.raises(InputError, match="6 poses give 36 equations for 40 parameters; need at least 7 poses"):
        calibrate(nominal, few)
    enough = simulate(nominal, g.uniform(-3, 3, (20, 6)), 0.01, rng=g)
    with pytest.raises(InputError, match="--rotation-weight must be a positive number"):
        calibrate(nominal, enough, rotation_weight=-1.0)
    with pytest.raises(InputError, match="--perturb must be a non-negative number"):
        perturb(nominal, -0.1, g)
    with pytest.raises(InputError, match="--noise must be a non-negative number"):
        simulate(nominal, enough.q, -1.0, rng=g)


def test_cli_position_only_simulation(tmp_path, capsys):
    src = ROBOTS / "scara.urdf"
    meas = str(tmp_path / "m.csv")
    assert cli.main(["simulate", str(src), "--perturb", "0.002", "--noise", "1e-5", "--samples", "60",
                     "--position-only", "-o", meas]) == 0
    m = read_measurements(meas, 4)
    assert m.position_only and m.length_unit == "m"
    assert cli.main(["calibrate", str(src), "--measurements", meas, "-o", str(tmp_path / "a.json"),
                     "--format", "json"]) == 0
    import json

    d = json.loads(capsys.readouterr().out)
    assert d["position_only"] and d["converged"]
    assert {"tool.rx", "tool.ry", "tool.rz"} <= {c["name"] for c in d["corrections"] if c["held"]}
