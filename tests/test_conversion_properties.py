"""Property tests of POE <-> general D-H conversion (SPEC sections 1-3).

Chains of 1-12 joints (R, P, H), random scales in [0.5, 2], random pitches,
random tool pose, in three families:

* ``random``: directions uniform on the sphere, points uniform in a cube;
  consecutive axes that happen to be nearly (not exactly) parallel are
  excluded, since their conditioning is the subject of test_near_parallel.py;
* ``aligned``: "real robot" geometry: directions from +-x/+-y/+-z, points on a
  small integer grid (re-used often, so parallel, anti-parallel, intersecting
  and coincident consecutive axes are common), tool z parallel or coincident
  with the last axis, consecutive prismatic joints; left axis-aligned;
* ``robot``: the same, the whole robot turned by a random rotation and moved,
  so exact parallelism is no longer axis-aligned in float64;

and every family at length units 1e-3 and 1e3 as well as 1 (mm vs m).

A geometry is kept as lines (unit direction, point, pitch, scale) and the
POE model is built from it: R/H twist ``s (w, -w x r + h w)``, P ``s (0, u)``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import poe2dh
from poe2dh import ConditioningWarning
from poe2dh.core import dh as dhmod
from poe2dh.core import poe

PI = math.pi
AXES = [np.array(v, dtype=float) for v in
        ([1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1])]
FAMILIES = ["random", "aligned", "robot"]
UNITS = [1.0, 1e-3, 1e3]
N_Q = 48

FAST = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
MEDIUM = settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])


# --------------------------------------------------------------------------- geometry
@dataclass(frozen=True)
class Geometry:
    """Joint lines and tool, independent of the model built from them."""

    types: tuple
    dirs: np.ndarray  # (n, 3) unit directions (P: direction of travel)
    points: np.ndarray  # (n, 3) a point of each R/H axis (ignored for P)
    pitches: np.ndarray  # (n,) length per radian (0 for R and P)
    scales: np.ndarray  # (n,)
    M: np.ndarray  # (4, 4) tool pose at q = 0
    unit: float  # the family's length unit
    family: str
    seed: int  # for q

    @property
    def n(self) -> int:
        return len(self.types)

    def twists(self) -> np.ndarray:
        out = np.empty((self.n, 6))
        for i, t in enumerate(self.types):
            u = self.dirs[i]
            if t == "P":
                out[i] = self.scales[i] * np.concatenate([np.zeros(3), u])
            else:
                out[i] = self.scales[i] * np.concatenate([u, -np.cross(u, self.points[i]) + self.pitches[i] * u])
        return out

    def model(self) -> poe.POEModel:
        return poe.POEModel(self.twists(), self.M, self.types, names=tuple(f"j{i + 1}" for i in range(self.n)))

    def scaled(self, k: float) -> "Geometry":
        """The same robot with every length times k (P twists unchanged: q is a length)."""
        M = self.M.copy()
        M[:3, 3] *= k
        return replace(self, points=self.points * k, pitches=self.pitches * k, M=M, unit=self.unit * k)

    def moved(self, R: np.ndarray, t: np.ndarray) -> "Geometry":
        """The whole robot turned by R and translated by t (the base frame stays put)."""
        G = np.eye(4)
        G[:3, :3], G[:3, 3] = R, t
        return replace(self, dirs=self.dirs @ R.T, points=self.points @ R.T + t, M=G @ self.M, family="robot")

    def q(self, N: int = N_Q) -> np.ndarray:
        """Random q with |s q| <= pi for R/H and |s q| <= unit for P."""
        g = np.random.default_rng(self.seed)
        q = g.uniform(-1.0, 1.0, (N, self.n))
        for i, t in enumerate(self.types):
            q[:, i] *= (self.unit if t == "P" else PI) / self.scales[i]
        q[0] = 0.0
        return q

    def travel(self) -> float:
        """Largest prismatic displacement q can produce (0 without P joints)."""
        return self.unit if "P" in self.types else 0.0


def quat_rotation(a, b, c, d) -> np.ndarray:
    n = math.sqrt(a * a + b * b + c * c + d * d)
    if n < 1e-3:
        a, b, c, d, n = 1.0, 0.0, 0.0, 0.0, 1.0
    a, b, c, d = a / n, b / n, c / n, d / n
    return np.array([
        [a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)],
        [2 * (b * c + a * d), a * a - b * b + c * c - d * d, 2 * (c * d - a * b)],
        [2 * (b * d - a * c), 2 * (c * d + a * b), a * a - b * b - c * c + d * d],
    ])


unit_floats = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)
rotations = st.tuples(unit_floats, unit_floats, unit_floats, unit_floats).map(lambda q: quat_rotation(*q))
joint_types = st.sampled_from(["R", "R", "P", "H"])
scales = st.floats(0.5, 2.0)
seeds = st.integers(0, 2**32 - 1)


@st.composite
def sphere_dirs(draw):
    """Uniform on the sphere (Archimedes: z uniform, azimuth uniform)."""
    z = draw(unit_floats)
    phi = draw(st.floats(-PI, PI))
    r = math.sqrt(max(0.0, 1.0 - z * z))
    return np.array([r * math.cos(phi), r * math.sin(phi), z])


def _sine(u, v) -> float:
    return float(np.linalg.norm(np.cross(u, v)))


@st.composite
def random_geometry(draw, unit: float = 1.0):
    n = draw(st.integers(1, 12))
    types = tuple(draw(joint_types) for _ in range(n))
    dirs = np.array([draw(sphere_dirs()) for _ in range(n)])
    points = np.array([[draw(unit_floats) for _ in range(3)] for _ in range(n)])
    pitches = np.array([draw(unit_floats) * 0.5 if t == "H" else 0.0 for t in types])
    sc = np.array([draw(scales) for _ in range(n)])
    M = np.eye(4)
    M[:3, :3] = draw(rotations)
    M[:3, 3] = [draw(unit_floats) for _ in range(3)]
    # Consecutive z-lines (base z, joint axes, tool z) either parallel within
    # rounding or at least 1e-2 rad apart: no accidental near-parallel pairs.
    chain = [np.array([0.0, 0, 1])] + list(dirs) + [M[:3, 2]]
    for u, v in zip(chain, chain[1:]):
        s = _sine(u, v)
        assume(s <= 1e-15 or s >= 1e-2)
    g = Geometry(types, dirs, points, pitches, sc, M, 1.0, "random", draw(seeds))
    # A robot has an extent: not every axis and the tool within 0.05 units of
    # the base origin.  (Robots that are all at the origin are pinned down in
    # TestRegressions; below ~1e-13 units length_scale deliberately treats a
    # distance as rounding, so the SPEC's L is not reproduced there.)
    assume(_geometric_length_scale(g) >= 0.05)
    return g.scaled(unit) if unit != 1.0 else g


@st.composite
def aligned_geometry(draw, unit: float = 1.0):
    """Axis-aligned robot on an integer grid (lengths are integers times unit)."""
    n = draw(st.integers(1, 12))
    types, dirs, points = [], [], []
    prev_dir, prev_pt = AXES[4], np.zeros(3)
    for i in range(n):
        t = draw(st.sampled_from(["R", "R", "P", "H"] if i == 0 or types[-1] != "P" else ["P", "P", "R", "H"]))
        rel = draw(st.sampled_from(["new", "same", "anti"]))
        u = prev_dir.copy() if rel == "same" else -prev_dir if rel == "anti" else AXES[draw(st.integers(0, 5))]
        where = draw(st.sampled_from(["grid", "same_point", "on_line"]))
        if where == "grid":
            p = np.array([draw(st.integers(-1, 1)) for _ in range(3)], dtype=float)
        elif where == "same_point":
            p = prev_pt.copy()
        else:
            p = prev_pt + draw(st.integers(-2, 2)) * prev_dir
        types.append(t)
        dirs.append(u)
        points.append(p)
        prev_dir = u
        if t != "P":
            prev_pt = p
    pitches = np.array([draw(st.sampled_from([-0.5, -0.25, 0.125, 0.5, 1.0])) if t == "H" else 0.0 for t in types])
    sc = np.array([draw(scales) for _ in range(n)])
    # tool: z along +-(last axis); origin on that axis (coincident) or off it (parallel)
    z = draw(st.sampled_from([1.0, -1.0])) * dirs[-1]
    xs = [a for a in AXES if abs(a @ z) == 0.0]
    x = xs[draw(st.integers(0, len(xs) - 1))]
    M = np.eye(4)
    M[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    base = points[-1] if types[-1] != "P" else np.array([draw(st.integers(-1, 1)) for _ in range(3)], float)
    along = draw(st.integers(-2, 2)) * z
    off = np.array([draw(st.integers(-1, 1)) for _ in range(3)], float) if draw(st.booleans()) else np.zeros(3)
    off = off - (off @ z) * z  # perpendicular offset only
    M[:3, 3] = base + along + off
    g = Geometry(tuple(types), np.array(dirs), np.array(points), pitches, sc, M, 1.0, "aligned", draw(seeds))
    return g.scaled(unit) if unit != 1.0 else g


def _base_step_ok(g: Geometry) -> bool:
    """Joint 1's axis parallel to the base z within rounding, or >= 0.1 rad from it.

    The motion can tilt joint 1 slightly off the base z-axis; that pair is then
    near-parallel (|d| ~ 1/angle, the subject of test_near_parallel.py), puts
    every later frame origin far out (and rightly warns), and is not what this
    family is about.
    """
    s = _sine(np.array([0.0, 0, 1]), g.dirs[0])
    return s <= 1e-15 or s >= 0.1


@st.composite
def moved_aligned(draw):
    g = draw(aligned_geometry(1.0))
    R = draw(rotations)
    t = np.array([draw(st.floats(-2.0, 2.0)) for _ in range(3)])
    moved = g.moved(R, t)
    assume(_base_step_ok(moved))
    # a robot has an extent (see random_geometry; degenerate cases: TestRegressions)
    assume(_geometric_length_scale(moved) >= 0.5)
    return g, moved


@st.composite
def robot_geometry(draw, unit: float = 1.0):
    _, g = draw(moved_aligned())
    return g.scaled(unit) if unit != 1.0 else g


def geometries(family: str, unit: float = 1.0):
    return {"random": random_geometry, "aligned": aligned_geometry, "robot": robot_geometry}[family](unit)


# --------------------------------------------------------------------------- helpers
def convert_quiet(model):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConditioningWarning)
        return poe2dh.convert(model)


def table(dh) -> np.ndarray:
    """The n+2 rows (base, joints, tool) as one (n+2, 4) array, tool padded with NaN."""
    return np.vstack([dh.base, dh.joints, np.concatenate([dh.tool, [np.nan, np.nan]])])


def angle_diff(a, b):
    """|a - b| modulo 2 pi."""
    return np.abs(np.remainder(np.asarray(a) - np.asarray(b) + PI, 2 * PI) - PI)


def _theta_conditioning(conv) -> np.ndarray:
    """Per row, how well theta is determined by float64 input, beyond `rel`.

    A parallel step (alpha 0 or pi) and the tool step take theta = atan2 of the
    in-plane offset a: an input error of eps (L + |F origin|) turns theta by
    that over |a|.  Inherent to the table (a nearly coincident axis has an
    ill-defined direction to it), not to the converter, so it widens the
    angle tolerance of a round trip for those rows (theta, column 0), and for
    the theta of every later row: the frames after the step are turned by as
    much, and the first later row whose theta is free (or the tool's, which
    is what is left) turns them back.
    """
    tab = table(conv.dh)
    out = np.zeros(tab.shape[0])
    for i, st_ in enumerate(conv.steps):
        theta, d, alpha, a = tab[i]
        if (alpha in (0.0, PI) or i == conv.dh.n) and a != 0.0:
            out[i] = 256 * np.finfo(float).eps * (conv.length_scale + st_.origin_distance) / abs(a)
    return out + np.concatenate([[0.0], np.maximum.accumulate(out)[:-1]])


def assert_tables_close(t1, t2, L, rel, what="", angle_tol=None):
    """Angles (columns 0, 2) mod 2 pi to rel; lengths (1, 3) to rel * max(|x|, L).

    ``angle_tol`` (per row) widens the theta column for rows whose theta is
    ill-conditioned in the data itself (see _theta_conditioning)."""
    for col, kind in ((0, "angle"), (1, "length"), (2, "angle"), (3, "length")):
        a, b = t1[:, col], t2[:, col]
        ok = ~np.isnan(a)
        assert np.array_equal(ok, ~np.isnan(b))
        if kind == "angle":
            err = angle_diff(a[ok], b[ok])
            tol = rel + (angle_tol[ok] if (angle_tol is not None and col == 0) else 0.0)
        else:
            err = np.abs(a[ok] - b[ok])
            tol = rel * np.maximum(np.abs(a[ok]), L)
        bad = err > tol
        assert not bad.any(), f"{what} column {col}: rows {np.flatnonzero(ok)[bad]}: {a[ok][bad]} vs {b[ok][bad]}"


def pin_fk(geom: Geometry, q: np.ndarray) -> np.ndarray:
    """prod_i pinocchio.exp6(xi_i q_i) . M, Pinocchio's (v, w) order."""
    T = np.eye(4)
    for xi, qi in zip(geom.twists(), q):
        x = xi * qi
        T = T @ pin.exp6(pin.Motion(x[3:].copy(), x[:3].copy())).homogeneous
    return T @ geom.M


