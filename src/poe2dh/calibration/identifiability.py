"""Identification Jacobians and the identifiability count (the paper's Key Finding 2).

Pose error convention, everywhere in this module: a change of the model's
parameters by ``dx`` changes the tool pose ``T(q)`` by the *spatial* twist
``xi = J(q) dx``, i.e. ``dT T^-1 = [xi]`` to first order, in the base frame,
angular part first.  Every column is the twist of one elementary motion
carried to the base frame by the adjoint of a partial product of the chain
(``Ad(P)``), so the Jacobians are analytic and cost one pass down the chain.

Two parameterisations:

* **POE** (:class:`POEChart`): each joint's normalised twist on its type's
  manifold (R: a line, 4; H: a line and a pitch, 5; P: a direction, 2), its
  scale (1) and the tool ``M`` (6): ``5h + 4r + 2t + n + 6 = C3`` parameters.
  The chart is itself a product of exponentials (see :class:`POEChart`), so
  the same analytic Jacobian serves identifiability (at ``x = 0``) and
  calibration (anywhere in the chart).
* **D-H** (:func:`dh_jacobian`): ``Hb`` (4), per joint ``theta, d, alpha, a``,
  the pitch of H joints and the scale, ``Ht`` (2); or a full 6-parameter base
  and tool in place of ``Hb`` and ``Ht``.
* **hayati** (:func:`hayati_jacobian`): the parallel-safe table, each step's
  4 parameters (D-H or Hayati), pitch, scale, ``Ht`` (2).  Measured: at parallel
  consecutive axes the standard D-H table loses one rank per pair and at
  coincident ones two; the hayati table loses none at either (its Hayati
  step carries the crossing point as Cartesian x, y, regular at the origin).

Numerical rank (:func:`numerical_rank`), scale-aware: the v rows are divided
by the model's length scale ``L`` (:func:`poe2dh.poe.length_scale`) and every
length-valued column (lengths, pitches) multiplied by ``L``, so the matrix is
unit-free and a model in mm and the same model in m give the same singular
values; the rank is the number of singular values above
``tol = max(rows, cols) * eps * sigma_max`` (the LAPACK/NumPy convention: a
direction below that is indistinguishable from rounding of the matrix itself).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import json
import math

import numpy as np

from poe2dh.calibration.jacobians import (chart_point, dh_jacobian, hayati_jacobian, poe_chart, poe_jacobian,
    scaled, unit_scales)
from poe2dh.core.dh import DHModel
from poe2dh.core.joints import EPS, HELICAL, PRISMATIC, REVOLUTE
from poe2dh.core.poe import POEModel, length_scale, sample_configurations
from poe2dh.textio.escape import visible

__all__ = ['numerical_rank', 'null_combinations', 'formula_counts', 'sample_configurations', 'generic_neighbour',
           'parallel_steps', 'axis_pair_costs', 'RankResult', 'IdentifiabilityReport', 'identifiability']


def numerical_rank(A: np.ndarray, s: np.ndarray | None = None) -> tuple[int, np.ndarray, float]:
    """(rank, singular values descending, tol) of a unit-free matrix; tol = max(rows, cols) * eps * sigma_max.

    ``s``: A's singular values when already computed.
    """
    s = np.linalg.svd(A, compute_uv=False) if s is None else s
    tol = max(A.shape) * EPS * (float(s[0]) if s.size else 0.0)
    return int(np.sum(s > tol)), s, tol


def null_basis(A: np.ndarray, rank: int) -> np.ndarray:
    """(p, p - rank) orthonormal basis of A's numerical null space (its last right singular vectors)."""
    _, _, Vt = np.linalg.svd(A, full_matrices=A.shape[0] < A.shape[1])  # only V is needed
    return Vt[rank:].T


