"""Uncertainty of calibrated tables: 1-sigma per D-H or hayati parameter, and which ones are fragile.

The fit identifies the POE model; a table is a re-parameterisation of it, so
its parameters' covariance is sigma^2 (A^T A)^+ with A the unit-free residual
Jacobian of the table's own parameters at the measured configurations (the
equations the POE model was fitted to).  A parameter is fragile when the
conversion, not the data, limits it: its uncertainty is more than
:data:`FRAGILE_AMPLIFICATION` times the median of its kind (angle or length)
in its table, or a sign / polar rule picks it by noise.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math

import numpy as np

from poe2dh.calibration.identifiability import numerical_rank
from poe2dh.calibration.jacobians import ANGLE, LENGTH, dh_jacobian, hayati_jacobian, unit_scales
from poe2dh.calibration.measurements import Measurements
from poe2dh.core import hayati as hy
from poe2dh.core import lie
from poe2dh.core.dh import DHModel
from poe2dh.core.dh import fk as dh_fk
from poe2dh.core.joints import HELICAL, PRISMATIC
from poe2dh.core.poe import POEModel, fk, length_scale

__all__ = ['FRAGILE_AMPLIFICATION', 'ParameterTable', 'dh_uncertainty', 'hayati_uncertainty', 'comparison']


#: A D-H parameter is fragile when its uncertainty (lengths / L) is more than this many times the
#: RMS uncertainty of the identified POE parameters (lengths / L): the conversion, not the data,
#: then decides how well it is known.
FRAGILE_AMPLIFICATION = 10.0



def _so3_right_jacobian_inverse(phi: np.ndarray) -> np.ndarray:
    """(N, 3) rotation vectors -> (N, 3, 3) Jr^-1(phi): log(exp(phi) exp(d)) = phi + Jr^-1(phi) d + O(d^2)."""
    t = np.linalg.norm(phi, axis=-1)
    small = t < 1e-4
    ts = np.where(small, 1.0, t)
    # 1/t^2 - (1 + cos t) / (2 t sin t), written with the half-angle cotangent (finite up to t = pi).
    k = np.where(small, 1 / 12 + t * t / 720, 1 / ts**2 - np.cos(ts / 2) / (2 * ts * np.sin(ts / 2)))
    W = lie.hat3(phi)
    return np.eye(3) + 0.5 * W + k[:, None, None] * (W @ W)


def _residual_jacobian(T, J, meas, weight, position_only):
    """Spatial-twist Jacobian (N, 6, p) -> Jacobian of :func:`_residual` (N * k, p).

    A spatial twist (w, v) moves the tool point by v + w x p and its rotation by
    exp([w]) R, so d(p_k - p) = -(v - [p] w) and d(w log3(R_k R^T)) = -w Jr^-1(phi) w.
    """
    p = T[:, :3, 3]
    dpos = -(J[:, 3:, :] - lie.hat3(p) @ J[:, :3, :])
    if position_only:
        return dpos.reshape(-1, J.shape[-1])
    phi = lie.log3(meas.R @ np.swapaxes(T[:, :3, :3], 1, 2))
    drot = -weight * (_so3_right_jacobian_inverse(phi) @ J[:, :3, :])
    return np.concatenate([drot, dpos], axis=1).reshape(-1, J.shape[-1])


def _prismatic_fixed(dh: DHModel) -> set:
    """Names of the D-H parameters fixed by the prismatic rule: d and a of the step into a P joint are 0."""
    out = set()
    for i, t in enumerate(dh.types):
        if t == PRISMATIC:
            row = "base" if i == 0 else dh.names[i - 1]
            out |= {f"{row}.d", f"{row}.a"}
    return out


def _dh_values(dh: DHModel) -> np.ndarray:
    """The D-H parameters in the column order of :func:`dh_jacobian` (base 4, joints with pitch/scale, tool 2)."""
    vals = list(dh.base)
    for i in range(dh.n):
        vals += list(dh.joints[i])
        if dh.types[i] == HELICAL:
            vals.append(dh.pitch[i])
        vals.append(dh.scale[i])
    return np.array(vals + list(dh.tool), dtype=float)


def _range(A: np.ndarray):
    """(s, Vt, rank): A's SVD (Vt complete when A has fewer rows than columns) and its numerical rank."""
    _, s, Vt = np.linalg.svd(A, full_matrices=A.shape[0] < A.shape[1])
    return s, Vt, numerical_rank(A, s)[0]