# --------------------------------------------------------------------------- FK
@pytest.mark.parametrize("unit", UNITS)
@pytest.mark.parametrize("family", FAMILIES)
@FAST
@given(data=st.data())
def test_dh_fk_equals_poe_fk(family, unit, data):
    geom = data.draw(geometries(family, unit))
    model = geom.model()
    conv = convert_quiet(model)
    L = poe.length_scale(model)
    q = geom.q()
    T_dh = dhmod.fk(conv.dh, q)
    T_poe = poe.fk(model, q)
    err_p = np.abs(T_dh[:, :3, 3] - T_poe[:, :3, 3]).max()
    if conv.warnings():
        # The converter says this chain is ill-conditioned (in the random family
        # that happens when P joints carry a far frame origin into the next
        # pair): then only the documented bound is promised.
        assert err_p <= poe2dh.error_bound(conv)
    else:
        assert err_p <= 1e-12 * max(L, geom.travel())
        assert np.abs(T_dh[:, :3, :3] - T_poe[:, :3, :3]).max() <= 1e-12
    np.testing.assert_array_equal(T_dh[:, 3], np.broadcast_to([0, 0, 0, 1.0], (len(q), 4)))
    # unbatched q gives the same as one row of the batch
    np.testing.assert_array_equal(dhmod.fk(conv.dh, q[3]), T_dh[3])


