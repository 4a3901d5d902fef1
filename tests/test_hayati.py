"""The parallel-safe (Hayati) table: properties over random chains, and hand-computed cases.

A Hayati step ``Tx(x) Ty(y) Rx(alpha) Ry(beta)`` puts the new z-axis
through ``(x, y, 0)`` with direction ``(sin beta, -sin alpha cos beta,
cos alpha cos beta)``; the table takes it wherever the two z-axes are closer
to parallel than to perpendicular, a D-H step elsewhere.  The step matrices,
the frames and the canonical rows are recomputed here from elementary
rotations and translations and from the geometry's own lines.  Families: the random / aligned / robot
chains of test_conversion_properties.py, and ``near_parallel``: arms whose
consecutive axes (base z, joints, tool z) are often 1e-1 ... 1e-12 rad from
parallel or anti-parallel, at length units 1e-3 ... 1e3, turned and moved off
the base origin.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import poe2dh
from poe2dh import ConditioningWarning
from poe2dh.conversion.hayati import hayati_to_poe, poe_to_hayati
from poe2dh.core import hayati
from poe2dh.core import poe
from poe2dh.errors import ModelError
from test_conversion_properties import (FAMILIES, UNITS, Geometry, angle_diff, geometries, rotations, scales, seeds, sphere_dirs, unit_floats)

PI = math.pi
FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
ALL = FAMILIES + ["near_parallel"]


# --------------------------------------------------------------------------- near-parallel family
def _tilted(u: np.ndarray, angle: float, phi: float) -> np.ndarray:
    """u turned by `angle` towards the perpendicular direction at azimuth phi about u."""
    e1 = np.cross(u, [1.0, 0, 0] if abs(u[0]) < 0.9 else [0.0, 1, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(u, e1)
    return math.cos(angle) * u + math.sin(angle) * (math.cos(phi) * e1 + math.sin(phi) * e2)


@st.composite
def near_parallel_geometry(draw):
    """An arm of 2-7 joints whose consecutive z-lines are near-parallel (1e-1 ... 1e-12 rad) or >= 0.3 rad apart."""
    n = draw(st.integers(2, 7))
    types = tuple(draw(st.sampled_from(["R", "R", "R", "H", "P"])) for _ in range(n))

    def next_dir(prev):
        if draw(st.booleans()):
            angle = 10.0 ** draw(st.floats(-12.0, -1.0))
            u = _tilted(prev, angle, draw(st.floats(-PI, PI)))
            return -u if draw(st.booleans()) else u
        u = draw(sphere_dirs())
        assume(np.linalg.norm(np.cross(u, prev)) >= 0.3)
        return u

    z = np.array([0.0, 0, 1])
    dirs, points = [], []
    for _ in range(n):
        z = next_dir(z)
        dirs.append(z)
        points.append(np.array([draw(unit_floats) for _ in range(3)]))
    M = np.eye(4)
    zt = next_dir(z)
    x = np.cross(zt, draw(sphere_dirs()))
    assume(np.linalg.norm(x) > 0.1)
    x /= np.linalg.norm(x)
    M[:3, :3] = np.column_stack([x, np.cross(zt, x), zt])
    M[:3, 3] = [draw(unit_floats) for _ in range(3)]
    pitches = np.array([draw(unit_floats) * 0.5 if t == "H" else 0.0 for t in types])
    sc = np.array([draw(scales) for _ in range(n)])
    g = Geometry(types, np.array(dirs), np.array(points), pitches, sc, M, 1.0, "near_parallel", draw(seeds))
    # Moved off the base origin; either turned about the base z only (the base
    # pair keeps its near-parallel angle) or turned generically.
    if draw(st.booleans()):
        c = draw(st.floats(-PI, PI))
        R = np.array([[math.cos(c), -math.sin(c), 0], [math.sin(c), math.cos(c), 0], [0, 0, 1.0]])
    else:
        R = draw(rotations)
    t = np.array([draw(st.floats(-1.0, 1.0)) for _ in range(3)])
    g = g.moved(R, t)
    g = Geometry(g.types, g.dirs, g.points, g.pitches, g.scales, g.M, 1.0, "near_parallel", g.seed)
    assume(poe.length_scale(g.model()) >= 0.3)
    return g.scaled(10.0 ** draw(st.sampled_from([-3, -1, 0, 1, 3])))


def family(name: str, data):
    if name == "near_parallel":
        return data.draw(near_parallel_geometry())
    return data.draw(geometries(name, data.draw(st.sampled_from(UNITS))))


def z_lines(g: Geometry) -> list:
    """Directions of the consecutive z-axes: base z, joint axes, tool z (base frame, from the geometry)."""
    return [np.array([0.0, 0, 1])] + list(g.dirs) + [g.M[:3, 2]]


def step_lengths(t: hayati.HayatiModel) -> np.ndarray:
    """|x|, |y| of every Hayati step, |d|, |a| of every D-H step, and the tool's |d|."""
    out = [abs(t.tool[1])]
    for i in range(t.n + 1):
        kind, p = t.step(i)
        out += [abs(p[0]), abs(p[1])] if kind == hayati.HAYATI_STEP else [abs(p[1]), abs(p[3])]
    return np.array(out)


