"""One formula, several layouts, pinned to each other entry for entry.

The D-H step Rz(theta) Tz(d) Rx(alpha) Tx(a) is computed as a numpy matrix (``core.dh.dh_matrix``, any
shape), on batches of frames in structure-of-arrays form (``core._soa.mul_dh``, batched FK) and on
plain-float 3x4 rows (``core.floats.mul_dh``, the conversion's walk); (cos, sin) by ``core.trig`` three
ways.  Each is held to the others here, on random rows that include exact multiples of pi/2, and to
an independent product of elementary rotations and translations (the oracle, test_hayati.plain_step).

Tolerances are a few eps of the entries' scale (the implementations round in different orders, and
numpy's and libm's cos may differ in the last bit); exactness is asserted only where the rule makes an
entry exact: at the doubles nearest 0, +-pi/2 and +-pi every implementation gives exact 0 and +-1.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings, strategies as st

from poe2dh.core import _soa, dh as dhmod, floats, hayati, trig
from test_hayati import plain_step

EPS = np.finfo(float).eps
#: The angles the rule makes exact, and the ones beyond it (3 pi/2, 2 pi: libm's values, not exact).
SPECIAL = [k * math.pi / 2 for k in range(-4, 5)]
angles = st.one_of(st.sampled_from(SPECIAL), st.floats(-10.0, 10.0), st.floats(-1e3, 1e3))
lengths = st.one_of(st.just(0.0), st.floats(-2.0, 2.0))
rows = st.tuples(angles, lengths, angles, lengths)


def oracle(theta, d, alpha, a) -> np.ndarray:
    """The step as its definition reads: four elementary transforms multiplied out."""
    return plain_step("dh", (theta, d, alpha, a))


def frame(seed: int) -> np.ndarray:
    """A random rigid transform (rotation from a QR of a Gaussian matrix, det +1; translation in [-2, 2])."""
    g = np.random.default_rng(seed)
    R, _ = np.linalg.qr(g.normal(size=(3, 3)))
    R *= np.linalg.det(R)
    F = np.eye(4)
    F[:3, :3], F[:3, 3] = R, g.uniform(-2, 2, 3)
    return F


def soa_step(F: np.ndarray, row) -> np.ndarray:
    theta, d, alpha, a = row
    (ct, st_), (ca, sa) = trig.cos_sin(theta), trig.cos_sin(alpha)
    return _soa.to_matrix(_soa.mul_dh(_soa.from_matrix(F), float(ct), float(st_), d, float(ca), float(sa), a), 1)[0]


def rows_step(F: np.ndarray, row) -> np.ndarray:
    out = np.eye(4)
    out[:3] = floats.mul_dh(tuple(map(tuple, F[:3].tolist())), *row)
    return out


@settings(max_examples=300, deadline=None)
@given(angles)
def test_cos_sin_three_ways(x):
    c, s = (float(v) for v in trig.cos_sin(x))
    cf, sf = trig.cos_sin_float(x)
    cq, sq = (float(v[0]) for v in trig.cos_sin_fast(np.array([x])))
    assert abs(c - math.cos(x)) <= 2 * EPS and abs(s - math.sin(x)) <= 2 * EPS
    assert abs(cf - c) <= 2 * EPS and abs(sf - s) <= 2 * EPS
    assert abs(cq - c) <= 8 * EPS and abs(sq - s) <= 8 * EPS
    if abs(x) in (0.0, math.pi / 2, math.pi):  # the rule: exact there, in both exact implementations
        exact = {0.0: (1.0, 0.0), math.pi / 2: (0.0, math.copysign(1.0, x)), math.pi: (-1.0, 0.0)}[abs(x)]
        assert (c, s) == exact and (cf, sf) == exact


@settings(max_examples=300, deadline=None)
@given(rows, st.integers(0, 2**31))
def test_the_dh_step_in_every_layout(row, seed):
    """dh_matrix, the SoA kernel and the plain-float rows: the step alone and after a random frame."""
    T = dhmod.dh_matrix(*row)
    scale = 1.0 + abs(row[1]) + abs(row[3])
    assert np.abs(T - oracle(*row)).max() <= 8 * EPS * scale
    I = np.eye(4)
    for other in (soa_step(I, row), rows_step(I, row), hayati.step_matrix("dh", row)):
        assert np.abs(other - T).max() <= 4 * EPS * scale
    if row[0] in SPECIAL[2:7] and row[2] in SPECIAL[2:7]:  # both angles where the rule is exact
        for other in (soa_step(I, row), rows_step(I, row)):
            assert np.array_equal(other == 0.0, T == 0.0) and np.array_equal(np.abs(other) == 1.0, np.abs(T) == 1.0)
    F = frame(seed)
    want = F @ T
    for other in (soa_step(F, row), rows_step(F, row)):
        assert np.abs(other - want).max() <= 16 * EPS * (scale + 2.0)


@settings(max_examples=60, deadline=None)
@given(st.lists(rows, min_size=1, max_size=7), st.integers(0, 2**31))
def test_batched_step_is_the_scalar_step_row_by_row(table, seed):
    """dh_matrix on arrays and the SoA kernel on arrays of (cos, sin): each entry as the scalar call's."""
    theta, d, alpha, a = (np.array(c, dtype=float) for c in zip(*table))
    T = dhmod.dh_matrix(theta, d, alpha, a)
    ct, st_ = trig.cos_sin(theta)
    ca, sa = trig.cos_sin(alpha)
    F = frame(seed)
    batched = _soa.to_matrix(_soa.mul_dh(_soa.from_matrix(F), ct, st_, d, ca, sa, a), len(table))
    for k, row in enumerate(table):
        scale = 1.0 + abs(row[1]) + abs(row[3])
        assert np.abs(T[k] - dhmod.dh_matrix(*row)).max() <= 4 * EPS * scale
        assert np.abs(batched[k] - F @ dhmod.dh_matrix(*row)).max() <= 16 * EPS * (scale + 2.0)


@settings(max_examples=40, deadline=None)
@given(st.lists(rows, min_size=2, max_size=8), st.sampled_from("RPH"), st.integers(0, 2**31))
def test_dh_fk_and_hayati_fk_are_one_loop(table, jtype, seed):
    """A D-H table and the hayati table of the same rows, every step a D-H step: the same FK, entry for entry
    (one loop computes both), and the product of the rows written out (the oracle)."""
    base, *joints = table
    n = len(joints)
    types = (jtype,) * n
    pitch = np.full(n, 0.1 if jtype == "H" else 0.0)
    dh = dhmod.DHModel(np.array(base), np.array(joints), np.array([0.3, 0.2]), types, pitch=pitch)
    hy = hayati.HayatiModel(np.array(base), np.array(joints), np.array([0.3, 0.2]), ("dh",) * (n + 1), types,
                            pitch=pitch)
    Q = np.random.default_rng(seed).uniform(-3, 3, (4, n))
    T = dhmod.fk(dh, Q)
    assert np.array_equal(T, hayati.fk(hy, Q))
    for q, Tq in zip(Q, T):
        want = oracle(*base)
        for (theta, d, alpha, a), x, h in zip(joints, q, pitch):
            j, k = dhmod.jk(jtype, h)
            want = want @ oracle(theta + j * x, d + k * x, alpha, a)
        want = want @ oracle(0.3, 0.2, 0.0, 0.0)
        reach = 1.0 + sum(abs(r[1]) + abs(r[3]) for r in table) + 4.0
        assert np.abs(Tq - want).max() <= 64 * (n + 2) * EPS * reach
