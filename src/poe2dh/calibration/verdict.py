"""Does the calibrated model explain the measurements?  The verdict after a fit, and the likely cause when not.

A fit always converges to something; it explains the data when what it leaves is measurement noise.

* **Noise stated** (``--noise SIGMA``, position std per axis; ``--rotation-noise``, default SIGMA / L):
  each residual component divided by its noise, the sum of squares is chi-square with m - p degrees
  of freedom (m equations, p identified parameters) when the model is right.  The fit fails above
  the chi-square quantile 1 - SIGNIFICANCE.
* **Noise not stated**: the noise is estimated from the residual, per degree of freedom, and two
  things are tested (the structure test also names the cause when a stated noise fails).  (1) Structure: would the parameters the model holds fixed -- a pitch per
  revolute joint, the joint scales under ``--fix-scale`` -- explain part of the residual?  The
  residual's reduction by those extra Jacobian columns at the solution (first order, the score
  test) is F-distributed with (k, m - p - k) degrees of freedom under a right model; the fit fails
  above the F quantile 1 - SIGNIFICANCE.  (2) Size: a noise estimate above NOISE_CEILING x the reach
  is no measurement noise (the joint values and poses do not belong together); state a larger
  noise with --noise if it really is one.
* Either way the noise is at least NOISE_FLOOR x the reach: below it the residual is the solver's
  convergence, not the measurements.
* Outliers: under Gaussian noise a pose's squared residual over the robust (median absolute
  deviation) sigma is chi-square with 3 degrees of freedom; beyond its 1 - SIGNIFICANCE / N
  quantile (a Bonferroni bound over the N poses) a pose is an outlier.  Without a stated noise, a
  least-squares fit pulled by a few such poses (at most a tenth of them) does not explain the data
  either (``--loss``); with one, chi-square judges and the outliers are named as the cause.

The causes named when a fit fails are read from the data: joint values beyond the model's limits
(degrees read as radians), joints that never move, a structure signature, outliers.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
import math

import numpy as np

from poe2dh.calibration.jacobians import PITCH, SCALE, poe_chart, poe_fk_jacobian, unit_scales
from poe2dh.calibration.measurements import Measurements
from poe2dh.calibration.uncertainty import residual_jacobian
from poe2dh.core.joints import HELICAL, PRISMATIC, REVOLUTE
from poe2dh.core.poe import POEModel

__all__ = ["Verdict", "judge", "SIGNIFICANCE", "NOISE_FLOOR", "NOISE_CEILING"]

#: Probability that a right model with the stated (or estimated) noise is called failed, per test.
SIGNIFICANCE = 1e-4

#: Noise below this times the reach is taken as this (the solver converges to ~1e-12 of it).
NOISE_FLOOR = 1e-10

#: A noise estimate above this times the reach is not measurement noise (unless stated with --noise).
NOISE_CEILING = 1e-2

#: A joint whose values span less than this (rad, or times the reach for prismatic joints) never moves.
STILL = 1e-9


@dataclass
class Verdict:
    """The verdict of a calibration: explained or not, the test that decided, and the causes the data show."""

    ok: bool
    rule: str  # the test, in one line, with its numbers
    noise: float  # position noise per axis used (length): stated, or estimated
    noise_stated: bool
    dof: int
    statistic: float
    threshold: float
    causes: list = field(default_factory=list)  # one line each: what the data show, and how to go on
    structure: dict = field(default_factory=dict)  # per extension ("pitch", "scale"): F, its threshold, share explained
    outliers: list = field(default_factory=list)  # measurement rows (1-based) beyond the outlier bound

    def to_dict(self) -> dict:
        return {"ok": self.ok, "rule": self.rule, "noise": self.noise, "noise_stated": self.noise_stated,
                "dof": self.dof, "statistic": self.statistic, "threshold": self.threshold, "causes": self.causes,
                "structure": self.structure, "outliers": self.outliers}

    def lines(self) -> list[str]:
        head = "verdict: OK, the model explains the measurements" if self.ok else \
            "verdict: FAILED, the model does not explain the measurements"
        return [head, f"  rule: {self.rule}"] + [f"  likely cause: {c}" for c in self.causes]


def _chi2(p: float, k: int) -> float:
    from scipy.stats import chi2

    return float(chi2.isf(p, k))


def _f(p: float, k1: int, k2: int) -> float:
    from scipy.stats import f

    return float(f.isf(p, k1, k2))


def _basis(A: np.ndarray) -> np.ndarray:
    """Orthonormal basis of A's column space (numerical rank as in identifiability: max(shape) eps s_max)."""
    if A.shape[1] == 0:
        return A
    U, s, _ = np.linalg.svd(A, full_matrices=False)
    tol = max(A.shape) * np.finfo(float).eps * (float(s[0]) if s.size else 0.0)
    return U[:, s > tol]