def null_combinations(A: np.ndarray, rank: int, names, kinds, L: float) -> list[str]:
    """The parameter combinations that leave every pose unchanged, one string per null direction.

    A is the unit-free matrix of :func:`scaled`.  The null basis is brought to
    reduced echelon form: one pivot parameter per combination, absent from the
    others, picked by largest magnitude with base and tool entries counted at a
    tenth, so a combination names the joint parameter that the base or tool
    absorbs.  Shown in the parameters' own units (rad, length, length/rad),
    the pivot's coefficient +-1 and the first term positive: "x + 250 y" means
    changing x by e and y by 250 e moves no pose.
    """
    p = A.shape[1]
    if rank >= p:
        return []
    R = null_basis(A, rank)  # (p, m), unit-free coordinates
    m = R.shape[1]
    weight = np.array([0.1 if nm.startswith(("base.", "tool.")) else 1.0 for nm in names])
    pivots = []
    for col in range(m):
        cand = weight * np.abs(R[:, col])
        cand[pivots] = -1.0
        piv = int(np.argmax(cand))
        R[:, col] /= R[piv, col]
        for other in range(m):
            if other != col:
                R[:, other] -= R[piv, other] * R[:, col]
        pivots.append(piv)
    D = unit_scales(kinds, L)
    out = []
    for col in np.argsort(pivots):
        keep = np.flatnonzero(np.abs(R[:, col]) > 1e-8)  # unit-free size decides what is rounding
        c = R[keep, col] * D[keep] / D[pivots[col]]  # back to the parameters' own units, pivot 1
        c *= np.sign(c[0])  # a null direction's sign is arbitrary: show the first term positive
        out.append(_format_combination(zip(keep, c), names))
    return out


def _format_combination(terms, names) -> str:
    """[(index, coefficient)] -> 'a - 2.5 b + c' (coefficient 1 not written)."""
    text = ""
    for k, c in terms:
        mag = abs(c)
        coef = "" if abs(mag - 1.0) <= 1e-9 else f"{mag:.6g} "
        sign = "-" if c < 0 else "+"
        text += (f" {sign} " if text else ("-" if c < 0 else "")) + f"{coef}{names[k]}"
    return text


def formula_counts(types) -> dict:
    """Joint counts, C3 = 5h + 4r + 2t + n + 6 and C2 = 4r + 2t + 6 (H counted as R: pitch and scale held fixed)."""
    r = sum(t == REVOLUTE for t in types)
    t_ = sum(t == PRISMATIC for t in types)
    h = sum(t == HELICAL for t in types)
    n = len(types)
    return {"revolute": r, "prismatic": t_, "helical": h, "joints": n,
            "formula_count": 5 * h + 4 * r + 2 * t_ + n + 6, "formula_c2": 4 * (r + h) + 2 * t_ + 6}


@dataclass
class RankResult:
    """One parameterisation's identification Jacobian: parameter count, numerical rank and what is lost."""

    parameters: int
    rank: int
    singular_values: list
    tolerance: float
    unidentifiable: list = field(default_factory=list)

    @property
    def redundant(self) -> int:
        return self.parameters - self.rank


def _rank_result(J, kinds, names, L) -> RankResult:
    A = scaled(J, kinds, L)
    rank, s, tol = numerical_rank(A)
    combos = null_combinations(A, rank, names, kinds, L)
    return RankResult(A.shape[1], rank, [float(v) for v in s], float(tol), combos)


#: The parameterisations of the report: key -> (label, expected rank: "C3" or "C2").
BLOCKS = {
    "poe": ("POE: twists on their manifolds, scales, tool", "C3"),
    "poe_fixed": ("POE, pitch and scale fixed", "C2"),
    "dh": ("D-H at this table: base 4, joints, tool 2", "C3"),
    "hayati": ("hayati (parallel-safe) table at this robot", "C3"),
    "dh_fixed": ("D-H at this table, pitch and scale fixed", "C2"),
    "dh_full": ("D-H at this table, full 6+6 base and tool", "C3"),
    "dh_generic": ("D-H at a generic neighbour", "C3"),
    "dh_fixed_generic": ("D-H at a generic neighbour, pitch, scale fixed", "C2"),
    "dh_full_generic": ("D-H at a generic neighbour, full 6+6", "C3"),
}


#: Size of the random chart step to the generic neighbour (rad; lengths relative to L): far
#: above rounding, so no pair of axes stays parallel, small enough to keep the robot's shape.
GENERIC_STEP = 1e-2