def _unit_free_covariance(A: np.ndarray, sigma: float):
    """(std (p,), null-space weight (p,)) of least-squares parameters with unit-free Jacobian A and noise sigma.

    The covariance is sigma^2 (A^T A)^+ over A's numerical range; a
    parameter with weight in the null space is not determined at all.
    """
    s, Vt, rank = _range(A)
    V = Vt[:rank].T
    std = sigma * np.sqrt(np.sum((V / s[:rank]) ** 2, axis=1))
    null = np.linalg.norm(Vt[rank:].T, axis=1) if rank < A.shape[1] else np.zeros(A.shape[1])
    return std, null


def _covariance(A: np.ndarray, D: np.ndarray, keep: np.ndarray, sigma: float) -> np.ndarray:
    """Covariance (own units) of the kept parameters: sigma^2 (A^T A)^+ as in _unit_free_covariance, scaled by D."""
    s, Vt, rank = _range(A[:, keep] * D[keep])
    W = Vt[:rank].T / s[:rank] * D[keep][:, None]
    C = np.zeros((len(D), len(D)))
    C[np.ix_(keep, keep)] = sigma ** 2 * (W @ W.T)
    return C


def _cartesian(p) -> np.ndarray:
    """Hayati step (theta, a, alpha, beta) and the next row's theta -> the same geometry as
    Tx(x) Ty(y) Rx(alpha') Ry(beta') Rz(theta'): the crossing point in Cartesian coordinates and the
    frame after the step without the polar turn (regular at a = 0, where theta is not)."""
    th, a, al, be, tn = (float(x) for x in p)
    R = (hy.step_matrix(hy.HAYATI_STEP, (th, 0.0, al, be)) @ hy.step_matrix(hy.DH_STEP, (tn, 0.0, 0.0, 0.0)))[:3, :3]
    g = R[:, 2]
    be2, al2 = math.atan2(g[0], math.hypot(g[1], g[2])), math.atan2(-g[1], g[2])
    rest = hy.step_matrix(hy.HAYATI_STEP, (0.0, 0.0, al2, be2))[:3, :3].T @ R
    return np.array([a * math.cos(th), a * math.sin(th), al2, be2, math.atan2(rest[1, 0], rest[0, 0])])


def _cartesian_std(values, cov, cols, L: float) -> np.ndarray:
    """1-sigma of _cartesian's five numbers: its derivative by central differences (a closed form, smooth
    for a > 0), times the covariance of the five table parameters."""
    p0 = values[cols]
    steps = np.array([1e-7, 1e-7 * L, 1e-7, 1e-7, 1e-7])
    Jm = np.column_stack([(_cartesian(p0 + e) - _cartesian(p0 - e)) / (2 * h) for e, h in zip(np.diag(steps), steps)])
    return np.sqrt(np.maximum(np.diag(Jm @ cov[np.ix_(cols, cols)] @ Jm.T), 0.0))


@dataclass(eq=False)
class ParameterTable:
    """One table's parameters in Jacobian column order: values, 1-sigma (own units), amplification, status.

    ``status`` is 'ok', 'fragile', 'unidentified' or 'convention' (fixed by a
    rule: the position of a step into a prismatic joint); ``notes`` say why a
    parameter is fragile.
    """

    names: tuple
    kinds: tuple
    values: np.ndarray
    std: np.ndarray
    amplification: np.ndarray
    status: tuple
    notes: dict = field(default_factory=dict)

    @property
    def fragile(self) -> list[str]:
        return [n for n, s in zip(self.names, self.status) if s == "fragile"]

    @property
    def unidentified(self) -> list[str]:
        return [n for n, s in zip(self.names, self.status) if s == "unidentified"]

    def astuple(self) -> tuple:
        return self.names, self.kinds, self.values, self.std, self.amplification, self.status, self.notes

    def to_list(self) -> list[dict]:
        def num(x):
            x = float(x)
            return x + 0.0 if math.isfinite(x) else None

        return [{"name": n, "kind": k, "value": num(v), "std": num(s), "amplification": num(a), "status": st,
                 "note": self.notes.get(n, "")}
                for n, k, v, s, a, st in zip(*self.astuple()[:6])]

    def lines(self, conv: dict, unit: dict, label: str) -> list[str]:
        """Text rows: name, value, 1-sigma, amplification, unit, status (angles through ``conv``)."""
        out = [f"{label:<36}{'value':>20}{'1-sigma':>12}{'ampl.':>9}  {'unit':<8}status"]
        for n, k, v, s, a, st in zip(*self.astuple()[:6]):
            std = f"{s * conv[k]:.3g}" if math.isfinite(s) else "-"
            amp = f"{a:.3g}" if math.isfinite(a) else "-"
            out.append(f"{n:<36}{v * conv[k]:>20.12g}{std:>12}{amp:>9}  {unit[k]:<8}{st}")
        return out