def _explained(r: np.ndarray, base: np.ndarray, extra: np.ndarray) -> tuple[float, int]:
    """(squared norm of r in span(base, extra) beyond span(base), the dimension that adds)."""
    B = _basis(base)
    E = extra - B @ (B.T @ extra)
    Q = _basis(E) if E.size else E
    if Q.shape[1] == 0:
        return 0.0, 0
    return float(np.sum((Q.T @ r) ** 2)), Q.shape[1]


def _extended(actual: POEModel, helical: bool, fix_scale: bool):
    """The chart at the fitted model with every coordinate the fit held by choice freed (pitch, scale)."""
    types = actual.types if helical else tuple(HELICAL if t == REVOLUTE else t for t in actual.types)
    chart = poe_chart(replace(actual, types=types), pitch=True, scale=True)
    groups = {}
    if not helical and REVOLUTE in actual.types:
        revolute = {actual.names[i] for i, t in enumerate(actual.types) if t == REVOLUTE}
        groups["pitch"] = [j for j, (nm, k) in enumerate(zip(chart.names, chart.kinds))
                           if k == PITCH and nm.rsplit(".", 1)[0] in revolute]
    if fix_scale:
        groups["scale"] = [j for j, k in enumerate(chart.kinds) if k == SCALE]
    return chart, groups