#: The lengths of each step kind's row: (x, y) of a Hayati step, (d, a) of a D-H step.
LENGTHS = {hayati.HAYATI_STEP: [0, 1], hayati.DH_STEP: [1, 3]}


def rot(axis: str, t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    T = np.eye(4)
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    T[i, i], T[i, j], T[j, i], T[j, j] = c, -s, s, c
    return T


def trans(x=0.0, y=0.0, z=0.0) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = x, y, z
    return T


def plain_step(kind: str, p) -> np.ndarray:
    """A step as the product of its elementary transforms: D-H Rz Tz Rx Tx, Hayati Tx Ty Rx Ry."""
    if kind == hayati.DH_STEP:
        return rot("z", p[0]) @ trans(z=p[1]) @ rot("x", p[2]) @ trans(x=p[3])
    return trans(x=p[0]) @ trans(y=p[1]) @ rot("x", p[2]) @ rot("y", p[3])


def table_array(t: hayati.HayatiModel) -> np.ndarray:
    return np.vstack([t.base, t.joints])


# --------------------------------------------------------------------------- properties
@pytest.mark.parametrize("fam", ALL)
@FAST
@given(data=st.data())
def test_fk_equals_poe_fk(fam, data):
    g = family(fam, data)
    model = g.model()
    t = poe_to_hayati(model)
    q = g.q()
    T, T_poe = hayati.fk(t, q), poe.fk(model, q)
    L = max(poe.length_scale(model), g.travel())
    assert np.abs(T[:, :3, 3] - T_poe[:, :3, 3]).max() <= 1e-12 * L
    assert np.abs(T[:, :3, :3] - T_poe[:, :3, :3]).max() <= 1e-12
    np.testing.assert_array_equal(T[:, 3], np.broadcast_to([0, 0, 0, 1.0], (len(q), 4)))
    np.testing.assert_array_equal(hayati.fk(t, q[3]), T[3])
    # FK as a plain product of the rows' elementary transforms (none of the package's matrices)
    k = 5
    F = plain_step(*t.step(0))
    for i in range(t.n):
        x = t.scale[i] * q[k, i]
        motion = {"R": rot("z", x), "P": trans(z=x), "H": rot("z", x) @ trans(z=t.pitch[i] * x)}[t.types[i]]
        F = F @ motion @ plain_step(*t.step(i + 1))
    F = F @ rot("z", t.tool[0]) @ trans(z=t.tool[1])
    assert np.abs(F[:3, 3] - T_poe[k, :3, 3]).max() <= 1e-12 * L
    assert np.abs(F[:3, :3] - T_poe[k, :3, :3]).max() <= 1e-12


@pytest.mark.parametrize("fam", ALL)
@FAST
@given(data=st.data())
def test_kind_follows_the_rule_and_rows_are_canonical(fam, data):
    g = family(fam, data)
    t = poe_to_hayati(g.model())
    lines = z_lines(g)
    for i, (u, w) in enumerate(zip(lines, lines[1:])):
        c, s = abs(float(u @ w)), float(np.linalg.norm(np.cross(u, w)))
        assume(abs(c - s) > 1e-9)  # not at the 45-degree tie within rounding
        assert t.kinds[i] == (hayati.HAYATI_STEP if c > s else hayati.DH_STEP), (i, c, s, t.kinds)
    # each Hayati row by the rule, from the next line of the geometry seen in the frame the rows before it build
    L = poe.length_scale(g.model())
    F = np.eye(4)
    for i in range(t.n + 1):
        kind, p = t.step(i)
        for x in p:
            assert not (x == 0.0 and math.copysign(1.0, x) < 0), f"-0.0 in step {i}"
        if kind == hayati.HAYATI_STEP:
            x, y, alpha, beta = p
            assert -PI < alpha <= PI and -PI / 2 <= beta <= PI / 2
            prismatic = i < t.n and g.types[i] == "P"
            u_b, r_b = (g.dirs[i], g.points[i]) if i < t.n else (g.M[:3, 2], g.M[:3, 3])
            u, r = F[:3, :3].T @ u_b, F[:3, :3].T @ (r_b - F[:3, 3])
            assert abs(beta - math.atan2(u[0], math.hypot(u[1], u[2]))) <= 1e-11, (i, p, u)
            assert angle_diff(alpha, math.atan2(-u[1], u[2])) <= 1e-11, (i, p, u)
            if prismatic:  # a prismatic axis has no position: through the current origin
                assert x == 0.0 and y == 0.0
            else:
                c = r - r[2] / u[2] * u  # where the line crosses the current xy-plane
                assert abs(x - c[0]) <= 1e-11 * L and abs(y - c[1]) <= 1e-11 * L, (i, p, c)
                # the per-step length bound: within 45 degrees of parallel (u_z^2 > 1/2) the crossing point is
                # less than sqrt 2 x the distance of the line from the current origin
                dist = np.linalg.norm(r - (r @ u) * u)
                assert math.hypot(x, y) <= math.sqrt(2) * dist * (1 + 1e-12) + 1e-12 * L, (i, p, dist)
        else:
            assert -PI < p[0] <= PI and -PI < p[2] <= PI
        F = F @ plain_step(kind, p)  # the frame of the next joint at q = 0
    assert -PI < t.tool[0] <= PI


def origins(t: hayati.HayatiModel) -> np.ndarray:
    """Distance of each frame origin (Hb, then after each row, at q = 0) from the base origin, by plain products."""
    F, out = plain_step(*t.step(0)), []
    for i in range(t.n):
        out.append(np.linalg.norm(F[:3, 3]))
        F = F @ plain_step(*t.step(i + 1))
    return np.array(out + [np.linalg.norm(F[:3, 3])])


@pytest.mark.parametrize("fam", ["aligned", "robot", "near_parallel"])
@FAST
@given(data=st.data())
def test_lengths_stay_at_the_robots_scale(fam, data):
    """No length grows like offset / angle, however close to parallel the axes are (standard D-H gives
    |d| ~ offset / angle: up to 1e12 L in the near-parallel family).  What holds in general: each length
    is within a few x (L + R), R the largest distance of a frame origin from the base origin (a crossing
    point is < sqrt 2 x the new axis' distance from the current origin; a D-H a, d and the tool d are
    sides between frame origins and the axes).  The origins themselves drift along the axes, so no bound
    in L alone holds in general (measured: near-parallel arms 8.7 L, docs/conventions.md); on the
    axis-aligned robots, turned or not, every |x|, |y|, |d|, |a| is within 2 L."""
    g = family(fam, data)
    model = g.model()
    t = poe_to_hayati(model)
    L = poe.length_scale(model)
    R = origins(t).max()
    assert step_lengths(t).max() <= 3 * (L + R) * (1 + 1e-12)
    if fam != "near_parallel":
        assert step_lengths(t).max() <= 2 * L * (1 + 1e-12)


def _fan():
    """Found by the near-parallel family in explore mode: four intersecting axes each 0.1 rad further from
    the first, the fourth 1 mm off the origin, then three more (lengths in m, unit 1e-3)."""
    return Geometry(
        types=("R",) * 7,
        dirs=np.array([[-0.6281736227227391, 0.7780731968879212, 0.0],
                       [-0.6250353711269125, 0.774186071794671, -0.09983341664682815],
                       [-0.6219127977173747, 0.7575502945561149, -0.19834823733346219],
                       [-0.6188058241684982, 0.7284788596433474, -0.2939352020903147],
                       [1.0, 0.0, 0.0], [-0.7202784714566918, 0.6936850319532718, 0.0], [1.0, 0.0, 0.0]]),
        points=np.array([[0.0, 0.0, 0.0]] * 3 + [[0.0, 0.001, 0.0]] + [[0.0, 0.0, 0.0]] * 3),
        pitches=np.zeros(7), scales=np.ones(7),
        M=np.array([[0.0, -0.8414709848078965, 0.5403023058681398, 0.0],
                    [0.0, 0.5403023058681398, 0.8414709848078965, 0.0], [-1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]),
        unit=0.001, family="near_parallel", seed=0)


@pytest.mark.xfail(strict=True, reason="the 2 L bound is not general: the frame origins drift along the fan's "
                   "axes (each on the next axis where it crosses the current xy-plane, the same points in the "
                   "polar and the Cartesian step) and the tool step's D-H d comes back 2.06 L")
def test_lengths_within_2L_on_a_near_parallel_fan():
    model = _fan().model()
    assert step_lengths(poe_to_hayati(model)).max() <= 2 * poe.length_scale(model)


def test_lengths_on_a_near_parallel_fan_stay_a_few_L():
    model = _fan().model()
    t = poe_to_hayati(model)
    assert step_lengths(t).max() <= 3 * poe.length_scale(model)
    Q = np.random.default_rng(0).uniform(-PI, PI, (50, 7))
    T1, T2 = hayati.fk(t, Q), poe.fk(model, Q)
    assert np.abs(T1[:, :3, 3] - T2[:, :3, 3]).max() <= 1e-12 * poe.length_scale(model)
    assert np.abs(T1[:, :3, :3] - T2[:, :3, :3]).max() <= 1e-12


@pytest.mark.parametrize("fam", ALL)
@FAST
@given(data=st.data())
def test_table_poe_table_round_trip(fam, data):
    g = family(fam, data)
    model = g.model()
    L = poe.length_scale(model)
    t1 = poe_to_hayati(model)
    back = hayati_to_poe(t1)
    t2 = poe_to_hayati(back)
    assert t2.kinds == t1.kinds and t2.types == t1.types and t2.names == t1.names == model.names
    a1, a2 = table_array(t1), table_array(t2)
    for i in range(t1.n + 1):
        kind = t1.kinds[i]
        lengths = LENGTHS[kind]
        angles = [0, 2] if kind == hayati.DH_STEP else [2, 3]
        assert np.abs(a1[i, lengths] - a2[i, lengths]).max() <= 1e-11 * L, (i, a1[i], a2[i])
        # No polar angle any more: a Hayati row's alpha and beta come from the axis direction alone,
        # and a D-H theta gets the round-trip tolerance of the D-H tests (1e-9).
        tols = [1e-9, 1e-11] if kind == hayati.DH_STEP else [1e-11, 1e-11]
        assert np.all(angle_diff(a1[i, angles], a2[i, angles]) <= tols), (i, a1[i], a2[i])
    assert angle_diff(t1.tool[0], t2.tool[0]) <= 1e-9
    assert abs(t1.tool[1] - t2.tool[1]) <= 1e-11 * L
    np.testing.assert_allclose(t2.scale, t1.scale, rtol=1e-13)
    np.testing.assert_allclose(t2.pitch, t1.pitch, rtol=0, atol=1e-12 * L)
    # and the POE model comes back: R twists up to their rounding pitch, which the table drops
    expected = model.twists.copy()
    for i, ty in enumerate(model.types):
        if ty == "R":
            w, v = expected[i, :3], expected[i, 3:]
            expected[i, 3:] = v - (w @ v) / (w @ w) * w
    s = g.scales[:, None]
    vscale = np.array([[1.0] if ty == "P" else [L] for ty in model.types])
    assert np.all(np.abs(back.twists[:, :3] - expected[:, :3]) <= 1e-12 * s)
    assert np.all(np.abs(back.twists[:, 3:] - expected[:, 3:]) <= 1e-12 * s * vscale)
    assert np.abs(back.M[:3, 3] - model.M[:3, 3]).max() <= 1e-12 * L
    assert np.abs(back.M[:3, :3] - model.M[:3, :3]).max() <= 1e-12


@pytest.mark.parametrize("fam", ALL)
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_same_robot_in_mm_and_m_gives_the_same_table(fam, data):
    g = family(fam, data)
    t1 = poe_to_hayati(g.model())
    t2 = poe_to_hayati(g.scaled(1e3).model())
    assert t1.kinds == t2.kinds
    L = poe.length_scale(g.model())
    for i in range(t1.n + 1):
        lengths = LENGTHS[t1.kinds[i]]
        np.testing.assert_allclose(table_array(t2)[i, lengths], 1e3 * table_array(t1)[i, lengths],
                                   rtol=0, atol=1e-9 * L * 1e3)
        # an exact zero (a rule's 0) is a zero in both units
        assert [x == 0.0 for x in table_array(t1)[i, lengths]] == [x == 0.0 for x in table_array(t2)[i, lengths]]


@pytest.mark.parametrize("fam", ALL)
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_rows_round_trip_and_dh_bridges(fam, data):
    g = family(fam, data)
    t = poe_to_hayati(g.model())
    r = hayati.rows(t)
    assert [x["kind"] for x in r] == list(t.kinds) + ["tool"]
    assert all(("beta" in x) == ("x" in x) == ("y" in x) == (x["kind"] == "hayati") and
               ("d" in x) == (x["kind"] in ("dh", "tool")) and ("a" in x) == (x["kind"] == "dh") for x in r)
    back = hayati.from_rows(r, robot=t.robot, length_unit=t.length_unit)
    for name in ("base", "joints", "tool", "pitch", "scale"):
        np.testing.assert_array_equal(getattr(back, name), getattr(t, name))
    assert back.kinds == t.kinds and back.types == t.types and back.names == t.names


# --------------------------------------------------------------------------- by hand
def _twist_R(u, r):
    u = np.asarray(u, dtype=float)
    return np.concatenate([u, -np.cross(u, r)])


def _model(twists, tool_origin, types=None):
    M = np.eye(4)
    M[:3, 3] = tool_origin
    return poe.POEModel(np.array(twists), M, types or ("R",) * len(twists))


@pytest.mark.parametrize("unit", [1.0, 1e-3, 1e3])
def test_two_parallel_axes_one_unit_apart(unit):
    # joint 1: the base z-axis; joint 2: parallel, through (1, 0, 0); tool 0.5 up joint 2's axis.
    # Hb: coincident -> Hayati, x = y = 0, alpha = beta = 0.  L_1: joint 2 crosses joint 1's
    # xy-plane at (1, 0, 0): x = 1, y = 0, u = e_z: alpha = beta = 0.  L_2: coincident with
    # the tool z: all 0; Ht = (0, 0.5).
    m = _model([_twist_R([0, 0, 1], [0, 0, 0]), _twist_R([0, 0, 1], [unit, 0, 0])], [unit, 0, 0.5 * unit])
    t = poe_to_hayati(m)
    assert t.kinds == ("hayati",) * 3
    assert t.base.tolist() == [0.0, 0.0, 0.0, 0.0]
    assert t.joints.tolist() == [[unit, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]]
    assert t.tool.tolist() == [0.0, 0.5 * unit]


def test_parallel_axis_off_to_the_side_and_anti_parallel():
    # joint 2 parallel through (0, 1, 0): crossing at (0, 1) -> x = 0, y = 1, and nothing turns about z.
    # joint 3 anti-parallel through (0, 3, 0): in joint 2's frame (origin (0, 1, 0), axes the base's)
    # it crosses at (0, 2, 0): x = 0, y = 2, u = -e_z: beta = atan2(0, 1) = 0, alpha = atan2(0, -1) = pi.
    m = _model([_twist_R([0, 0, 1], [0, 0, 0]), _twist_R([0, 0, 1], [0, 1, 0]), _twist_R([0, 0, -1], [0, 3, 0])],
               [0, 3, 0])
    t = poe_to_hayati(m)
    assert t.kinds[:3] == ("hayati",) * 3
    np.testing.assert_allclose(t.joints[0], [0.0, 1.0, 0.0, 0.0], rtol=0, atol=1e-15)
    np.testing.assert_allclose(t.joints[1], [0.0, 2.0, PI, 0.0], rtol=0, atol=1e-15)
    assert t.joints[1, 2] == PI
    # the tool (origin on joint 3's line, axes the base's): its z is -z of joint 3's frame Rx(pi), so
    # L_3 = Rx(pi) again (through the origin) and Ht = (0, 0)
    assert t.kinds[3] == "hayati" and t.joints[2].tolist() == [0.0, 0.0, PI, 0.0]
    assert t.tool.tolist() == [0.0, 0.0]


@pytest.mark.parametrize("eps", [1e-1, 1e-4, 1e-8, 1e-12])
def test_tilted_axes_give_alpha_or_beta_equal_to_the_tilt(eps):
    # joint 2 through (1, 0, 0), tilted by eps towards +x: u = (sin eps, 0, cos eps) -> beta = eps, alpha = 0;
    # tilted towards -y: u = (0, -sin eps, cos eps) -> beta = 0, alpha = atan2(sin eps, cos eps) = eps.
    # Standard D-H puts |d| = 1 / tan(eps)-ish here (the crossing of the common normal).
    for u, expect in (([math.sin(eps), 0, math.cos(eps)], (0.0, eps)), ([0, -math.sin(eps), math.cos(eps)], (eps, 0.0))):
        m = _model([_twist_R([0, 0, 1], [0, 0, 0]), _twist_R(u, [1, 0, 0])], [1, 0, 0])
        t = poe_to_hayati(m)
        assert t.kinds[1] == "hayati"
        x, y, alpha, beta = t.joints[0]
        assert y == 0.0 and abs(x - 1.0) <= 1e-15
        assert abs(alpha - expect[0]) <= 1e-15 * max(eps, 1e-3) and abs(beta - expect[1]) <= 1e-15 * max(eps, 1e-3)
        np.testing.assert_array_equal(hayati.step_matrix("hayati", t.joints[0])[:3, 3], [1.0, 0, 0])


def test_perpendicular_step_is_dh_and_45_degrees_is_dh():
    # joint 2 along x through (0, 0, 1): 90 degrees -> a D-H step (theta, d, alpha, a) = (pi/2, 1, pi/2, 0).
    m = _model([_twist_R([0, 0, 1], [0, 0, 0]), _twist_R([1, 0, 0], [0, 0, 1])], [0, 0, 1])
    t = poe_to_hayati(m)
    assert t.kinds[1] == "dh"
    np.testing.assert_allclose(t.joints[0], [PI / 2, 1.0, PI / 2, 0.0], rtol=0, atol=1e-15)
    # exactly 45 degrees (|cos| = sin): not closer to parallel, so D-H
    r = 1 / math.sqrt(2)
    m = _model([_twist_R([0, 0, 1], [0, 0, 0]), _twist_R([r, 0, r], [1, 0, 0])], [1, 0, 0])
    assert poe_to_hayati(m).kinds[1] == "dh"


def test_prismatic_next_axis_has_no_position():
    # a P joint tilted 0.2 rad off z towards +x, after an R joint 2 units out: Hayati, x = y = 0, beta = 0.2.
    u = [math.sin(0.2), 0.0, math.cos(0.2)]
    m = _model([_twist_R([0, 0, 1], [2, 0, 0]), np.concatenate([[0, 0, 0], u])], [2, 0, 1], ("R", "P"))
    t = poe_to_hayati(m)
    assert t.kinds[:2] == ("hayati", "hayati")
    assert t.base.tolist()[:2] == [2.0, 0.0]
    x, y, alpha, beta = t.joints[0]
    assert x == 0.0 and y == 0.0 and alpha == 0.0 and abs(beta - 0.2) <= 1e-15


def test_step_matrix_by_the_definition():
    x, y, al, be = 1.7, -0.6, -0.4, 0.25
    ref = trans(x=x) @ trans(y=y) @ rot("x", al) @ rot("y", be)
    np.testing.assert_allclose(hayati.step_matrix("hayati", (x, y, al, be)), ref, rtol=0, atol=1e-15)
    # the new z-axis of the docstring, through (x, y, 0)
    np.testing.assert_allclose(ref[:3, 2], [math.sin(be), -math.sin(al) * math.cos(be), math.cos(al) * math.cos(be)],
                               atol=1e-15)
    np.testing.assert_array_equal(ref[:3, 3], [x, y, 0.0])
    th, d, a = 0.3, 0.2, 1.1
    np.testing.assert_allclose(hayati.step_matrix("dh", (th, d, al, a)), plain_step("dh", (th, d, al, a)), atol=1e-15)
    with pytest.raises(ModelError):
        hayati.step_matrix("craig", (0, 0, 0, 0))


def test_near_parallel_pair_table_is_small_where_standard_dh_is_huge():
    # the classic case: two R axes 1 apart, tilted 1e-5 rad in their common plane, then the tool.
    # Standard D-H keeps |d| ~ 0.3 / 1e-5 there (snapping would cost more) and loses ~eps |d| in FK.
    eps = 1e-5
    m = _model([_twist_R([1, 0, 0], [0, 0, 0]), _twist_R([0, 0, 1], [0, 0, 0]),
                _twist_R([math.sin(eps), 0, math.cos(eps)], [1, 0, 0.3])], [1, 0, 0.5])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConditioningWarning)
        dh = poe2dh.poe_to_dh(m)
    t = poe_to_hayati(m)
    assert np.abs(dh.joints[:, 1]).max() > 1e4
    assert step_lengths(t).max() <= 2 * poe.length_scale(m)
    q = np.random.default_rng(1).uniform(-PI, PI, (200, 3))
    err = np.abs(hayati.fk(t, q)[:, :3, 3] - poe.fk(m, q)[:, :3, 3]).max()
    err_dh = np.abs(poe2dh.core.dh.fk(dh, q)[:, :3, 3] - poe.fk(m, q)[:, :3, 3]).max()
    assert err <= 4e-15 * poe.length_scale(m) < err_dh


def test_bad_tables_raise_model_error():
    base, joints, tool = np.zeros(4), np.zeros((1, 4)), np.zeros(2)
    with pytest.raises(ModelError, match="step kinds"):
        hayati.HayatiModel(base, joints, tool, ("dh",), ("R",))
    with pytest.raises(ModelError, match="joint 1 .*'j1'.*unknown step kind"):
        hayati.HayatiModel(base, joints, tool, ("dh", "craig"), ("R",), names=("j1",))
    with pytest.raises(ModelError, match="row 'base' has no 'beta'"):
        hayati.from_rows([{"row": "base", "kind": "hayati", "x": 0, "y": 0, "alpha": 0},
                          {"row": "j1", "kind": "dh", "theta": 0, "d": 0, "alpha": 0, "a": 0},
                          {"row": "tool", "kind": "tool", "theta": 0, "d": 0}])
    with pytest.raises(ModelError, match="row 'base'.* x, y .*or Hayati's polar theta, a, not both"):
        hayati.from_rows([{"row": "base", "kind": "hayati", "x": 0, "theta": 0, "alpha": 0, "beta": 0},
                          {"row": "j1", "kind": "dh", "theta": 0, "d": 0, "alpha": 0, "a": 0},
                          {"row": "tool", "kind": "tool", "theta": 0, "d": 0}])