def _classify(names, kinds, A, fixed: set, sigma_u: float, D: np.ndarray):
    """(unit-free std, amplification, status list, notes) from the residual Jacobian A (own units) of a table."""
    keep = np.array([nm not in fixed for nm in names])
    std_u = np.zeros(len(names))
    null = np.zeros(len(names))
    std_u[keep], null[keep] = _unit_free_covariance(A[:, keep] * D[keep], sigma_u)
    status = ["convention" if not k else "unidentified" if z > 1e-6 else "ok" for k, z in zip(keep, null)]
    std_u[[i for i, st in enumerate(status) if st == "unidentified"]] = np.inf
    amp = np.full(len(names), np.nan)  # pitch and scale are the POE model's own numbers: nothing amplifies them
    notes = {}
    for kind in (ANGLE, LENGTH):
        idx = [i for i, st in enumerate(status) if kinds[i] == kind and st == "ok"]
        ref = float(np.median(std_u[idx])) if idx else 0.0
        for i in idx:
            amp[i] = std_u[i] / ref if ref > 0 else 1.0
            if amp[i] > FRAGILE_AMPLIFICATION:
                status[i] = "fragile"
                notes[names[i]] = f"uncertainty {amp[i]:.3g} x the median of its kind"
    amp[[i for i, st in enumerate(status) if st == "unidentified"]] = np.inf
    return std_u, amp, status, notes


def _flag(status, notes, index, names_to_flag, why):
    for nm in names_to_flag:
        if status[index[nm]] in ("ok", "fragile"):
            status[index[nm]] = "fragile"
            notes[nm] = why


def _values(steps, table) -> np.ndarray:
    """Parameters in Jacobian column order: base 4, per joint its step's 4, pitch (H), scale; tool 2."""
    vals = list(steps[0])
    for i in range(table.n):
        vals += list(steps[i + 1])
        if table.types[i] == HELICAL:
            vals.append(table.pitch[i])
        vals.append(table.scale[i])
    return np.array(vals + list(table.tool), dtype=float)


def _residual_A(J, actual, meas, w, position_only, kinds, L):
    # A table reproduces the POE model to rounding (the conversion is exact), so its poses are the model's.
    return _residual_jacobian(fk(actual, meas.q), J, meas, w, position_only) / L, unit_scales(kinds, L)


def dh_uncertainty(dh: DHModel, actual: POEModel, meas: Measurements, w: float, position_only: bool,
                   sigma_u: float, L: float) -> ParameterTable:
    """The actual standard D-H table's parameters (see the module docstring).

    Also fragile: theta and alpha of a skew step whose a is within 3 sigma of
    0, and the next row's theta: the sign of a (the canonical a >= 0 rule) then
    picks between (theta, alpha) and (theta + pi, -alpha) by noise.  Fixed by
    convention: d and a of the step into a prismatic joint.
    """
    J, names, kinds = dh_jacobian(dh, meas.q)
    A, D = _residual_A(J, actual, meas, w, position_only, kinds, L)
    fixed = set()
    rows = ["base"] + list(dh.names)
    for i, t in enumerate(dh.types):
        if t == PRISMATIC:
            fixed |= {f"{rows[i]}.d", f"{rows[i]}.a"}
    std_u, amp, status, notes = _classify(names, kinds, A, fixed, sigma_u, D)
    values = _values([dh.base] + list(dh.joints), dh)
    index = {nm: i for i, nm in enumerate(names)}
    for k in range(dh.n):  # steps into joints 1..n; the tool step (Lemma 4) has no sign rule
        row = rows[k]
        ia = index[f"{row}.a"]
        alpha = dh.base[2] if k == 0 else dh.joints[k - 1, 2]
        if status[ia] in ("ok", "fragile") and alpha not in (0.0, math.pi) and abs(values[ia]) <= 3 * std_u[ia] * D[ia]:
            _flag(status, notes, index, (f"{row}.theta", f"{row}.alpha", f"{dh.names[k]}.theta"),
                  f"{row}.a is within 3 sigma of 0: theta may flip by pi and alpha change sign")
    return ParameterTable(names, kinds, values, std_u * D, amp, tuple(status), notes)