@dataclass
class IdentifiabilityReport:
    """Counts and numerical ranks of the POE and D-H identification Jacobians of one robot.

    ``blocks`` maps each key of :data:`BLOCKS` to its :class:`RankResult`.  The
    D-H ranks are given at the robot's own table and at a generic neighbour
    (the model moved by a random chart step of :data:`GENERIC_STEP`): a table
    with parallel or coincident consecutive axes (alpha = 0 or pi, see
    :data:`PARALLEL_ANGLE`) is a
    singular point of the D-H parameterisation, where it loses rank; C3 is
    the maximum, reached at the generic neighbour.
    """

    input: str
    robot: str
    joint_types: str
    counts: dict
    length_scale: float
    length_unit: str
    samples: int
    seed: int
    blocks: dict
    parallel_steps: list = field(default_factory=list)
    conditioning: list = field(default_factory=list)  # the conversion's near-parallel warnings

    def expected(self, key: str) -> int:
        return self.counts["formula_count" if BLOCKS[key][1] == "C3" else "formula_c2"]

    def to_dict(self) -> dict:
        b = self.blocks
        d = {"input": self.input, "robot": self.robot, "joint_types": self.joint_types, **self.counts}
        for key in BLOCKS:
            d[f"{key}_parameter_count"] = b[key].parameters
            d[f"{key}_rank"] = b[key].rank
        d.update({"length_scale": self.length_scale, "length_unit": self.length_unit, "samples": self.samples,
                  "seed": self.seed, "rank_threshold": RANK_THRESHOLD_TEXT, "generic_step": GENERIC_STEP,
                  "parallel_steps": self.parallel_steps, "conditioning": self.conditioning,
                  "parameterisations": {k: {"label": BLOCKS[k][0], "parameters": r.parameters, "rank": r.rank,
                                            "expected": self.expected(k), "tolerance": r.tolerance,
                                            "singular_values": r.singular_values,
                                            "unidentifiable": r.unidentifiable} for k, r in b.items()}})
        return d

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2) + "\n"

    def to_text(self) -> str:
        c = self.counts
        u = self.length_unit or "length"
        lines = [
            f"identifiability {self.input}: {self.robot or 'robot'}, {c['joints']} joints ({self.joint_types}): "
            f"r = {c['revolute']}, t = {c['prismatic']}, h = {c['helical']}",
            f"C3 = 5h + 4r + 2t + n + 6 = {c['formula_count']};  "
            f"C2 = 4r + 2t + 6 = {c['formula_c2']} (pitch and scale held fixed, H counted as R)",
            f"identification Jacobian: spatial pose twist over {self.samples} random configurations "
            f"(seed {self.seed}); rank: {RANK_THRESHOLD_TEXT}, L = {self.length_scale:.6g} {u}",
            f"{'parameterisation':<50}{'params':>7}{'rank':>6}{'expected':>10}{'redundant':>11}"
            f"{'smallest kept sv':>18}{'next sv':>10}",
        ]
        for key, r in self.blocks.items():
            s = r.singular_values
            kept = f"{s[r.rank - 1]:.3g}" if r.rank else "-"
            nxt = f"{s[r.rank]:.3g}" if r.rank < len(s) else "-"
            lines.append(f"{BLOCKS[key][0]:<50}{r.parameters:>7}{r.rank:>6}{self.expected(key):>10}"
                         f"{r.redundant:>11}{kept:>18}{nxt:>10}")
        lines.append(f"(singular values of the unit-free Jacobian; largest {self.blocks['poe'].singular_values[0]:.3g} "
                     f"for POE; generic neighbour: random chart step {GENERIC_STEP:g})")
        if self.parallel_steps:
            lines.append("this table has parallel or coincident consecutive z-axes, singular points of the D-H "
                         "parameterisation: " + "; ".join(self.parallel_steps))
            lines.append(f"rank at this table: standard D-H {self.blocks['dh'].rank}, hayati "
                         f"{self.blocks['hayati'].rank} (C3 = {c['formula_count']}); what each pair costs:")
            lines += [f"  {cost}" for cost in axis_pair_costs(self.parallel_steps)]
        for msg in self.conditioning:
            lines.append(f"near-parallel (the D-H rank may fall below the exact one): {msg}")
        for key in ("poe", "dh", "hayati", "dh_full_generic"):
            r = self.blocks[key]
            if r.unidentifiable:
                lines.append(f"unidentifiable combinations, {BLOCKS[key][0]} (units rad, {u}, {u}/rad; "
                             "each leaves every pose unchanged):")
                lines += [f"  {combo}" for combo in r.unidentifiable]
        full = self.blocks["dh_full_generic"]
        lines.append(f"restricted base/tool: a full 6-parameter base and tool give {full.parameters} D-H parameters "
                     f"but rank {full.rank} (C3 = {c['formula_count']}): {full.redundant} redundant, so only 4 "
                     "base (Hb) and 2 tool (Ht) parameters are identifiable")
        return "\n".join(map(visible, lines)) + "\n"


RANK_THRESHOLD_TEXT = ("singular values of the unit-free Jacobian (v rows / L, length columns * L) "
                       "above max(rows, cols) * eps * sigma_max")


def generic_neighbour(model: POEModel, rng: np.random.Generator, step: float = GENERIC_STEP) -> POEModel:
    """The model moved by a random chart step: every coordinate N(0, step) rad, or step * L for lengths."""
    chart = poe_chart(model)
    x = step * rng.standard_normal(chart.size) * unit_scales(chart.kinds, length_scale(model))
    return chart_point(chart, x)


