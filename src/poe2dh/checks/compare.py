"""Are two models the same robot?  FK of A vs FK of B at random configurations, same joint order.

Both models are base-form POE (any input reads into one), so the test is
independent of how either was written down (URDF, POE, D-H in either
convention).  Optionally a constant base transform X and/or tool transform
Y is factored out first, ``T_A(q) = X T_B(q) Y``, fitted by least squares
(Gauss-Newton on SE(3); both free: started from the hand-eye solution of
``A_k A_0^-1 X = X B_k B_0^-1``).  Lengths are compared in A's unit: B is
converted when both units are known.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace
import math

import numpy as np

from poe2dh.core import lie, poe as poe_mod
from poe2dh.core.joints import PRISMATIC
from poe2dh.core.poe import POEModel, length_scale, normalised
from poe2dh.core.units import METRES_PER, scale_poe
from poe2dh.errors import InputError
from poe2dh.textio.escape import visible
from poe2dh.formats.urdf.reader import rpy_of

__all__ = ['Comparison', 'compare_models', 'compare_sources', 'DEFAULT_TOLERANCE']


DEFAULT_TOLERANCE = 1e-9


@dataclass
class Comparison:
    """The figures of a comparison; lengths in A's unit, angles in rad."""

    a: str
    b: str
    n_a: int
    n_b: int
    types_a: str
    types_b: str
    length_unit: str
    unit_note: str
    samples: int
    seed: int
    reach: float
    tolerance: float
    free_base: bool
    free_tool: bool
    max_position: float = math.nan
    rms_position: float = math.nan
    max_rotation: float = math.nan
    base: list | None = None   # X, 4x4, T_A = X T_B Y
    tool: list | None = None   # Y, 4x4
    joints: list = field(default_factory=list)  # per joint: axis angle, axis distance, pitch and scale differences
    names_differ: bool = False
    chain_a: list = field(default_factory=lambda: ["", ""])  # [base link, tip link] each side used
    chain_b: list = field(default_factory=lambda: ["", ""])
    # Where one side is a standard (or modified) D-H table of a robot with near-parallel axes, the table is
    # held to the documented conversion bound, as verify holds it: which side, the bound, and why.
    dh_table: str = ""  # "A" or "B", or "" (no side is such a table, or no near-parallel step limits it)
    dh_bound: float = 0.0  # position bound relative to the reach
    dh_rotation_bound: float = 0.0  # rad
    dh_limits: list = field(default_factory=list)

    @property
    def max_position_relative(self) -> float:
        return self.max_position / self.reach

    @property
    def position_tolerance(self) -> float:
        return max(self.tolerance, self.dh_bound) if self.dh_limits else self.tolerance

    @property
    def rotation_tolerance(self) -> float:
        return max(self.tolerance, self.dh_rotation_bound) if self.dh_limits else self.tolerance

    @property
    def same(self) -> bool:
        return (self.n_a == self.n_b and self.max_position_relative <= self.position_tolerance
                and self.max_rotation <= self.rotation_tolerance)

    @property
    def within_bound_only(self) -> bool:
        """The same robot, but only to the documented D-H bound (not to the tolerance)."""
        return self.same and (self.max_position_relative > self.tolerance or self.max_rotation > self.tolerance)

    def bound_lines(self) -> list[str]:
        """Why a D-H table is held to its documented bound, and the exact alternative."""
        if not self.dh_limits:
            return []
        side = self.a if self.dh_table == "A" else self.b
        return ([f"{self.dh_table} ({side}) is a standard D-H table of a robot with near-parallel axes: held, as "
                 f"verify holds it, to the documented conversion bound {self.dh_bound:.3g} x reach, "
                 f"{self.dh_rotation_bound:.3g} rad, where no standard D-H table meets the tolerance:"]
                + [f"  {x}" for x in self.dh_limits]
                + ["the parallel-safe table is exact on this robot: write it with 'poe2dh convert MODEL "
                   "--convention hayati' (any machine format) and compare that"])

    def verdict(self) -> str:
        if self.n_a != self.n_b:
            return f"DIFFERENT: {self.a} has {self.n_a} joints, {self.b} has {self.n_b}"
        u = f" {self.length_unit}" if self.length_unit else ""
        what = ("SAME robot to its documented D-H bound" if self.within_bound_only else "SAME robot") \
            if self.same else "DIFFERENT"
        factored = [w for w, on in (("base", self.free_base), ("tool", self.free_tool)) if on]
        after = f" after factoring out a constant {' and '.join(factored)}" if factored else ""
        held = (f"; {self.dh_table} held to its documented D-H bound {self.dh_bound:.3g} x reach, "
                f"{self.dh_rotation_bound:.3g} rad") if self.dh_limits else ""
        return (f"{what}{after}: max FK difference {self.max_position:.3g}{u} "
                f"({self.max_position_relative:.3g} x reach), {self.max_rotation:.3g} rad over {self.samples} "
                f"configurations (tolerance {self.tolerance:g}{held})")

    def to_text(self) -> str:
        u = self.length_unit or "length"
        lines = [self.verdict(), f"chains: A {self._chain(self.chain_a)}; B {self._chain(self.chain_b)}"]
        if not self.same and self.chain_a[1] != self.chain_b[1] and all(self.chain_a + self.chain_b):
            lines.append(f"note: the tip links differ (A {self.chain_a[1]!r}, B {self.chain_b[1]!r}); "
                         "pass --tip (and --tip-b) to compare the same chain")
        if self.n_a != self.n_b:
            return "\n".join(map(visible, lines)) + "\n"
        lines.append(f"A: {self.a} ({self.types_a}); B: {self.b} ({self.types_b}); "
                     f"same joint order, q in each model's own units")
        if self.unit_note:
            lines.append(f"units: {self.unit_note}")
        if self.names_differ:
            lines.append("note: the joint names differ; joints are matched by position in the chain")
        lines += self.bound_lines()
        lines.append(f"reach (A's length scale): {self.reach:.6g} {u}; position difference max {self.max_position:.3g} "
                     f"{u}, rms {self.rms_position:.3g} {u}; rotation difference max {self.max_rotation:.3g} rad")
        for label, T in (("base X", self.base), ("tool Y", self.tool)):
            if T is not None:
                lines.append(f"{label} (T_A = X T_B Y): {_pose_text(np.array(T), u)}")
        if not self.same:
            lines.append("joint axes at q = 0 in A's base frame (B after the base transform), A vs B:")
            lines.append(f"  {'joint':<6}{'axis angle [rad]':>18}{'axis distance':>16}{'pitch diff':>14}{'scale diff':>14}")
            for j in self.joints:
                lines.append(f"  {j['joint']:<6}{j['angle']:>18.3g}{j['distance']:>16.3g}{j['pitch']:>14.3g}"
                             f"{j['scale']:>14.3g}")
        return "\n".join(map(visible, lines)) + "\n"

    @staticmethod
    def _chain(c) -> str:
        return f"{c[0] or '(base)'} -> {c[1] or '(tip)'}"

    def to_dict(self) -> dict:
        d = asdict(self)
        d.update(same=self.same, verdict=self.verdict(), max_position_relative=self.max_position_relative,
                 within_bound_only=self.within_bound_only, position_tolerance=self.position_tolerance,
                 rotation_tolerance=self.rotation_tolerance,
                 exact_alternative="--convention hayati" if self.dh_limits else "")
        return d