@pytest.mark.parametrize("family", FAMILIES)
@MEDIUM
@given(data=st.data())
def test_poe_fk_oracle_matches_pinocchio(family, data):
    """The FK oracle itself: poe.fk against an independent product of pinocchio.exp6."""
    geom = data.draw(geometries(family, data.draw(st.sampled_from(UNITS))))
    model = geom.model()
    L = max(poe.length_scale(model), geom.travel())
    q = geom.q(4)
    T = poe.fk(model, q)
    for k in range(len(q)):
        ref = pin_fk(geom, q[k])
        # Pinocchio's exp6 is itself only good to ~4e-13 for small angles (see test_lie)
        assert np.abs(T[k, :3, 3] - ref[:3, 3]).max() <= 1e-11 * L
        assert np.abs(T[k, :3, :3] - ref[:3, :3]).max() <= 1e-11


# --------------------------------------------------------------------------- round trips
@pytest.mark.parametrize("family", FAMILIES)
@FAST
@given(data=st.data())
def test_poe_dh_poe_dh_round_trip(family, data):
    geom = data.draw(geometries(family, data.draw(st.sampled_from(UNITS))))
    model = geom.model()
    L = poe.length_scale(model)
    conv1 = convert_quiet(model)
    dh1 = conv1.dh
    back = poe2dh.dh_to_poe(dh1)
    dh2 = convert_quiet(back).dh

    assert dh2.types == dh1.types == model.types
    if conv1.warnings():
        # Ill-conditioned (warned) chain: its table is only determined to the
        # conditioning (e.g. a coincident pair far from the base origin may not be
        # recognised as such), so the second table must reproduce the FK instead.
        q = geom.q(16)
        bound = poe2dh.error_bound(conv1) + poe2dh.error_bound(convert_quiet(back))
        assert np.abs(dhmod.fk(dh2, q)[:, :3, 3] - dhmod.fk(dh1, q)[:, :3, 3]).max() <= bound
    else:
        assert_tables_close(table(dh2), table(dh1), L, 1e-9, "POE->DH->POE->DH",
                            angle_tol=_theta_conditioning(conv1))
    np.testing.assert_allclose(dh2.pitch, dh1.pitch, rtol=0, atol=1e-9 * L)
    np.testing.assert_allclose(dh2.scale, dh1.scale, rtol=1e-12)

    # twists reproduced up to the normalisation; R joints get their (rounding) pitch projected out
    expected = model.twists.copy()
    for i, t in enumerate(model.types):
        if t == "R":
            w, v = expected[i, :3], expected[i, 3:]
            expected[i, 3:] = v - (w @ v) / (w @ w) * w
    s = geom.scales[:, None]
    # v of a P twist is s times a unit direction; of an R/H twist s times a length
    vscale = np.array([[1.0] if t == "P" else [L] for t in model.types])
    # an ill-conditioned (warned) chain may have moved an axis by up to its cost
    slack = poe2dh.error_bound(conv1) if conv1.warnings() else 0.0
    assert np.all(np.abs(back.twists[:, :3] - expected[:, :3]) <= 1e-12 * s + slack / L)
    assert np.all(np.abs(back.twists[:, 3:] - expected[:, 3:]) <= 1e-12 * s * vscale + slack)
    np.testing.assert_allclose(back.M[:3, :3], model.M[:3, :3], rtol=0, atol=1e-12 + slack / L)
    assert np.abs(back.M[:3, 3] - model.M[:3, 3]).max() <= 1e-12 * L + slack
    assert back.names == model.names