#: Consecutive z-axes within this angle (rad) of parallel, and a common normal shorter than this
#: times L, count as parallel / coincident: the D-H Jacobian's singular value of such a pair is of
#: the order of the angle, below the rank threshold well before this.
PARALLEL_ANGLE = 1e-9


def parallel_steps(dh: DHModel, L: float) -> list[str]:
    """The D-H steps whose two z-axes are parallel (alpha within PARALLEL_ANGLE of 0 or pi); 'coincident' when also a ~ 0."""
    rows = [("base -> " + dh.names[0], dh.base)]
    rows += [(f"{dh.names[i]} -> " + (dh.names[i + 1] if i + 1 < dh.n else "tool"), dh.joints[i])
             for i in range(dh.n)]
    out = []
    for label, (_, _, alpha, a) in rows:
        off = min(abs(alpha), abs(math.pi - abs(alpha)))
        if off <= PARALLEL_ANGLE:
            kind = "coincident" if abs(a) <= PARALLEL_ANGLE * L else "parallel"
            out.append(f"{label} ({kind}" + (f", {off:.2g} rad off" if off else "") + ")")
    return out


#: Rank lost per pair of consecutive z-axes, (standard D-H, hayati): measured over random chains
#: (tests/test_hayati_calibration.py).  Parallel: Tz(d) and the next row's Tz act along one axis
#: in a D-H step, while a Hayati step has no d.  Coincident: also the D-H step's theta (the
#: common normal's direction, undefined) merges with the next row's theta; a Hayati step's
#: crossing point (x, y) = (0, 0) is a regular point and nothing in it turns about z.
PAIR_COST = {"parallel": (1, 0), "coincident": (2, 0)}


def axis_pair_costs(steps: list[str]) -> list[str]:
    """One line per parallel or coincident step of :func:`parallel_steps`: the rank each convention loses there."""
    out = []
    for step in steps:
        kind = "coincident" if "(coincident" in step else "parallel"
        dh, hy = PAIR_COST[kind]
        out.append(f"{step.split(' (')[0]}: {kind}, costs the standard D-H table {dh} rank{'s' if dh != 1 else ''}"
                   f", the hayati table {hy}")
    return out


def _tick(progress, result):
    if progress is not None:
        progress(1)
    return result


def identifiability(model: POEModel, samples: int = 100, seed: int = 0, lower=None, upper=None,
                    dh: DHModel | None = None, input_name: str = "", progress=None) -> IdentifiabilityReport:
    """Ranks of the POE and D-H identification Jacobians of ``model`` over random configurations.

    ``dh`` is the model's D-H table (default: converted from the model); joint limits,
    when given, bound the sampled configurations (uniform, ``seed``); ``progress``, if
    given, is called with 1 after each Jacobian's rank (a progress bar).
    """
    from poe2dh.conversion.standard import poe_conversion, poe_to_dh

    notes = []
    if dh is None:
        conv = poe_conversion(model, warn=False)
        dh, notes = conv.dh, conv.warnings()
    rng = np.random.default_rng(seed)
    Q = sample_configurations(model, samples, rng, lower, upper)
    L = length_scale(model)
    dh_generic = poe_to_dh(generic_neighbour(model, rng), warn=False)

    def poe_rank(pitch, scale):
        chart = poe_chart(model, pitch=pitch, scale=scale)
        return _tick(progress, _rank_result(poe_jacobian(chart, Q), chart.kinds, chart.names, L))

    def dh_rank(table, **kw):
        J, names, kinds = dh_jacobian(table, Q, **kw)
        return _tick(progress, _rank_result(J, kinds, names, L))

    from poe2dh.conversion.hayati import poe_to_hayati

    blocks = {"poe": poe_rank(True, True), "poe_fixed": poe_rank(False, False)}
    J, names, kinds = hayati_jacobian(poe_to_hayati(model), Q)
    blocks["hayati"] = _rank_result(J, kinds, names, L)
    for suffix, table in (("", dh), ("_generic", dh_generic)):
        blocks["dh" + suffix] = dh_rank(table)
        blocks["dh_fixed" + suffix] = dh_rank(table, pitch=False, scale=False)
        blocks["dh_full" + suffix] = dh_rank(table, base="full", tool="full")
    blocks = {k: blocks[k] for k in BLOCKS}
    return IdentifiabilityReport(input_name, model.robot, "".join(model.types), formula_counts(model.types), L,
                                 model.length_unit, samples, seed, blocks, parallel_steps(dh, L), notes)