def _pose_text(T: np.ndarray, unit: str) -> str:
    xyz = ", ".join(f"{x + 0.0:.6g}" for x in T[:3, 3])
    rpy = ", ".join(f"{x + 0.0:.6g}" for x in rpy_of(T[:3, :3]))
    angle = float(np.linalg.norm(lie.log3(T[:3, :3])))
    return f"xyz = ({xyz}) {unit}, rpy = ({rpy}) rad (rotation {angle:.6g} rad)"


def _rescale(model: POEModel, k: float, unit: str) -> POEModel:
    """The same robot with lengths multiplied by k (v of every twist, M's translation)."""
    return scale_poe(model, k, unit or model.length_unit)


def _residuals(TA, TB, X, Y, L):
    """(N, 6) residual of X TB Y against TA: position / L and rotation log, in A's tool frame."""
    E = lie.inv(TA) @ X @ TB @ Y
    return np.concatenate([E[:, :3, 3] / L, lie.log3(E[:, :3, :3])], axis=1)


def _fit(TA, TB, free_base, free_tool, L):
    """Least-squares X, Y (identity when not free) with T_A ~ X T_B Y."""
    X, Y = np.eye(4), np.eye(4)
    if free_base and not free_tool:
        X = TA[0] @ lie.inv(TB[0])
    elif free_tool and not free_base:
        Y = lie.inv(TB[0]) @ TA[0]
    elif free_base and free_tool:
        X = _hand_eye(TA, TB)
        Y = lie.inv(TB[0]) @ lie.inv(X) @ TA[0]
    if not (free_base or free_tool):
        return X, Y
    # Gauss-Newton with right perturbations X exp(dx), Y exp(dy); lstsq takes the minimum-norm step,
    # so a gauge freedom (e.g. a SCARA's base and tool sliding together along z) does no harm.
    h = 1e-7
    for _ in range(30):
        r0 = _residuals(TA, TB, X, Y, L).ravel()
        cols = []
        for which, on in ((0, free_base), (1, free_tool)):
            if not on:
                continue
            for k in range(6):
                d = np.zeros(6)
                d[k] = h * (L if k >= 3 else 1.0)
                Xp = X @ lie.exp(d) if which == 0 else X
                Yp = Y @ lie.exp(d) if which == 1 else Y
                cols.append((_residuals(TA, TB, Xp, Yp, L).ravel() - r0) / h)
        J = np.column_stack(cols)
        step = np.linalg.lstsq(J, -r0, rcond=None)[0]
        cost = float(r0 @ r0)
        for _halving in range(20):  # a step that does not lower the cost is halved (models far apart)
            Xn, Yn = _apply(X, Y, step, free_base, free_tool, L)
            r = _residuals(TA, TB, Xn, Yn, L).ravel()
            if float(r @ r) <= cost:
                break
            step = step / 2
        else:
            break
        X, Y = Xn, Yn
        if np.abs(step).max() < 1e-14:
            break
    return X, Y