@pytest.mark.parametrize("family", FAMILIES)
@FAST
@given(data=st.data())
def test_standard_modified_standard_is_identity(family, data):
    geom = data.draw(geometries(family, data.draw(st.sampled_from(UNITS))))
    model = geom.model()
    dh = convert_quiet(model).dh
    mod = poe2dh.to_modified(dh)
    std = poe2dh.to_standard(mod)
    for name in ("base", "joints", "tool", "pitch", "scale"):
        np.testing.assert_array_equal(getattr(std, name), getattr(dh, name), err_msg=name)
    assert std.types == dh.types and std.names == dh.names
    # SPEC section 2's regrouping, entry by entry
    assert mod.base.tolist() == dh.base[:2].tolist()
    assert mod.joints[0, :2].tolist() == dh.base[2:].tolist()
    assert mod.joints[1:, :2].tolist() == dh.joints[:-1, 2:].tolist()
    assert mod.joints[:, 2:].tolist() == dh.joints[:, :2].tolist()
    assert mod.tool.tolist() == dh.joints[-1, 2:].tolist() + dh.tool.tolist()
    # FK of the modified model, by SPEC section 2's modified formula written out here
    q = geom.q(8)
    L = max(poe.length_scale(model), geom.travel())
    T_std = dhmod.fk(dh, q)
    np.testing.assert_array_equal(dhmod.fk(mod, q), T_std)
    for k in range(len(q)):
        T = _modified_fk_reference(mod, q[k])
        assert np.abs(T[:3, 3] - T_std[k, :3, 3]).max() <= 1e-12 * L
        assert np.abs(T[:3, :3] - T_std[k, :3, :3]).max() <= 1e-12


