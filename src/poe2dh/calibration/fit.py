"""POE calibration from measured tool poses, reported as the actual robot's D-H and hayati tables."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
import json
import math
import time

import numpy as np

from poe2dh.calibration.jacobians import ANGLE, LENGTH, PITCH, SCALE, chart_point, poe_chart
from poe2dh.calibration.measurements import Measurements, in_radians, in_unit
from poe2dh.calibration.solve import OUTLIER_SIGMAS, Problem, residual, solve
from poe2dh.calibration.uncertainty import (
    FRAGILE_AMPLIFICATION,
    ParameterTable,
    comparison,
    dh_uncertainty,
    hayati_uncertainty,
    unit_free_covariance,
)
from poe2dh.core import lie
from poe2dh.core.dh import DHModel
from poe2dh.core.hayati import HayatiModel
from poe2dh.core.joints import HELICAL, REVOLUTE
from poe2dh.core.poe import POEModel, fk, length_scale, normalised
from poe2dh.errors import InputError, Poe2dhError
from poe2dh.textio.escape import visible

__all__ = ['Residuals', 'residual_stats', 'Calibration', 'calibrate', 'FRAGILE_AMPLIFICATION']


LOSSES = ("linear", "soft_l1", "huber")


@dataclass(frozen=True)
class Residuals:
    """Pose errors of a model on measurements: position RMS / max (length), rotation RMS / max (rad, or None)."""

    position_rms: float
    position_max: float
    rotation_rms: float | None
    rotation_max: float | None


def residual_stats(model: POEModel, meas: Measurements, position_only: bool = False) -> Residuals:
    """Residuals of ``model`` on ``meas`` (rotation from the rotation log, accurate near 0)."""
    T = fk(model, meas.q)
    dp = np.linalg.norm(meas.p - T[:, :3, 3], axis=1)
    if position_only or meas.position_only:
        return Residuals(float(np.sqrt(np.mean(dp**2))), float(dp.max()), None, None)
    rot = np.linalg.norm(lie.log3(meas.R @ np.swapaxes(T[:, :3, :3], 1, 2)), axis=1)
    return Residuals(float(np.sqrt(np.mean(dp**2))), float(dp.max()), float(np.sqrt(np.mean(rot**2))),
                     float(rot.max()))


@dataclass(eq=False)
class Calibration:
    """Result of :func:`calibrate`: the actual POE model and D-H table, corrections, residuals, diagnostics.

    Corrections are the chart coordinates (rad, length, length/rad, scale) of
    the actual model relative to the nominal one; ``std`` their 1-sigma
    uncertainty from the residuals (NaN where held at nominal).  ``dh_*`` are
    per D-H parameter (names as in :func:`poe2dh.identification.dh_jacobian`);
    ``dh_status`` is 'ok', 'fragile', 'unidentified' or 'convention' (fixed to 0
    by the prismatic rule: its axis is placed through the current origin).
    ``hayati`` is the actual robot as the parallel-safe table, ``hayati_params``
    its parameters' 1-sigma and status (the same rules), ``tables`` the two
    tables compared (worst |d|, fragile parameters, FK error relative to L).
    """

    nominal: POEModel
    actual: POEModel
    names: tuple
    kinds: tuple
    corrections: np.ndarray
    std: np.ndarray
    held: tuple  # names of coordinates the measurements cannot identify (kept at nominal)
    held_combinations: list
    before: Residuals
    after: Residuals
    iterations: int
    evaluations: int
    status: int
    message: str
    converged: bool
    seconds: float
    sigma: float  # weighted residual RMS per equation, length units
    rotation_weight: float
    position_only: bool
    samples: int
    dh: DHModel
    dh_names: tuple
    dh_kinds: tuple
    dh_values: np.ndarray
    dh_std: np.ndarray
    dh_amplification: np.ndarray
    dh_status: tuple
    dh_notes: dict = field(default_factory=dict)  # why a D-H parameter is fragile
    conditioning: list = field(default_factory=list)
    jacobian: str = "analytic"
    fix_scale: bool = False
    helical: bool = False
    loss: str = "linear"
    outliers: list = field(default_factory=list)  # 1-based indices (in the fitted poses) in the robust regime
    holdout: Residuals | None = None  # residuals on the poses kept out of the fit
    holdout_count: int = 0
    unit_note: str = ""  # how the measurements' lengths were converted to the nominal model's unit
    hayati: HayatiModel | None = None  # the actual robot as the parallel-safe table
    hayati_params: ParameterTable | None = None  # its parameters' 1-sigma and status, as dh_* for the D-H table
    tables: dict = field(default_factory=dict)  # standard D-H vs hayati: worst |d|, fragile, FK error / L
    verdict: object = None  # poe2dh.calibration.verdict.Verdict: does the fitted model explain the data?

    @property
    def ok(self) -> bool:
        """Converged, and the fitted model explains the measurements (see :mod:`poe2dh.calibration.verdict`)."""
        return self.converged and (self.verdict is None or self.verdict.ok)

    @property
    def fragile(self) -> list[str]:
        return [n for n, s in zip(self.dh_names, self.dh_status) if s == "fragile"]

    @property
    def unidentified(self) -> list[str]:
        return [n for n, s in zip(self.dh_names, self.dh_status) if s == "unidentified"]

    def to_dict(self) -> dict:
        def num(x):
            x = float(x)
            return x + 0.0 if math.isfinite(x) else None

        def res(r):
            return {k: (None if v is None else num(v)) for k, v in r.__dict__.items()}

        return {
            "nominal": self.nominal.robot, "length_unit": self.actual.length_unit, "samples": self.samples,
            "position_only": self.position_only, "rotation_weight": num(self.rotation_weight),
            "jacobian": self.jacobian, "converged": self.converged, "status": self.status,
            "message": self.message, "iterations": self.iterations, "evaluations": self.evaluations,
            "seconds": num(self.seconds), "sigma": num(self.sigma),
            "residuals_before": res(self.before), "residuals_after": res(self.after),
            "corrections": [{"name": n, "kind": k, "value": num(v), "std": num(s), "held": n in self.held}
                            for n, k, v, s in zip(self.names, self.kinds, self.corrections, self.std)],
            "held_combinations": self.held_combinations,
            "dh": [{"name": n, "kind": k, "value": num(v), "std": num(s), "amplification": num(a), "status": st,
                    "note": self.dh_notes.get(n, "")}
                   for n, k, v, s, a, st in zip(self.dh_names, self.dh_kinds, self.dh_values, self.dh_std,
                                                self.dh_amplification, self.dh_status)],
            "fragile": self.fragile, "unidentified": self.unidentified,
            "fragile_rule": f"uncertainty above {FRAGILE_AMPLIFICATION:g} x the median of its kind in the table, "
                            "or theta/alpha of a skew step whose a is within 3 sigma of 0",
            "conditioning": self.conditioning,
            "fix_scale": self.fix_scale, "helical": self.helical, "fitted": self.fitted_text(),
            "loss": self.loss, "outliers": self.outliers, "holdout_poses": self.holdout_count,
            "residuals_holdout": None if self.holdout is None else res(self.holdout),
            "measurement_unit_note": self.unit_note,
            "hayati": [] if self.hayati_params is None else self.hayati_params.to_list(),
            "hayati_fragile": [] if self.hayati_params is None else self.hayati_params.fragile,
            "tables": self.tables,
            "ok": self.ok, "verdict": None if self.verdict is None else self.verdict.to_dict(),
        }

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2) + "\n"

    def fitted_text(self) -> str:
        """Which joint parameters the fit identified besides the axes and the tool, and which it held."""
        scale = "held at exactly 1 (--fix-scale)" if self.fix_scale else "fitted per joint"
        h = sum(t == HELICAL for t in self.actual.types)
        pitch = ("fitted for every revolute joint (--helical)" if self.helical else
                 f"fitted for the {h} helical joint{'s' if h != 1 else ''}, revolute joints kept revolute"
                 if h else "none (every revolute joint kept revolute)")
        return f"joint scales: {scale}; pitches: {pitch}"

    def to_text(self, angles: str = "rad") -> str:
        u = self.actual.length_unit or "length"
        deg = angles == "deg"
        au = "deg" if deg else "rad"
        unit = {ANGLE: au, LENGTH: u, PITCH: f"{u}/rad", SCALE: "1"}
        conv = {ANGLE: 180 / math.pi if deg else 1.0, LENGTH: 1.0, PITCH: 1.0, SCALE: 1.0}

        def res(r):
            s = f"position RMS {r.position_rms:.4g} {u}, max {r.position_max:.4g} {u}"
            if r.rotation_rms is not None:
                f = conv[ANGLE]
                s += f"; rotation RMS {r.rotation_rms * f:.4g} {au}, max {r.rotation_max * f:.4g} {au}"
            return s

        what = "positions only" if self.position_only else \
            f"poses, rotation weight {self.rotation_weight:.6g} {u}/rad"
        lines = [
            f"calibrate {self.nominal.robot or 'robot'}: {self.samples} measurements ({what}), "
            f"{len(self.names) - len(self.held)} POE parameters identified"
            + (f", {len(self.held)} held at nominal" if self.held else ""),
            f"least squares (scipy, LM, {self.jacobian} Jacobian): "
            f"{'converged' if self.converged else 'NOT converged'} after {self.iterations} iterations "
            f"({self.evaluations} evaluations, {self.seconds:.3g} s): {self.message}",
            f"residuals before: {res(self.before)}",
            f"residuals after:  {res(self.after)}",
            f"noise estimate (weighted residual RMS per equation): {self.sigma:.4g} {u}",
            self.fitted_text(),
        ]
        if self.verdict is not None:
            lines[5:5] = self.verdict.lines()
        if self.unit_note:
            lines.insert(1, f"units: {self.unit_note}")
        if self.holdout is not None:
            lines.insert(4, f"held-out residuals ({self.holdout_count} poses not fitted): {res(self.holdout)}")
        if self.loss != "linear":
            lines.append(f"robust loss {self.loss}: {len(self.outliers)} outlier pose(s) (a residual beyond "
                         f"{OUTLIER_SIGMAS:g} robust sigmas)" + (": measurement rows " + ", ".join(
                             map(str, self.outliers)) if self.outliers else ""))
        if self.held_combinations:
            lines.append("not identifiable from these measurements (held at nominal; each combination leaves "
                         "every measured quantity unchanged):")
            lines += [f"  {c}" for c in self.held_combinations]
        lines.append(f"{'POE parameter':<36}{'correction':>16}{'1-sigma':>12}  unit")
        for n, k, v, s in zip(self.names, self.kinds, self.corrections, self.std):
            std = "held" if n in self.held else f"{s * conv[k]:.3g}"
            lines.append(f"{n:<36}{v * conv[k]:>16.6g}{std:>12}  {unit[k]}")
        lines.append(f"actual D-H table (standard), 1-sigma and amplification (uncertainty over the median of "
                     f"its kind; fragile above {FRAGILE_AMPLIFICATION:g}):")
        lines.append(f"{'D-H parameter':<36}{'value':>20}{'1-sigma':>12}{'ampl.':>9}  {'unit':<8}status")
        for n, k, v, s, a, st in zip(self.dh_names, self.dh_kinds, self.dh_values, self.dh_std,
                                     self.dh_amplification, self.dh_status):
            std = f"{s * conv[k]:.3g}" if math.isfinite(s) else "-"
            amp = f"{a:.3g}" if math.isfinite(a) else "-"
            lines.append(f"{n:<36}{v * conv[k]:>20.12g}{std:>12}{amp:>9}  {unit[k]:<8}{st}")
        if self.fragile:
            lines.append("fragile D-H parameters (the conditioning of the conversion, not the data, limits "
                         "them; the POE model is the robust result):")
            lines += [f"  {n}: {self.dh_notes.get(n, '')}" for n in self.fragile]
        if self.unidentified:
            lines.append("D-H parameters these measurements do not determine: " + ", ".join(self.unidentified))
        if self.hayati_params is not None:
            lines += _hayati_lines(self, conv, unit)
        for msg in self.conditioning:
            lines.append(f"conditioning: {msg}")
        return "\n".join(map(visible, lines)) + "\n"


def _check_options(jacobian: str, loss: str, holdout: float, noise, rotation_noise) -> None:
    """InputError naming the option that calibrate cannot take."""
    for label, v in (("--noise", noise), ("--rotation-noise", rotation_noise)):
        if v is not None and not (v >= 0 and math.isfinite(v)):
            raise InputError(f"{label} must be a non-negative number, got {v}")
    if jacobian not in ("analytic", "finite-difference"):
        raise InputError(f"unknown jacobian {jacobian!r} (expected analytic or finite-difference)")
    if loss not in LOSSES:
        raise InputError(f"unknown loss {loss!r} (expected {', '.join(LOSSES)})")
    if not (0.0 <= holdout < 1.0):
        raise InputError(f"--holdout must be a fraction in [0, 1), got {holdout}")


def _split_holdout(meas: Measurements, holdout: float, seed: int):
    """(poses fitted, poses held out or None, the fitted poses' indices in meas): a random holdout fraction."""
    if holdout <= 0:
        return meas, None, np.arange(len(meas))
    k = int(round(holdout * len(meas)))
    if k < 1 or k >= len(meas):
        raise InputError(f"--holdout {holdout:g} of {len(meas)} poses keeps {k} out: need 1 .. {len(meas) - 1}")
    perm = np.random.default_rng(seed).permutation(len(meas))
    out_idx, in_idx = np.sort(perm[:k]), np.sort(perm[k:])
    return _subset(meas, in_idx), _subset(meas, out_idx), in_idx


def _actual_tables(actual: POEModel, fix_scale: bool, meas: Measurements, w: float, position_only: bool,
                   sigma_u: float, L: float):
    """(conversion, D-H table, its ParameterTable, hayati table, its ParameterTable) of the fitted model."""
    from poe2dh.conversion.hayati import poe_to_hayati
    from poe2dh.conversion.standard import poe_conversion

    n = actual.n
    conv = poe_conversion(actual, warn=False)
    dh = conv.dh
    if fix_scale:
        dh = replace(dh, scale=np.ones(n))  # unit_scale_model made every |w| or |v| 1 to rounding
    dh_params = dh_uncertainty(dh, actual, meas, w, position_only, sigma_u, L)
    table = poe_to_hayati(actual)
    if fix_scale:
        table = replace(table, scale=np.ones(n))
    hayati_params = hayati_uncertainty(table, actual, meas, w, position_only, sigma_u, L)
    return conv, dh, dh_params, table, hayati_params


def calibrate(nominal: POEModel, meas: Measurements, position_only: bool = False,
              rotation_weight: float | None = None, helical: bool = False, jacobian: str = "analytic",
              max_evaluations: int = 200, fix_scale: bool = False, loss: str = "linear",
              holdout: float = 0.0, seed: int = 0, progress=None, noise: float | None = None,
              rotation_noise: float | None = None, lower=None, upper=None, angles: str = "rad") -> Calibration:
    """Identify the actual POE model from measured poses, starting at ``nominal``; see the module docstring.

    ``helical`` treats every revolute joint as helical (its pitch identified: the
    general POE model); without it a revolute joint stays revolute (pitch exactly 0).
    ``fix_scale`` holds every joint scale at exactly 1 (the joint reads its true
    angle or length), which formats without a scale (URDF, MATLAB, Robotics
    Toolbox) need; otherwise each scale is fitted.  ``jacobian`` is 'analytic' or
    'finite-difference' (forward differences, for comparison only).  ``loss`` is
    'linear' (least squares, Levenberg-Marquardt) or scipy's robust 'soft_l1' /
    'huber' (trust region, refitted from the least-squares solution with the
    inlier scale :data:`OUTLIER_SIGMAS` times a robust noise estimate); poses in
    the robust regime are listed as outliers.  ``holdout`` is the fraction of the
    poses (chosen at random with ``seed``) kept out of the fit to measure its
    prediction error.  Coordinates the measurements cannot identify (rank of the
    unit-free Jacobian at the nominal model, see
    :func:`poe2dh.identification.numerical_rank`) are held at nominal.
    ``progress``, if given, is called with 1 after each residual evaluation (a progress bar).
    ``noise`` (position std per axis, length) and ``rotation_noise`` (rad; default noise / L) are the
    measurement noise the verdict holds the residual to (None: estimated, see
    :mod:`poe2dh.calibration.verdict`); ``lower``/``upper`` the nominal's joint limits (NaN or None
    where it states none), which the verdict's diagnosis reads; ``angles`` the unit of the measured
    revolute and helical joint values when the measurements do not state theirs.
    """
    try:
        import scipy.optimize  # noqa: F401  (the solver, imported again where the fit runs)
    except ImportError:
        raise Poe2dhError("calibration needs scipy: pip install scipy") from None

    n = nominal.n
    if meas.q.shape[1] != n:
        raise InputError(f"{meas.source or 'measurements'}: {meas.q.shape[1]} joint columns, the model has {n} joints")
    meas, unit_note = in_unit(meas, nominal.length_unit, nominal.types)
    angles_stated = bool(meas.angle_unit)
    meas, angle_note = in_radians(meas, nominal.types, angles)
    unit_note = "; ".join(x for x in (unit_note, angle_note) if x)
    _check_options(jacobian, loss, holdout, noise, rotation_noise)
    position_only = position_only or meas.position_only
    if helical:
        nominal = replace(nominal, types=tuple(HELICAL if t == REVOLUTE else t for t in nominal.types))
    if fix_scale:
        nominal = unit_scale_model(nominal)
    L = length_scale(nominal)
    w = L if rotation_weight is None else float(rotation_weight)
    if not (w > 0 and math.isfinite(w)):
        raise InputError(f"--rotation-weight must be a positive number, got {rotation_weight}")
    chart = poe_chart(nominal, scale=not fix_scale)
    if fix_scale:
        chart = replace(chart, scale=np.ones(n))  # exactly 1, not |w| = 1 +- eps of the centre's twists
    meas, held_out, fit_index = _split_holdout(meas, holdout, seed)
    per_pose = 3 if position_only else 6
    if len(meas) * per_pose < chart.size:
        # Fewer equations than parameters would hold most of them at nominal for want of data, not geometry.
        raise InputError(f"{meas.source or 'measurements'}: {len(meas)} poses give {len(meas) * per_pose} "
                         f"equations for {chart.size} parameters; need at least "
                         f"{-(-chart.size // per_pose)} poses")
    problem = Problem(chart, meas, w, position_only, L, progress)
    before = residual_stats(nominal, meas, position_only)
    r0 = problem.residuals(np.zeros(chart.size)).reshape(len(meas), -1)
    if not np.all(np.isfinite(r0)):
        k = int(np.argwhere(~np.all(np.isfinite(r0), axis=1))[0][0])
        raise InputError(f"{meas.source or 'measurements'}: pose {int(fit_index[k]) + 1}: its residual is not "
                         "finite (joint values or pose out of range)")
    free, held_combos = problem.identifiable(problem.jacobian(np.zeros(chart.size)))
    t0 = time.perf_counter()
    fit = solve(problem, free, held_combos, jacobian, loss, max_evaluations)
    seconds = time.perf_counter() - t0
    x, free, sol = fit["x"], fit["free"], fit["sol"]
    actual = chart_point(chart, x)
    if fix_scale:
        actual = unit_scale_model(actual)
    after = residual_stats(actual, meas, position_only)
    outliers, robust = [], []
    if loss != "linear":
        r = np.abs(problem.residuals(x)).reshape(len(meas), -1).max(axis=1)
        robust = list(np.flatnonzero(r > fit["f_scale"]))
        outliers = [int(fit_index[i]) + 1 for i in robust]
    A = fit["A_all"][:, free]
    dof = max(A.shape[0] - int(free.sum()), 1)
    sigma_u = float(np.sqrt(2 * sol.cost / dof))  # unit-free; times L is length
    std_free, _ = unit_free_covariance(A, sigma_u)
    std = np.full(chart.size, np.nan)
    std[free] = std_free * problem.D[free]
    conv, dh, dh_params, table, hayati_params = _actual_tables(actual, fix_scale, meas, w, position_only, sigma_u, L)
    from poe2dh.calibration.verdict import judge

    verdict = judge(actual, meas, residual(fk(actual, meas.q), meas, w, position_only), int(free.sum()), w,
                    position_only, L, helical, fix_scale, noise, rotation_noise, lower, upper, loss, robust,
                    angles_stated, fit_index + 1)
    return Calibration(
        nominal, actual, chart.names, chart.kinds, x, std, tuple(nm for nm, f in zip(chart.names, free) if not f),
        fit["held_combos"], before, after, fit["iterations"], fit["evaluations"], int(sol.status), str(sol.message),
        bool(sol.status > 0), seconds, sigma_u * L, w, position_only, len(meas), dh, *dh_params.astuple(),
        conditioning=conv.warnings(), jacobian=jacobian, fix_scale=fix_scale, helical=helical, loss=loss,
        outliers=outliers, holdout=None if held_out is None else residual_stats(actual, held_out, position_only),
        holdout_count=0 if held_out is None else len(held_out), unit_note=unit_note, hayati=table, hayati_params=hayati_params,
        tables=comparison(dh, dh_params, table, hayati_params, actual, meas.q), verdict=verdict)


def _hayati_lines(cal: Calibration, conv: dict, unit: dict) -> list[str]:
    """The hayati table beside the D-H one: its parameters, 1-sigma, status, and the two tables compared."""
    hp, t = cal.hayati_params, cal.tables
    u = unit[LENGTH]
    lines = ["actual parallel-safe table (hayati: Tx Ty Rx Ry steps where consecutive axes are nearer parallel "
             "than perpendicular), 1-sigma and amplification as above:"]
    lines += hp.lines(conv, unit, "hayati parameter")
    if hp.fragile:
        lines.append("fragile hayati parameters:")
        lines += [f"  {n}: {hp.notes.get(n, '')}" for n in hp.fragile]
    for key, label in (("dh", "standard D-H"), ("hayati", "hayati")):
        r = t[key]
        worst = f"worst |d| {r['worst_d']:.6g} {u} ({r['worst_d_row']})" if r["worst_d_row"] else "no d"
        lines.append(f"{label + ':':<14}{worst}; {len(r['fragile'])} fragile parameter(s); FK vs the fitted POE "
                     f"model {r['fk_error']:.2g} of L at the measured poses")
    if t["dh"]["fragile"] and not t["hayati"]["fragile"]:
        lines.append("the hayati table has no fragile parameter: use it (or the POE model) for this robot")
    return lines


def unit_scale_model(model: POEModel) -> POEModel:
    """The model with every joint scale exactly 1: each twist divided by |w| (R, H) or |v| (P)."""
    return replace(model, twists=normalised(model)[0])


def _subset(meas: Measurements, idx: np.ndarray) -> Measurements:
    return replace(meas, q=meas.q[idx], p=meas.p[idx], R=None if meas.R is None else meas.R[idx])