def judge(actual: POEModel, meas: Measurements, r: np.ndarray, free_count: int, weight: float,
          position_only: bool, L: float, helical: bool, fix_scale: bool, noise: float | None = None,
          rotation_noise: float | None = None, lower=None, upper=None, loss: str = "linear",
          robust_outliers=(), angles_stated: bool = False, row_numbers=None) -> Verdict:
    """The verdict on a fit (see the module docstring).

    r: the fit's residual at ``actual`` (length units, rotation rows times ``weight``; as the fit's
    ``solve.residual``), over the fitted poses; free_count: the number of parameters identified.
    lower/upper: the nominal model's joint limits (None, or NaN per joint: none stated).  robust_outliers:
    the fitted poses (0-based) a robust loss already treats as outliers, left out of the tests.
    row_numbers: each fitted pose's row number in the measurements (default 1..N), for the report.
    """
    N, k = len(meas), 3 if position_only else 6
    u = f" {actual.length_unit}" if actual.length_unit else ""
    floor = NOISE_FLOOR * L
    keep = np.ones(N, dtype=bool)
    keep[list(robust_outliers)] = False
    row_numbers = np.arange(1, N + 1) if row_numbers is None else np.asarray(row_numbers)
    rows = np.repeat(keep, k)
    # Row weights: each equation over its noise (stated), or over L (estimated: the fit's own weighting).
    if noise is not None:
        sp = max(float(noise), floor)
        sr = max(float(rotation_noise) if rotation_noise is not None else sp / L, NOISE_FLOOR)
        per_pose = np.full(k, 1.0 / sp) if position_only else np.r_[np.full(3, 1.0 / (weight * sr)),
                                                                    np.full(3, 1.0 / sp)]
    else:
        per_pose = np.full(k, 1.0 / L)
    wt = np.tile(per_pose, N)[rows]
    rw = r[rows] * wt
    dof = max(rw.size - free_count, 1)
    chart, groups = _extended(actual, helical, fix_scale)
    T, J = poe_fk_jacobian(chart, meas.q)
    A = residual_jacobian(T, J, meas, weight, position_only) * unit_scales(chart.kinds, L)
    A = A[rows] * wt[:, None]
    extension = sorted({j for g in groups.values() for j in g})
    fitted = np.array([j for j in range(chart.size) if j not in extension], dtype=int)
    base = A[:, fitted]
    rss = float(rw @ rw)
    structure, signatures = {}, []
    for name, cols in groups.items():
        # F: the reduction per extra column over the residual per remaining degree of freedom (scale-free,
        # so it does not depend on the stated noise being right)
        d, kk = _explained(rw, base, A[:, cols])
        if kk == 0:
            continue
        rest_dof = max(dof - kk, 1)
        rest = max(rss - d, (NOISE_FLOOR * float(np.max(wt)) * L) ** 2 * rest_dof)
        stat, thr = (d / kk) / (rest / rest_dof), _f(SIGNIFICANCE, kk, rest_dof)
        structure[name] = {"F": stat, "threshold": thr, "dof": kk, "explained": d / rss if rss > 0 else 0.0}
        if stat > thr:
            signatures.append(name)
    tests = "".join(f"; {g} test F = {structure[g]['F']:.4g} (quantile {1 - SIGNIFICANCE:g}: "
                    f"{structure[g]['threshold']:.4g})" for g in structure)
    # the residual's own noise per equation (length), the share an extension explains taken out
    explained = max((structure[g]["explained"] * rss for g in signatures), default=0.0)
    extra = sum(structure[g]["dof"] for g in signatures)
    estimate = math.sqrt(max(rss - explained, 0.0) / max(dof - extra, 1)) * (L if noise is None else sp)
    if noise is not None:
        stat, thr = rss, _chi2(SIGNIFICANCE, dof)
        sigma = sp
        ok = stat <= thr  # the stated noise is the criterion; a signature only names the cause
        rule = (f"chi-square of the residual over the stated noise ({sp:.3g}{u} per axis"
                + ("" if position_only else f", {sr:.3g} rad") + f"): {stat:.4g} on {dof} degrees of freedom, "
                f"quantile {1 - SIGNIFICANCE:g} {thr:.4g}" + tests)
    else:
        sigma = max(estimate, floor)
        stat, thr = sigma / L, NOISE_CEILING
        ok = not signatures and stat <= thr
        rule = (f"noise estimated from the residual ({dof} degrees of freedom): {sigma:.3g}{u} per equation, "
                f"{stat:.3g} of the reach (at most {NOISE_CEILING:g} for a measurement)" + tests)
    outliers = [] if loss != "linear" else [int(row_numbers[i]) for i in _outliers(r, meas, k, keep)]
    if outliers and noise is None:  # least squares pulled by a few poses (with a stated noise, chi-square judges)
        ok = False
    v = Verdict(ok, rule, sigma, noise is not None, dof, stat, thr, structure=structure, outliers=outliers)
    if not ok:
        v.causes = _causes(actual, meas, L, lower, upper, signatures, outliers, structure,
                           None if noise is None else (sp, estimate), angles_stated)
    return v