def _Rz(t):
    c, s = math.cos(t), math.sin(t)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    return T


def _Rx(t):
    c, s = math.cos(t), math.sin(t)
    T = np.eye(4)
    T[1:3, 1:3] = [[c, -s], [s, c]]
    return T


def _Tz(d):
    T = np.eye(4)
    T[2, 3] = d
    return T


def _Tx(a):
    T = np.eye(4)
    T[0, 3] = a
    return T


def _modified_fk_reference(mod, q):
    """Rz(tb) Tz(db) prod_i [Rx(a'_i) Tx(a'_i) Rz(theta_i + j s q) Tz(d_i + k s q)] Rx Tx Rz Tz (tool)."""
    T = _Rz(mod.base[0]) @ _Tz(mod.base[1])
    for i in range(mod.n):
        al, a, th, d = mod.joints[i]
        x = mod.scale[i] * q[i]
        j, k = {"R": (1.0, 0.0), "P": (0.0, 1.0), "H": (1.0, float(mod.pitch[i]))}[mod.types[i]]
        T = T @ _Rx(al) @ _Tx(a) @ _Rz(th + j * x) @ _Tz(d + k * x)
    al, a, th, d = mod.tool
    return T @ _Rx(al) @ _Tx(a) @ _Rz(th) @ _Tz(d)


# --------------------------------------------------------------------------- units
def _geometric_length_scale(g: Geometry) -> float:
    """SPEC: the largest distance of an R/H axis or the tool origin from the base origin."""
    d = [float(np.linalg.norm(g.M[:3, 3]))]
    for t, u, r in zip(g.types, g.dirs, g.points):
        if t != "P":
            d.append(float(np.linalg.norm(r - (r @ u) * u)))
    return max(d)


@pytest.mark.parametrize("family", FAMILIES)
@FAST
@given(data=st.data())
def test_length_scale_is_the_spec_one(family, data):
    geom = data.draw(geometries(family, data.draw(st.sampled_from(UNITS))))
    L = _geometric_length_scale(geom)
    got = poe.length_scale(geom.model())
    if L == 0.0:
        assert got == 1.0
    else:
        assert abs(got - L) <= 1e-14 * L


@pytest.mark.parametrize("family", FAMILIES)
@FAST
@given(data=st.data())
def test_lengths_times_1000_scale_the_table(family, data):
    geom = data.draw(geometries(family))
    big = geom.scaled(1000.0)
    m1, m2 = geom.model(), big.model()
    L1 = poe.length_scale(m1)
    if _geometric_length_scale(geom) > 0:  # else both fall back to 1
        assert abs(poe.length_scale(m2) - 1000 * L1) <= 1e-12 * 1000 * L1
    c1 = convert_quiet(m1)
    d1, d2 = c1.dh, convert_quiet(m2).dh
    t1, t2 = table(d1), table(d2)
    t1[:, [1, 3]] *= 1000.0
    if c1.warnings():
        # ill-conditioned chain (see the round-trip test): compare what the tables do
        q = geom.q(16)
        q2 = q * np.array([1000.0 if t == "P" else 1.0 for t in geom.types])
        bound = 1000 * poe2dh.error_bound(c1) + poe2dh.error_bound(convert_quiet(m2))
        assert np.abs(dhmod.fk(d2, q2)[:, :3, 3] - 1000 * dhmod.fk(d1, q)[:, :3, 3]).max() <= bound
    else:
        assert_tables_close(t2, t1, 1000 * L1, 1e-12, "x1000", angle_tol=_theta_conditioning(c1))
    np.testing.assert_allclose(d2.pitch, 1000 * d1.pitch, rtol=1e-12, atol=1e-12 * 1000 * L1)
    np.testing.assert_array_equal(d2.scale, d1.scale)


