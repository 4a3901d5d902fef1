"""calibrate judges its fit: exit 0 only when the fitted model explains the measurements.

Each case of a fit that converges but is wrong, through the command line, with its message: joint
values in degrees, a --fix-scale the data contradict, a revolute model of a helical robot, joints
that never move, outliers, a stated noise too small.  A failed fit still writes its outputs, and its
report (text and JSON) says FAILED; the way each message names (--angles deg, --helical, dropping
--fix-scale, --loss soft_l1) then passes.  The simulate -> calibrate loop runs consistently for each
target (simulate --fix-scale, --helical).
"""

from __future__ import annotations

import json
import math

import pytest

from conftest import ROBOTS, cli_run

UR5E = ROBOTS / "ur5e.urdf"


def simulate(tmp_path, robot=UR5E, *opts, name="m.csv", samples="40", noise="1e-5"):
    out = tmp_path / name
    r = cli_run("simulate", robot, "--perturb", "1e-3", "--noise", noise, "--samples", samples, "-o", out,
                "--truth", tmp_path / f"{name}.truth.json", "--force", *opts)
    assert r.returncode == 0, r.stderr
    return out


def calibrate(tmp_path, meas, *opts, robot=UR5E, out="a.json"):
    return cli_run("calibrate", robot, "--measurements", meas, "-o", tmp_path / out, "--force", *opts)


def failed(r, *words) -> str:
    """The run failed its verdict: exit 1, one stderr line naming the cause, the report marked FAILED."""
    lines = [ln for ln in r.stderr.splitlines() if ln.startswith("poe2dh: calibration failed: ")]
    assert r.returncode == 1 and len(lines) == 1, r.stderr
    assert "the fitted model does not explain the measurements; likely cause: " in lines[0]
    assert "verdict: FAILED, the model does not explain the measurements" in r.stdout
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


def passed(r) -> None:
    assert r.returncode == 0, r.stderr
    assert "verdict: OK, the model explains the measurements" in r.stdout and "calibration failed" not in r.stderr


def edit_rows(path, out, change):
    """The measurements file with each data row's cells changed by change(index, cells)."""
    lines, k = [], 0
    for line in path.read_text().splitlines():
        if line.startswith("#") or line.startswith("q1"):
            lines.append(line)
            continue
        cells = line.split(",")
        change(k, cells)
        lines.append(",".join(cells))
        k += 1
    out.write_text("\n".join(lines) + "\n")
    return out


def position_rms(report: str) -> float:
    return float(report.split("residuals after:  position RMS ")[1].split()[0])


def test_joint_values_in_degrees(tmp_path):
    meas = simulate(tmp_path)
    plain = tmp_path / "plain.csv"  # a file of joint values that does not state their unit
    plain.write_text(meas.read_text().replace("# angle_unit: rad\n", ""))

    def to_degrees(k, cells):
        cells[:6] = [repr(math.degrees(float(c))) for c in cells[:6]]
    deg = edit_rows(plain, tmp_path / "deg.csv", to_degrees)
    assert "angle_unit" not in deg.read_text()
    r = calibrate(tmp_path, deg, "--format", "json")  # the JSON report here, the text one in the other cases
    lines = [ln for ln in r.stderr.splitlines() if ln.startswith("poe2dh: calibration failed: ")]
    assert r.returncode == 1 and len(lines) == 1, r.stderr
    for words in ("joint values beyond the model's limits", "shoulder_pan_joint", "limits -6.283 .. 6.283",
                  "pass --angles deg"):
        assert words in lines[0], lines[0]
    doc = json.loads(r.stdout)
    assert doc["ok"] is False and doc["verdict"]["ok"] is False and "--angles deg" in doc["verdict"]["causes"][0]
    # before: exit 0 with a residual of tens of centimetres on a 0.85 m arm
    assert doc["residuals_after"]["position_rms"] > 0.1 and doc["verdict"]["statistic"] > doc["verdict"]["threshold"]
    assert json.loads((tmp_path / "a.json").read_text())["schema"] == "poe2dh/general-dh/v1", \
        "a failed fit still writes its table"
    # the way the message names, and the two ways the file can say it
    r = calibrate(tmp_path, deg, "--angles", "deg")
    passed(r)
    assert "read in degrees (--angles deg), converted to rad" in r.stdout and position_rms(r.stdout) < 1e-4
    stated = tmp_path / "stated.csv"
    stated.write_text("# angle_unit: deg\n" + deg.read_text())
    passed(calibrate(tmp_path, stated))
    header = tmp_path / "header.csv"
    header.write_text(deg.read_text().replace("q1,q2,q3,q4,q5,q6,", "q1 [deg],q2 [deg],q3 [deg],q4 [deg],q5 [deg],"
                                                                   "q6 [deg],"))
    r = calibrate(tmp_path, header, "--angles", "deg")
    passed(r)
    assert "(the file says so)" in r.stdout