def _apply(X, Y, step, free_base, free_tool, L):
    k = 0
    for which, on in ((0, free_base), (1, free_tool)):
        if not on:
            continue
        d = step[k:k + 6].copy()
        d[3:] *= L
        if which == 0:
            X = X @ lie.exp(d)
        else:
            Y = Y @ lie.exp(d)
        k += 6
    return X, Y


def _hand_eye(TA, TB):
    """X of A_k A_0^-1 X = X B_k B_0^-1 (Park & Martin): rotation from the rotation axes, then translation."""
    A = TA[1:] @ lie.inv(TA[0])[None]
    B = TB[1:] @ lie.inv(TB[0])[None]
    a, b = lie.log3(A[:, :3, :3]), lie.log3(B[:, :3, :3])
    H = b.T @ a
    U, _, Vt = np.linalg.svd(H)
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(Vt.T @ U.T))])
    R = Vt.T @ D @ U.T
    # (R_A - I) t = R t_B - t_A, stacked
    C = (A[:, :3, :3] - np.eye(3)).reshape(-1, 3)
    rhs = (np.einsum("ij,nj->ni", R, B[:, :3, 3]) - A[:, :3, 3]).reshape(-1)
    t = np.linalg.lstsq(C, rhs, rcond=None)[0]
    X = np.eye(4)
    X[:3, :3], X[:3, 3] = R, t
    return X


def _joint_table(A: POEModel, B: POEModel, X: np.ndarray) -> list[dict]:
    """Per joint: angle between the axis directions, distance between the axis lines, pitch and scale differences."""
    xa, sa, ha = normalised(A)
    Bx = replace(B, twists=lie.adjoint_apply(X[None], B.twists), M=X @ B.M)
    xb, sb, hb = normalised(Bx)
    out = []
    for i in range(A.n):
        pa, pb = A.types[i] == PRISMATIC, B.types[i] == PRISMATIC
        if pa != pb:
            out.append(dict(joint=str(i + 1), angle=math.nan, distance=math.nan, pitch=math.nan,
                            scale=float(sb[i] - sa[i])))
            continue
        ua, ub = (xa[i, 3:], xb[i, 3:]) if pa else (xa[i, :3], xb[i, :3])
        angle = math.atan2(float(np.linalg.norm(np.cross(ua, ub))), float(ua @ ub))
        dist = 0.0
        if not pa:
            ra, rb = np.cross(ua, xa[i, 3:]), np.cross(ub, xb[i, 3:])  # foot points of the axis lines
            n = np.cross(ua, ub)
            if np.linalg.norm(n) < 1e-12:
                dist = float(np.linalg.norm(np.cross(rb - ra, ua)))
            else:
                dist = abs(float((rb - ra) @ n)) / float(np.linalg.norm(n))
        out.append(dict(joint=str(i + 1), angle=angle, distance=dist, pitch=float(hb[i] - ha[i]),
                        scale=float(sb[i] - sa[i])))
    return out


def _unit_factor(ua: str, ub: str) -> tuple[float, str]:
    """Factor taking B's lengths to A's unit, and a note for the report."""
    if ua == ub:
        return 1.0, ""
    if ua in METRES_PER and ub in METRES_PER:
        return METRES_PER[ub] / METRES_PER[ua], f"B converted from {ub} to {ua}"
    if not ua or not ub:
        known = ua or ub
        return 1.0, f"one model does not state its unit; both taken as {known}"
    raise InputError(f"cannot compare lengths in {ua!r} with lengths in {ub!r} (known units: "
                     f"{', '.join(sorted(METRES_PER))})")