# --------------------------------------------------------------------------- hygiene
def _check_hygiene(dh, geom: Geometry):
    tab = table(dh)
    n = dh.n
    angles = np.concatenate([tab[:-1, 0], tab[:-1, 2], [dh.tool[0]]])
    assert np.all(angles > -PI) and np.all(angles <= PI), angles
    values = np.concatenate([dh.base, dh.joints.ravel(), dh.tool, dh.pitch, dh.scale])
    negzero = [x for x in values if x == 0.0 and math.copysign(1.0, x) < 0]
    assert not negzero, "-0.0 in the table"
    for i, t in enumerate(dh.types):
        row = tab[i]  # the step INTO joint i+1: base for joint 1, L_i for joint i+1
        if t == "P":
            assert row[1] == 0.0 and row[3] == 0.0, f"step into prismatic joint {i + 1}: {row}"
        # a >= 0 on every step into a joint axis (x along the common normal toward it)
        assert row[3] >= 0.0, f"step into joint {i + 1} has a = {row[3]}"
        if row[2] in (0.0, PI):
            # parallel (or anti-parallel) rule: d = 0, and coincident means theta = 0
            assert row[1] == 0.0, f"parallel step into joint {i + 1} has d = {row[1]}"
            if row[3] == 0.0:
                assert row[0] == 0.0, f"coincident step into joint {i + 1} has theta = {row[0]}"
        elif row[3] == 0.0:
            # intersecting (or prismatic through the origin): alpha in (0, pi)
            assert 0.0 < row[2] < PI, f"intersecting step into joint {i + 1} has alpha = {row[2]}"
    # tool step (Lemma 4): alpha1 in [0, pi]; parallel means dt = 0, coincident theta1 = 0
    t1, d1, a1, l1 = tab[n]
    assert 0.0 <= a1 <= PI
    if a1 in (0.0, PI):
        assert dh.tool[1] == 0.0
        if l1 == 0.0:
            assert t1 == 0.0
    # pitch: exactly 0 for R and P; scale and pitch are the given ones
    for i, t in enumerate(dh.types):
        if t != "H":
            assert dh.pitch[i] == 0.0
    np.testing.assert_allclose(dh.scale, geom.scales, rtol=1e-14)
    hmask = np.array([t == "H" for t in dh.types])
    if hmask.any():
        np.testing.assert_allclose(dh.pitch[hmask], geom.pitches[hmask], rtol=0, atol=1e-13 * geom.unit)


@pytest.mark.parametrize("unit", UNITS)
@pytest.mark.parametrize("family", FAMILIES)
@MEDIUM
@given(data=st.data())
def test_output_hygiene(family, unit, data):
    geom = data.draw(geometries(family, unit))
    _check_hygiene(convert_quiet(geom.model()).dh, geom)


# --------------------------------------------------------------------------- exactly parallel families
@pytest.mark.parametrize("unit", UNITS)
@pytest.mark.parametrize("family", ["aligned", "robot"])
@MEDIUM
@given(data=st.data())
def test_exactly_parallel_families_do_not_warn(family, unit, data):
    geom = data.draw(geometries(family, unit))
    model = geom.model()
    with warnings.catch_warnings():
        warnings.simplefilter("error", ConditioningWarning)
        conv = poe2dh.convert(model)
    assert conv.warnings() == []


def _expected_steps(geom: Geometry):
    """Exact (integer-grid) geometry of each D-H step of an axis-aligned robot.

    Walks the z-lines: a step goes from the current z-line (origin o, axis
    index zi with sign) to the next axis and returns, per step, a dict with
    'parallel', 'coincident' / 'intersecting', and the exact |a| and d.
    Units of the integer grid are geom.unit; done in grid units (exact).
    """
    u = geom.unit
    o = np.zeros(3)
    z = np.array([0.0, 0, 1])
    out = []
    lines = []
    for i, t in enumerate(geom.types):
        lines.append((t, geom.dirs[i], geom.points[i] / u if t != "P" else None))
    for t, w, p in lines:
        zi, wi = int(np.argmax(np.abs(z))), int(np.argmax(np.abs(w)))
        if t == "P":
            step = {"parallel": zi == wi, "a": 0.0, "d": 0.0, "anti": bool(w[wi] * z[zi] < 0)}
            step["coincident"] = step["parallel"]
            step["intersecting"] = not step["parallel"]
            o_new = o
        elif zi == wi:
            diff = p - o
            diff[zi] = 0.0
            a = float(np.linalg.norm(diff))
            step = {"parallel": True, "anti": bool(w[wi] * z[zi] < 0), "a": a, "d": 0.0,
                    "coincident": a == 0.0, "intersecting": False}
            o_new = o + diff
        else:
            c = 3 - zi - wi
            gap = float(p[c] - o[c])
            d = float((p[zi] - o[zi]) * z[zi])
            o_new = p.copy()
            o_new[wi] = o[wi]
            step = {"parallel": False, "anti": False, "a": abs(gap), "d": d, "coincident": False,
                    "intersecting": gap == 0.0}
        out.append(step)
        o, z = o_new, w
    # tool: its z is parallel to the last z-line by construction
    zt = geom.M[:3, 2]
    pt = geom.M[:3, 3] / u
    zi = int(np.argmax(np.abs(z)))
    diff = pt - o
    diff[zi] = 0.0
    a = float(np.linalg.norm(diff))
    out.append({"parallel": True, "anti": bool(zt @ z < 0), "a": a, "coincident": a == 0.0,
                "intersecting": False, "d": float((pt[zi] - o[zi]) * z[zi])})
    return out


