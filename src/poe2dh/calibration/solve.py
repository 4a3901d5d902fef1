"""The least-squares problem of a calibration, in unit-free POE chart coordinates, and its solution.

Levenberg-Marquardt from the nominal model (scipy's ``least_squares``), then for a robust loss a
trust-region refit; the identifiable coordinates are chosen by pivoted QR of the unit-free Jacobian
and chosen again at the solution.  :func:`poe2dh.calibration.fit.calibrate` reports the result.
"""

from __future__ import annotations

import math

import numpy as np

from poe2dh.calibration.identifiability import null_combinations, numerical_rank
from poe2dh.calibration.jacobians import chart_point, poe_fk_jacobian, unit_scales
from poe2dh.calibration.measurements import Measurements
from poe2dh.calibration.uncertainty import residual_jacobian
from poe2dh.core import lie
from poe2dh.core.poe import fk

__all__ = ["OUTLIER_SIGMAS", "Problem", "forward_differences", "residual", "solve"]


#: Robust losses: a residual beyond this many robust standard deviations (1.4826 x the median absolute
#: residual of the least-squares fit) is in the loss's outlier regime, and its pose is reported.
OUTLIER_SIGMAS = 3.0


def residual(T, meas, weight, position_only):
    """(N, 4, 4) model poses -> stacked residual (N * k,), length units (rotation rows times weight)."""
    dp = meas.p - T[:, :3, 3]
    if position_only:
        return dp.ravel()
    phi = lie.log3(meas.R @ np.swapaxes(T[:, :3, :3], 1, 2))
    return np.hstack([weight * phi, dp]).ravel()


def forward_differences(f, z: np.ndarray) -> np.ndarray:
    """Forward-difference Jacobian of f at z, step sqrt(eps) (1 + |z_j|): the comparison for the analytic one."""
    f0 = f(z)
    J = np.empty((f0.size, z.size))
    for j in range(z.size):
        h = math.sqrt(np.finfo(float).eps) * (1.0 + abs(z[j]))
        zj = z.copy()
        zj[j] += h
        J[:, j] = (f(zj) - f0) / h
    return J


class Problem:
    """The least-squares problem in unit-free chart coordinates: residuals and Jacobian at a chart point x.

    Coordinate k is scaled by D[k] (its unit, from the length scale L), residuals by 1/L, so that
    ranks and tolerances are the same in any length unit.
    """

    def __init__(self, chart, meas: Measurements, w: float, position_only: bool, L: float, progress):
        self.chart, self.meas, self.w, self.position_only, self.L = chart, meas, w, position_only, L
        self.progress, self.D, self.Q = progress, unit_scales(chart.kinds, L), meas.q

    def full_x(self, z, free, x0):
        x = x0.copy()
        x[free] = z * self.D[free]
        return x

    def residuals(self, x):
        if self.progress is not None:
            self.progress(1)
        return residual(fk(chart_point(self.chart, x), self.Q), self.meas, self.w, self.position_only) / self.L

    def jacobian(self, x):
        """Unit-free residual Jacobian (all coordinates) at chart point x."""
        T, J = poe_fk_jacobian(self.chart, self.Q, x)
        return residual_jacobian(T, J, self.meas, self.w, self.position_only) * (self.D / self.L)

    def identifiable(self, A):
        """(free mask, combinations held) of the unit-free Jacobian A: pivoted QR keeps rank-many columns."""
        from scipy.linalg import qr

        chart = self.chart
        rank, _, _ = numerical_rank(A)
        if rank == chart.size:
            return np.ones(chart.size, dtype=bool), []
        _, piv = qr(A, mode="r", pivoting=True)
        mask = np.zeros(chart.size, dtype=bool)
        mask[piv[:rank]] = True
        return mask, null_combinations(A, rank, chart.names, chart.kinds, self.L)


def solve(problem: Problem, free, held_combos, jacobian: str, loss: str, max_evaluations: int) -> dict:
    """Levenberg-Marquardt from the nominal model (then a robust refit), re-ranked at the solution.

    A direction singular at the nominal model (a tool point exactly on a wrist axis, seen by
    positions only) may be identifiable at the actual one: fit, re-rank there, refit if it grew.
    """
    from scipy.optimize import least_squares

    D, x = problem.D, np.zeros(problem.chart.size)
    iterations = evaluations = 0
    f_scale = None
    for attempt in range(3):
        x0 = x
        fun = lambda z: problem.residuals(problem.full_x(z, free, x0))  # noqa: E731
        jac = (lambda z: problem.jacobian(problem.full_x(z, free, x0))[:, free]) if jacobian == "analytic" else \
            (lambda z: forward_differences(fun, z))
        sol = least_squares(fun, x0[free] / D[free], jac=jac, method="lm", xtol=1e-12, ftol=1e-12, gtol=1e-12,
                            max_nfev=max_evaluations)
        iterations += int(sol.njev)
        evaluations += int(sol.nfev)
        if loss != "linear":
            # LM has no robust loss: refit by trust region from the least-squares solution, with the
            # inlier scale from that solution's residuals (median absolute deviation, robust to outliers).
            f_scale = OUTLIER_SIGMAS * 1.4826 * float(np.median(np.abs(sol.fun))) or 1e-300
            sol = least_squares(fun, sol.x, jac=jac, method="trf", loss=loss, f_scale=f_scale, xtol=1e-12,
                                ftol=1e-12, gtol=1e-12, max_nfev=max_evaluations)
            iterations += int(sol.njev)
            evaluations += int(sol.nfev)
        x = problem.full_x(sol.x, free, x0)
        A_all = problem.jacobian(x)
        grown, combos = problem.identifiable(A_all)
        if grown.sum() <= free.sum() or attempt == 2:
            break
        free, held_combos = grown, combos
    return dict(x=x, free=free, held_combos=held_combos, sol=sol, A_all=A_all, iterations=iterations,
                evaluations=evaluations, f_scale=f_scale)