def compare_models(A: POEModel, B: POEModel, lower=None, upper=None, free_base: bool = False,
                   free_tool: bool = False, samples: int = 1000, seed: int = 0,
                   tolerance: float | None = None, labels=("A", "B"), dh_table: str = "") -> Comparison:
    """FK of A vs FK of B (base-form POE, same joint order) at random q in [lower, upper] (default +-pi, P: +-L/2).

    ``dh_table`` "A" or "B": that side is a standard or modified D-H table of the other; where the other's
    near-parallel axes put the tolerance out of reach of any such table, the table is held to the
    documented conversion bound of the other's model (as verify holds it)."""
    if samples < 1:
        raise InputError(f"--samples must be a positive integer, got {samples}")
    tol = DEFAULT_TOLERANCE if tolerance is None else float(tolerance)
    if not (tol > 0 and math.isfinite(tol)):
        raise InputError(f"--tolerance must be a positive number, got {tolerance}")
    k, note = _unit_factor(A.length_unit, B.length_unit)
    B = _rescale(B, k, A.length_unit or B.length_unit)
    L = length_scale(A)
    res = Comparison(labels[0], labels[1], A.n, B.n, "".join(A.types), "".join(B.types),
                     A.length_unit or B.length_unit, note, samples, seed, L, tol, free_base, free_tool,
                     names_differ=tuple(A.names) != tuple(B.names),
                     chain_a=[A.base_link or "", A.tip_link or ""], chain_b=[B.base_link or "", B.tip_link or ""])
    if A.n != B.n:
        return res
    if dh_table in ("A", "B"):
        _hold_to_bound(res, B if dh_table == "A" else A, dh_table)
    if lower is None or upper is None:
        half = np.array([0.5 * L if t == PRISMATIC else math.pi for t in A.types])
        lower, upper = -half, half
    rng = np.random.default_rng(seed)
    # the samplers' draw, limits beyond their bound clipped to it (with a note)
    Q = poe_mod.sample_configurations(A, samples, rng, lower, upper)
    Q[0] = 0.0  # q = 0 first: the fit's starting point
    TA, TB = poe_mod.fk(A, Q), poe_mod.fk(B, Q)
    X, Y = _fit(TA, TB, free_base, free_tool, L)
    E = lie.inv(TA) @ X @ TB @ Y
    dp = np.linalg.norm(E[:, :3, 3], axis=1)  # |p_A - p_B| (E's translation is it, seen from A's tool)
    rot = np.linalg.norm(lie.log3(E[:, :3, :3]), axis=1)
    res.max_position = float(dp.max())
    res.rms_position = float(np.sqrt(np.mean(dp ** 2)))
    res.max_rotation = float(rot.max())
    if free_base:
        res.base = [[float(x) + 0.0 for x in row] for row in X]
    if free_tool:
        res.tool = [[float(x) + 0.0 for x in row] for row in Y]
    res.joints = _joint_table(A, B, X)
    return res


def _hold_to_bound(res: Comparison, model: POEModel, side: str) -> None:
    """Fill res.dh_*: the documented bound of model's standard D-H conversion, where near-parallel steps
    put res.tolerance out of reach of any standard D-H table (verify's rule)."""
    from poe2dh.conversion.standard import poe_conversion, error_bound, limiting_steps, rotation_bound

    conv = poe_conversion(model, warn=False)
    limits = limiting_steps(conv, res.tolerance)
    if limits:
        res.dh_table, res.dh_limits = side, limits
        res.dh_bound, res.dh_rotation_bound = error_bound(conv) / conv.length_scale, rotation_bound(conv)


#: The comment every URDF poe2dh writes from a D-H table begins with (a hayati one says 'parallel-safe').
_DH_URDF = "Generated by poe2dh: every link frame is a D-H frame"


def holds_dh_table(src) -> bool:
    """Is this source a standard or modified D-H table (a table file, or an MJCF, SDF or URDF poe2dh wrote from one)?"""
    if getattr(src, "dh", None) is not None:
        return True
    chain = getattr(src, "chain", None)
    head = (getattr(chain, "urdf_text", "") or getattr(chain, "sdf_text", "") or "")[:4096]
    return _DH_URDF in head and "parallel-safe" not in head


def compare_sources(sa, sb, **kw) -> Comparison:
    """Compare two inputs.Source; q is sampled within the URDF joint limits of A (or else B) when known.

    A side that is a standard or modified D-H table (:func:`holds_dh_table`) while the other is not is held to
    the other's documented D-H bound where near-parallel axes limit every such table."""
    lower = upper = None
    for s in (sa, sb):
        chain = getattr(s, "chain", None)
        if chain is not None and chain.model.n == sa.model.n == sb.model.n:
            lower, upper = chain.lower, chain.upper
            break
    tables = [holds_dh_table(sa), holds_dh_table(sb)]
    side = "B" if tables == [False, True] else "A" if tables == [True, False] else ""
    return compare_models(sa.model, sb.model, lower, upper, labels=(sa.path, sb.path), dh_table=side, **kw)