def test_fix_scale_on_measurements_of_scaled_joints(tmp_path):
    meas = simulate(tmp_path)  # simulate perturbs every joint scale by default
    r = calibrate(tmp_path, meas, "--fix-scale")
    failed(r, "a scale signature", "--fix-scale contradicts the data", "drop --fix-scale")
    assert "scale test F = " in r.stdout
    passed(calibrate(tmp_path, meas))  # fitting the scales explains them
    # simulate --fix-scale: the robot calibrate --fix-scale fits, the same robot as the truth
    meas = simulate(tmp_path, UR5E, "--fix-scale", name="unit.csv")
    passed(calibrate(tmp_path, meas, "--fix-scale", out="unit.json"))
    r = cli_run("compare", tmp_path / "unit.csv.truth.json", tmp_path / "unit.json", "--tolerance", "1e-4")
    assert r.returncode == 0 and r.stdout.startswith("SAME"), r.stdout
    truth = json.loads((tmp_path / "unit.csv.truth.json").read_text())
    assert all(j["scale"] == 1.0 for j in truth["joints"])


def test_a_revolute_model_of_a_helical_robot(tmp_path):
    """The nominal PUMA (revolute) fitted to the actual one's poses (joints 3-6 helical), 0.01 mm noise."""
    meas = tmp_path / "actual.csv"
    r = cli_run("simulate", ROBOTS / "puma560_actual_poe.txt", "--perturb", "0", "--noise", "0.01", "--samples",
                "60", "--seed", "2", "-o", meas)
    assert r.returncode == 0, r.stderr
    nominal = ROBOTS / "puma560_nominal_poe.txt"
    r = calibrate(tmp_path, meas, robot=nominal)
    failed(r, "a helical signature", "calibrate with --helical")
    assert position_rms(r.stdout) > 1.0  # mm: 100 times the noise, reported as success before
    r = calibrate(tmp_path, meas, "--helical", robot=nominal)
    passed(r)
    assert position_rms(r.stdout) < 0.03
    # simulate --helical: the truth has a pitch on every revolute joint
    meas = simulate(tmp_path, ROBOTS / "scara.urdf", "--helical", name="h.csv")
    assert any(j["type"] == "helical" for j in json.loads((tmp_path / "h.csv.truth.json").read_text())["joints"])
    failed(calibrate(tmp_path, meas, robot=ROBOTS / "scara.urdf"), "calibrate with --helical")
    passed(calibrate(tmp_path, meas, "--helical", robot=ROBOTS / "scara.urdf"))


def test_joints_that_never_move(tmp_path):
    meas = simulate(tmp_path)

    def freeze(k, cells):
        cells[1:6] = ["0.3"] * 5  # only q1 recorded as moving; the poses are of every joint moving
    still = edit_rows(meas, tmp_path / "still.csv", freeze)
    r = calibrate(tmp_path, still)
    failed(r, "joints that never move", "q2 (shoulder_lift_joint)", "q6 (wrist_3_joint)", "measure with every joint")
    assert "converged" in r.stdout and position_rms(r.stdout) > 0.1  # a confident table before


def test_outliers(tmp_path):
    meas = simulate(tmp_path, samples="60")

    def spoil(k, cells):
        if k in (6, 39):  # two poses 5 cm off along x
            cells[6] = repr(float(cells[6]) + 0.05)
    bad = edit_rows(meas, tmp_path / "bad.csv", spoil)
    r = calibrate(tmp_path, bad)
    failed(r, "outliers: 2 pose(s)", "measurement rows 7, 40", "--loss soft_l1")
    r = calibrate(tmp_path, bad, "--loss", "soft_l1")
    passed(r)
    assert "measurement rows 7, 40" in r.stdout


def test_a_stated_noise(tmp_path):
    meas = simulate(tmp_path, noise="1e-5", samples="24")
    r = calibrate(tmp_path, meas, "--noise", "1e-5")
    passed(r)
    assert "chi-square of the residual over the stated noise (1e-05 m per axis" in r.stdout
    r = calibrate(tmp_path, meas, "--noise", "2e-6")
    failed(r, "the stated noise is too small", "times the stated --noise 2e-06")
    r = calibrate(tmp_path, meas, "--rotation-noise", "1e-5")
    assert r.returncode == 2 and "--rotation-noise needs --noise" in r.stderr
    # the report's JSON carries the rule and its numbers
    doc = json.loads(calibrate(tmp_path, meas, "--noise", "1e-5", "--format", "json").stdout)
    v = doc["verdict"]
    assert doc["ok"] and v["noise_stated"] and v["statistic"] <= v["threshold"] and v["dof"] == 24 * 6 - 36


@pytest.mark.parametrize("robot", ["scara.urdf", "stanford_arm.urdf", "puma560_nominal_poe.txt"])
def test_the_simulate_calibrate_loop_passes_for_each_target(robot, tmp_path):
    src = ROBOTS / robot
    for sim, cal in (((), ()), (("--fix-scale",), ("--fix-scale",)), (("--helical",), ("--helical",)),
                     (("--position-only",), ())):
        meas = simulate(tmp_path, src, *sim, samples="30")
        passed(calibrate(tmp_path, meas, *cal, robot=src))