def hayati_uncertainty(table: hy.HayatiModel, actual: POEModel, meas: Measurements, w: float,
                       position_only: bool, sigma_u: float, L: float) -> ParameterTable:
    """The actual hayati table's parameters (see the module docstring).

    A D-H step keeps the D-H sign rule.  A Hayati step's (a, theta) are the
    polar coordinates of its crossing point: with a within 3 sigma of 0 the
    direction theta (and so alpha, beta and the next row's theta, measured from
    it) is picked by noise.  Fixed by convention: the position of the step into
    a prismatic joint (d, a of a D-H step; theta, a of a Hayati step).
    """
    J, names, kinds = hayati_jacobian(table, meas.q)
    A, D = _residual_A(J, actual, meas, w, position_only, kinds, L)
    rows = ["base"] + list(table.names)
    fixed = set()
    for i, t in enumerate(table.types):
        if t == PRISMATIC:
            fixed |= {f"{rows[i]}.{p}" for p in (("d", "a") if table.kinds[i] == hy.DH_STEP else ("theta", "a"))}
    std_u, amp, status, notes = _classify(names, kinds, A, fixed, sigma_u, D)
    values = _values([table.base] + list(table.joints), table)
    index = {nm: i for i, nm in enumerate(names)}
    for k in range(table.n + 1):  # the steps into joints 1..n and the tool's step
        row, nxt = rows[k], (table.names[k] if k < table.n else "tool")
        ia = index[f"{row}.a"]
        if status[ia] not in ("ok", "fragile") or abs(values[ia]) > 3 * std_u[ia] * D[ia]:
            continue
        kind, (_, _, alpha, _) = table.step(k)
        if kind == hy.HAYATI_STEP:
            _flag(status, notes, index, (f"{row}.theta", f"{row}.alpha", f"{row}.beta", f"{nxt}.theta"),
                  f"{row}.a is within 3 sigma of 0: the direction theta of the crossing point is noise")
        elif k < table.n and alpha not in (0.0, math.pi):
            _flag(status, notes, index, (f"{row}.theta", f"{row}.alpha", f"{nxt}.theta"),
                  f"{row}.a is within 3 sigma of 0: theta may flip by pi and alpha change sign")
    keep = np.array([nm not in fixed for nm in names])
    cov, unit = None, table.length_unit or "length units"
    for k in range(table.n + 1):  # why an angle of a short crossing-point offset is fragile: sigma / a
        row, nxt = rows[k], (table.names[k] if k < table.n else "tool")
        a = values[index[f"{row}.a"]]
        if table.kinds[k] != hy.HAYATI_STEP or a >= 0.1 * L:
            continue
        flagged = [nm for nm in (f"{row}.theta", f"{row}.alpha", f"{row}.beta", f"{nxt}.theta")
                   if status[index[nm]] == "fragile" and notes.get(nm, "").endswith("median of its kind")]
        if not flagged:
            continue
        # The polar rule's theta turns every later frame and the next row's theta turns it back: the data
        # fix the crossing point and the frame after the step, not how the polar rule splits them.
        cov = _covariance(A, D, keep, sigma_u) if cov is None else cov
        cols = [index[f"{row}.{p}"] for p in ("theta", "a", "alpha", "beta")] + [index[f"{nxt}.theta"]]
        x, y, *_ = _cartesian(values[cols])
        sd = _cartesian_std(values, cov, cols, L)
        for nm in flagged:
            notes[nm] += (f": the crossing point of step {row} is {a / L:.2g} L off the axis, so its direction is "
                          f"known only to ~sigma / a; the data fix the point (x, y) = ({x:.6g}, {y:.6g}) "
                          f"+- ({sd[0]:.2g}, {sd[1]:.2g}) {unit} and the frame after the step to {sd[2:].max():.2g} rad")
    return ParameterTable(names, kinds, values, std_u * D, amp, tuple(status), notes)


def comparison(dh: DHModel, dh_params: ParameterTable, table: hy.HayatiModel, hayati_params: ParameterTable,
               actual: POEModel, Q) -> dict:
    """Standard D-H vs hayati on the calibrated robot: worst |d|, fragile counts, FK error relative to L at Q."""
    L = length_scale(actual)
    T = fk(actual, Q)

    def fk_err(T2):
        return float(np.max(np.linalg.norm(T2[:, :3, 3] - T[:, :3, 3], axis=-1)) / L)

    def worst_d(names, values):
        ds = [(abs(v), n) for n, v in zip(names, values) if n.endswith(".d") and not n.startswith("tool.")]
        return max(ds) if ds else (0.0, "")

    d_dh, d_hy = worst_d(dh_params.names, dh_params.values), worst_d(hayati_params.names, hayati_params.values)
    return {"dh": {"worst_d": d_dh[0], "worst_d_row": d_dh[1], "fragile": dh_params.fragile,
                   "fk_error": fk_err(dh_fk(dh, Q))},
            "hayati": {"worst_d": d_hy[0], "worst_d_row": d_hy[1], "fragile": hayati_params.fragile,
                       "fk_error": fk_err(hy.fk(table, Q))}}