def _check_exact_zeros(dh, geom: Geometry, check_values: bool):
    tab = table(dh)
    L = poe.length_scale(geom.model())
    steps = _expected_steps(geom)
    for i, st_ in enumerate(steps):
        theta, d, alpha, a = tab[i]
        label = f"step {i} ({'base' if i == 0 else 'tool' if i == geom.n else f'L_{i}'})"
        if st_["parallel"]:
            assert alpha == (PI if st_["anti"] else 0.0), f"{label}: parallel but alpha = {alpha!r}"
            if i < geom.n:
                assert d == 0.0, f"{label}: parallel but d = {d!r}"
            else:
                assert dh.tool[1] == 0.0, f"{label}: parallel tool but dt = {dh.tool[1]!r}"
        if st_["coincident"]:
            assert theta == 0.0 and a == 0.0, f"{label}: coincident but theta, a = {theta!r}, {a!r}"
        if st_["intersecting"]:
            assert a == 0.0, f"{label}: intersecting but a = {a!r}"
        if not st_["parallel"]:
            assert abs(abs(alpha) - PI / 2) <= 1e-14, f"{label}: perpendicular but alpha = {alpha!r}"
        if check_values:
            assert abs(abs(a) - st_["a"] * geom.unit) <= 1e-13 * L, f"{label}: |a| = {a!r} != {st_['a']}"
            if st_["d"] is not None:
                assert abs(d - st_["d"] * geom.unit) <= 1e-13 * L, f"{label}: d = {d!r} != {st_['d']}"


@pytest.mark.parametrize("unit", UNITS)
@MEDIUM
@given(data=st.data())
def test_axis_aligned_exact_zeros(unit, data):
    g = data.draw(aligned_geometry(unit))
    _check_exact_zeros(convert_quiet(g.model()).dh, g, check_values=True)


@pytest.mark.parametrize("unit", UNITS)
@MEDIUM
@given(data=st.data())
def test_rotated_robot_exact_zeros_within_rounding(unit, data):
    """After a random rigid motion the decisions are made within rounding (ROUNDING * L):
    the exact zeros of parallel / intersecting / coincident joint-to-joint steps survive.
    (The base step changes with the motion, so it is not checked.)"""
    g, moved = data.draw(moved_aligned())
    moved = moved.scaled(unit) if unit != 1.0 else moved
    dh = convert_quiet(moved.model()).dh
    tab = table(dh)
    steps = _expected_steps(g)
    for i, st_ in enumerate(steps):
        if i == 0:
            continue
        theta, d, alpha, a = tab[i]
        if st_["parallel"]:
            assert alpha in (0.0, PI), f"step {i}: parallel but alpha = {alpha!r}"
            assert (alpha == PI) == st_["anti"]
            if i < g.n:
                assert d == 0.0
        if g.types[i - 1] == "P" and (i == g.n or g.types[i] != "P"):
            # the z-line of a prismatic joint runs through the previous frame's
            # origin, which the motion changes (via the base step): skip.
            continue
        if st_["coincident"]:
            assert theta == 0.0 and a == 0.0, f"step {i}: coincident but theta, a = {theta!r}, {a!r}"
        if st_["intersecting"] and i < g.n:
            assert a == 0.0, f"step {i}: intersecting but a = {a!r}"


# --------------------------------------------------------------------------- regressions
def _wrist_at_origin(seed: int, types=("R", "R", "R"), pitch: float = 0.0, along: float = 0.7):
    """Three axes through the base origin (a spherical wrist), generically turned,
    each twist built from a point `along` along its axis; tool at the origin."""
    g = np.random.default_rng(seed)
    R = quat_rotation(*g.standard_normal(4))
    tw = []
    for k, t in zip((2, 0, 1), types):
        u, r = R[:, k], R @ (along * np.eye(3)[k])
        tw.append(np.concatenate([u, -np.cross(u, r) + (pitch if t == "H" else 0.0) * u]))
    M = np.eye(4)
    M[:3, :3] = R
    return poe.POEModel(np.array(tw), M, types)


