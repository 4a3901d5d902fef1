"""Uncertainty of calibrated tables: 1-sigma per D-H or hayati parameter, and which ones are fragile.

The fit identifies the POE model; a table is a re-parameterisation of it, so
its parameters' covariance is sigma^2 (A^T A)^+ with A the unit-free residual
Jacobian of the table's own parameters at the measured configurations (the
equations the POE model was fitted to).  A parameter is fragile when the
conversion, not the data, limits it: its uncertainty is more than
:data:`FRAGILE_AMPLIFICATION` times the median of its kind (angle or length)
in its table, or a sign rule picks it by noise.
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


def residual_jacobian(T, J, meas, weight, position_only):
    """Spatial-twist Jacobian (N, 6, p) -> Jacobian of :func:`poe2dh.calibration.solve.residual` (N * k, p).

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


def unit_free_covariance(A: np.ndarray, sigma: float):
    """(std (p,), null-space weight (p,)) of least-squares parameters with unit-free Jacobian A and noise sigma.

    The covariance is sigma^2 (A^T A)^+ over A's numerical range; a
    parameter with weight in the null space is not determined at all.
    """
    s, Vt, rank = _range(A)
    V = Vt[:rank].T
    std = sigma * np.sqrt(np.sum((V / s[:rank]) ** 2, axis=1))
    null = np.linalg.norm(Vt[rank:].T, axis=1) if rank < A.shape[1] else np.zeros(A.shape[1])
    return std, null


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
    std_u[keep], null[keep] = unit_free_covariance(A[:, keep] * D[keep], sigma_u)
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
    return residual_jacobian(fk(actual, meas.q), J, meas, w, position_only) / L, unit_scales(kinds, L)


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

    A D-H step keeps the D-H sign rule; its flip turns the frame after it by pi about z, which
    the next D-H row's theta (or the tool's) takes and every Hayati row before it passes on
    (x, y, alpha, beta change sign), so all of those are picked by noise with it.  A Hayati step
    has no rule to pick by noise: its (x, y, alpha, beta) are regular at coincident and
    near-coincident axes.  Fixed by convention: the position of the step into a prismatic joint
    (d, a of a D-H step; x, y of a Hayati step).
    """
    J, names, kinds = hayati_jacobian(table, meas.q)
    A, D = _residual_A(J, actual, meas, w, position_only, kinds, L)
    rows = ["base"] + list(table.names) + ["tool"]
    fixed = set()
    for i, t in enumerate(table.types):
        if t == PRISMATIC:
            fixed |= {f"{rows[i]}.{p}" for p in (("d", "a") if table.kinds[i] == hy.DH_STEP else ("x", "y"))}
    std_u, amp, status, notes = _classify(names, kinds, A, fixed, sigma_u, D)
    values = _values([table.base] + list(table.joints), table)
    index = {nm: i for i, nm in enumerate(names)}
    for k in range(table.n):  # the D-H steps into joints 1..n; the tool step (Lemma 4) has no sign rule
        kind, (_, _, alpha, _) = table.step(k)
        ia = index.get(f"{rows[k]}.a")
        if kind != hy.DH_STEP or status[ia] not in ("ok", "fragile") or alpha in (0.0, math.pi) \
                or abs(values[ia]) > 3 * std_u[ia] * D[ia]:
            continue
        why = f"{rows[k]}.a is within 3 sigma of 0: theta may flip by pi and alpha change sign"
        j = k + 1
        while j <= table.n and table.kinds[j] == hy.HAYATI_STEP:
            _flag(status, notes, index, [f"{rows[j]}.{p}" for p in hy.PARAMETERS[hy.HAYATI_STEP]],
                  f"{why}, which turns the frames after it by pi about z: x, y, alpha and beta change sign")
            j += 1
        _flag(status, notes, index, (f"{rows[k]}.theta", f"{rows[k]}.alpha", f"{rows[j]}.theta"), why)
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