def _outliers(r: np.ndarray, meas: Measurements, k: int, keep) -> list[int]:
    """Fitted poses (0-based) whose position (or rotation) residual is beyond the Bonferroni bound over the
    robust sigma."""
    R = r.reshape(len(meas), k)
    bound = _chi2(SIGNIFICANCE / max(len(meas), 1), 3)
    out = set()
    for part in ((slice(0, 3),) if k == 3 else (slice(0, 3), slice(3, 6))):
        X = R[:, part]
        sigma = 1.4826 * float(np.median(np.abs(X[keep])))
        if sigma <= 0:
            continue
        out |= set(np.flatnonzero(keep & (np.sum((X / sigma) ** 2, axis=1) > bound)).tolist())
    # a few poses, not a bulk: a residual that is large everywhere is structure, not outliers
    return sorted(out) if 0 < len(out) <= max(1, len(meas) // 10) else []


def _causes(actual, meas, L, lower, upper, signatures, outliers, structure, noise, angles_stated) -> list[str]:
    causes = []
    q = meas.q
    names = actual.names
    beyond = []
    for i, t in enumerate(actual.types):
        lo = float(lower[i]) if lower is not None and np.isfinite(lower[i]) else None
        hi = float(upper[i]) if upper is not None and np.isfinite(upper[i]) else None
        if lo is None and hi is None:
            if t == PRISMATIC:
                continue
            lo, hi = -2 * math.pi, 2 * math.pi  # no limits stated: a turning joint's values within a turn or two
        lo = -math.inf if lo is None else lo
        hi = math.inf if hi is None else hi
        span = 1e-9 * max(1.0, abs(lo) if math.isfinite(lo) else 1.0, abs(hi) if math.isfinite(hi) else 1.0)
        out = (q[:, i] < lo - span) | (q[:, i] > hi + span)
        if out.any():
            worst = float(q[out, i][np.argmax(np.abs(q[out, i]))])
            beyond.append((i, t, int(out.sum()), worst, lo, hi))
    if beyond:
        listed = ", ".join(f"q{i + 1} ({names[i]}) {worst:.4g} in {cnt} pose{'s' if cnt != 1 else ''} "
                           f"(limits {lo:.4g} .. {hi:.4g})" for i, _, cnt, worst, lo, hi in beyond[:4])
        turning = [b for b in beyond if b[1] != PRISMATIC]
        deg = bool(turning) and all(lo - 1e-9 <= math.radians(worst) <= hi + 1e-9 or abs(math.radians(worst)) <= math.pi
                                    for _, _, _, worst, lo, hi in turning)
        hint = ("; if the joint values are degrees, pass --angles deg (or state '# angle_unit: deg' in the file)"
                if deg and not angles_stated else "; check the joint columns' order and units")
        causes.append(f"joint values beyond the model's limits: {listed}{hint}")
    still = [i for i in range(actual.n) if float(np.ptp(q[:, i])) <= STILL * (L if actual.types[i] == PRISMATIC else 1.0)]
    if still:
        causes.append("joints that never move in the measurements: " + ", ".join(f"q{i + 1} ({names[i]})" for i in still)
                      + "; their parameters cannot be identified, and poses that vary with them cannot be fitted: "
                        "measure with every joint moving, or check that these columns hold the joint values")
    if "pitch" in signatures:
        causes.append(f"a helical signature: a pitch per revolute joint would explain "
                      f"{100 * structure['pitch']['explained']:.3g}% of the residual; calibrate with --helical")
    if "scale" in signatures:
        causes.append(f"a scale signature: fitting the joint scales would explain "
                      f"{100 * structure['scale']['explained']:.3g}% of the residual, so --fix-scale contradicts the "
                      "data; drop --fix-scale (and export with convert --unit-scale where a format needs scale 1)")
    if outliers and not causes:
        shown = ", ".join(map(str, outliers[:10])) + (" ..." if len(outliers) > 10 else "")
        causes.append(f"outliers: {len(outliers)} pose(s) far beyond the others' residuals (measurement rows {shown}); "
                      "refit with --loss soft_l1 (or huber), or remove them")
    if not causes and noise is not None:
        stated, estimate = noise
        causes.append(f"no structure the model lacks: the residual is {estimate / stated:.3g} times the stated "
                      f"--noise {stated:.3g} (its own estimate is {estimate:.3g} per axis); the stated noise is too "
                      "small, or the robot has errors no kinematic model holds (compliance, backlash)")
    if not causes:
        causes.append("the measured poses and joint values are inconsistent with this model: check the robot, the "
                      "base and tool frames, the column order and units; if the measurements really are this noisy, "
                      "state it with --noise")
    return causes