class TestRegressions:
    """Fixed inputs for failures hypothesis found; each is a bug report."""

    def test_tilt_whose_square_underflows(self):
        # joint axis tilted 1e-200 rad off the base z-axis: delta**2 underflows to 0
        # and screw_step divides by it (ZeroDivisionError).  It is parallel to
        # rounding: expect the parallel rule (alpha = 0, d = 0, coincident -> theta = a = 0).
        m = poe.POEModel(np.array([[0.0, 1e-200, 1.0, 0.0, 0.0, 0.0]]), np.eye(4), ("R",))
        dh = poe2dh.poe_to_dh(m)
        assert dh.base.tolist() == [0.0, 0.0, 0.0, 0.0]

    def test_tilt_whose_square_underflows_mid_chain(self):
        m = poe.POEModel(np.array([[1.0, 0, 0, 0, 0, 0], [1.0, 1e-170, 0, 0, 0, 0]]), np.eye(4), ("R", "R"))
        dh = poe2dh.poe_to_dh(m)
        q = np.random.default_rng(0).uniform(-PI, PI, (16, 2))
        np.testing.assert_allclose(dhmod.fk(dh, q), poe.fk(m, q), atol=1e-14)

    @pytest.mark.parametrize("tool_offset", [0.0, 1e-9, 1e-6, 1e-3])
    @pytest.mark.parametrize("seed", range(3))
    def test_spherical_wrist_at_the_origin_is_revolute(self, seed, tool_offset):
        # All three axes pass through the base origin; each R twist is built from
        # a point 0.7 along its axis, so v = -w x r carries ~eps * 0.7 of rounding
        # (w.v ~ 1e-17).  The tool sits tool_offset from the origin, which makes
        # that the length scale L.  Originally (L = 0 case) length_scale returned
        # the 1e-17 noise; for 0 < L << 0.7 normalise() still compares w.v with
        # ROUNDING * (L + |v|) ~ 1e-22 and raises ModelError ("declared revolute
        # but its twist has pitch 1.2e-17"); at L = 1e-3 it converts, but the
        # steps between axes that meet at the origin get a ~ 1e-17 > 64 eps L
        # instead of a = 0 (SPEC: intersecting axes give a = 0).
        # Lengths are compared relative to L (SPEC section 3), so the contract
        # (README, "How the conversion decides") is that the input's own rounding
        # is at the model's scale: the twists are built from points 0.7 L along
        # their axes.  Twists carrying rounding from lengths far beyond every
        # length in the model are garbage in; not tested.
        m = _wrist_at_origin(seed, along=0.7 * (tool_offset or 1.0))
        M = m.M.copy()
        M[:3, 3] = [tool_offset, 0.0, 0.0]
        m = poe.POEModel(m.twists, M, m.types)
        dh = poe2dh.poe_to_dh(m)
        steps_into_joints = np.vstack([dh.base, dh.joints[:-1]])
        assert np.all(steps_into_joints[:, 3] == 0.0), steps_into_joints[:, 3]
        assert np.all((steps_into_joints[:, 2] > 0) & (steps_into_joints[:, 2] < PI))
        q = np.random.default_rng(seed).uniform(-PI, PI, (32, 3))
        np.testing.assert_allclose(dhmod.fk(dh, q), poe.fk(m, q), atol=1e-12)

    @pytest.mark.parametrize("seed", range(3))
    def test_length_scale_of_noise_is_zero(self, seed):
        # SPEC: L is the largest distance of an axis / the tool origin from the
        # base origin, 1 if all are 0; here all are 0 up to rounding (~1e-17).
        assert poe.length_scale(_wrist_at_origin(seed)) == 1.0

    def test_helical_axis_through_origin_length_scale(self):
        # Axes through the origin, tool at the origin; one H joint.  w x (h w) is
        # not exactly 0 in float64, so the length scale is noise (1.6e-17), all
        # tolerances collapse, and the table gets rounding-noise lengths (a, d ~
        # 1e-17) where SPEC says intersecting axes have a = 0 exactly.
        u = unit_vec([-0.32485452, 0.70982008, 0.625])
        tw = np.array([[1.0, 0, 0, 0, 0, 0], np.concatenate([u, 0.1875 * u])])
        m = poe.POEModel(tw, np.eye(4), ("R", "H"))
        dh = poe2dh.poe_to_dh(m)
        assert dh.joints[0, 3] == 0.0 and dh.base[3] == 0.0  # all axes intersect at the origin
        assert 0.0 < dh.joints[0, 2] < PI  # intersecting: alpha in (0, pi)

    @pytest.mark.parametrize("pitch", [-0.5, -500.0])
    def test_helical_pitch_does_not_change_intersection_decisions(self, pitch):
        # One H axis through the base origin (it intersects the base z-axis).
        # The pitch part h w of the twist leaves ~eps |h| in s = w_z h - v_z, but
        # the zero-length tolerance is 64 eps L (L = 1 here): at pitch -500 the
        # base row gets a = 3e-14 and alpha = -1.91 (theta flipped by pi) instead
        # of a = 0, alpha = +1.91; so the same robot in mm and in m differ.
        u = np.array([2 / 3, 2 / 3, -1 / 3])
        m = poe.POEModel(np.array([np.concatenate([u, pitch * u])]), np.eye(4), ("H",))
        dh = poe2dh.poe_to_dh(m)
        assert dh.base[3] == 0.0
        assert abs(dh.base[2] - math.acos(-1 / 3)) <= 1e-15
        assert dh.pitch[0] == pytest.approx(pitch, rel=1e-14)


def unit_vec(x):
    x = np.asarray(x, dtype=float)
    return x / np.linalg.norm(x)
