"""The tool step (Lemma 4) is exact whatever its conditioning, or warns with its bound.

A tool z-axis nearly parallel to the last joint axis leaves the step's theta_1 and theta_t each
ill-determined (~eps / tilt), though their sum is not: taking theta_t from what is left of the tool
pose after Rz(theta_1) Rx(alpha) keeps the table's FK exact.  Random chains (off the origin and
rotated), the tool axis 1e-3 ... 1e-12 rad off the last axis, parallel or anti-parallel, on that
axis or off it; the reference is the POE model's own FK.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import poe2dh
from poe2dh.conversion.standard import error_bound, rotation_bound
from poe2dh.core import dh as dh_mod, poe as poe_mod

#: What a well-conditioned table's FK holds to, relative to the length scale (measured ~1e-15).
EXACT = 1e-13


def _rotation(axis, angle) -> np.ndarray:
    """Rodrigues: rotation by angle (rad) about the unit vector along axis."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * (K @ K)


def _unit(g) -> np.ndarray:
    v = g.normal(size=3)
    return v / np.linalg.norm(v)


def _rotation_errors(A, B) -> np.ndarray:
    """Angle (rad) of A^T B per configuration, from atan2(|sin|, cos): accurate near 0."""
    E = np.einsum("nji,njk->nik", A, B)
    c = (np.trace(E, axis1=1, axis2=2) - 1) / 2
    s = np.linalg.norm(np.stack([E[:, 2, 1] - E[:, 1, 2], E[:, 0, 2] - E[:, 2, 0], E[:, 1, 0] - E[:, 0, 1]], -1),
                       axis=-1) / 2
    return np.arctan2(s, c)


@st.composite
def tool_near_last_axis(draw):
    """(POE model, tilt): a generic chain of 1-6 joints, then a tool whose z-axis is tilt rad off the last axis."""
    seed = draw(st.integers(0, 2**32 - 1))
    n = draw(st.integers(1, 6))
    types = draw(st.lists(st.sampled_from("RRRPH"), min_size=n, max_size=n).map("".join))
    types = types[:-1] + draw(st.sampled_from("RRH"))  # the last axis has a position (P: see test below)
    tilt = 10.0 ** -draw(st.floats(3, 12))
    anti = draw(st.booleans())
    on_axis = draw(st.booleans())
    L = 10.0 ** draw(st.floats(-3, 3))
    g = np.random.default_rng(seed)
    R0, p0 = _rotation(_unit(g), g.uniform(0, math.pi)), g.normal(size=3) * L  # off the origin and rotated
    twists, w, p = [], _unit(g), p0
    for t in types:
        # each axis at a generic angle to the one before (sine >= 0.3): only the tool step is near-parallel
        while True:
            w_next = _unit(g)
            if np.linalg.norm(np.cross(w, w_next)) >= 0.3:
                break
        w, p = w_next, p + g.normal(size=3) * L / 2
        wb, pb = R0 @ w, R0 @ p + p0
        if t == "P":
            twists.append(np.r_[np.zeros(3), wb])
        else:
            twists.append(np.r_[wb, -np.cross(wb, pb) + (0.1 * L * wb if t == "H" else 0)])
    w_last, p_last = R0 @ w, R0 @ p + p0
    perp = np.cross(w_last, _unit(g))
    perp /= np.linalg.norm(perp)
    z = _rotation(perp, tilt) @ (-w_last if anti else w_last)
    x = np.cross(z, _unit(g))
    x /= np.linalg.norm(x)
    M = np.eye(4)
    M[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    M[:3, 3] = p_last + g.uniform(-1, 1) * L * w_last + (0 if on_axis else g.uniform(0.1, 1) * L * perp)
    return poe_mod.POEModel(np.array(twists), M, types, length_unit="m"), tilt


def _check(model, seed=0):
    """The D-H table's FK against the POE model's: exact without a warning, within the bound with one."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", poe2dh.ConditioningWarning)
        conv = poe2dh.convert(model)
    warned = [str(w.message) for w in caught if issubclass(w.category, poe2dh.ConditioningWarning)]
    L = conv.length_scale
    # angles in [-pi, pi], prismatic travel in [-L, L] (what verify samples without limits)
    Q = poe_mod.sample_configurations(model, 32, np.random.default_rng(seed))
    Td, Tp = dh_mod.fk(conv.dh, Q), poe_mod.fk(model, Q)
    pos = float(np.linalg.norm(Td[:, :3, 3] - Tp[:, :3, 3], axis=1).max())
    rot = float(_rotation_errors(Td[:, :3, :3], Tp[:, :3, :3]).max())
    if not warned:
        assert pos <= EXACT * L and rot <= EXACT, (pos / L, rot, "no warning")
    else:
        assert any("tool z-axis" in w for w in warned), warned
        assert pos <= error_bound(conv) + EXACT * L, (pos / L, error_bound(conv) / L)
        assert rot <= rotation_bound(conv) + EXACT, (rot, rotation_bound(conv))
    return pos / L, rot, bool(warned)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=tool_near_last_axis())
def test_tool_axis_near_the_last_axis_is_exact_or_warns_with_its_bound(case):
    _check(case[0])


def test_the_issue_case_one_nanoradian_on_the_axis():
    """A tool z-axis 1e-9 rad off the last joint axis, its origin on that axis: FK used to be 2.2e-7 rad off
    with no warning (theta_1 and theta_t each taken from entries of size 1e-9); now exact, without a warning."""
    g = np.random.default_rng(3)
    worst = 0.0
    for _ in range(20):
        w = _unit(g)
        perp = np.cross(w, _unit(g))
        perp /= np.linalg.norm(perp)
        for anti in (False, True):
            M = np.eye(4)
            z = _rotation(perp, 1e-9) @ (-w if anti else w)
            x = np.cross(z, _unit(g))
            x /= np.linalg.norm(x)
            M[:3, :3] = np.column_stack([x, np.cross(z, x), z])
            M[:3, 3] = np.array([0.3, -0.2, 0.5]) + 0.2 * w
            tw = np.array([np.r_[w, -np.cross(w, [0.3, -0.2, 0.5])]])
            pos, rot, warned = _check(poe_mod.POEModel(tw, M, "R", length_unit="m"))
            assert not warned
            worst = max(worst, rot)
    assert worst <= 1e-14, worst


def test_after_a_prismatic_joint():
    """The last joint prismatic (no axis position): the tool step's rotation is exact at any tilt."""
    g = np.random.default_rng(5)
    for tilt in (1e-4, 1e-8, 1e-12):
        w1, w2 = _unit(g), _unit(g)
        tw = np.array([np.r_[w1, -np.cross(w1, [0.1, 0.2, 0.3])], np.r_[np.zeros(3), w2]])
        M = np.eye(4)
        perp = np.cross(w2, _unit(g))
        z = _rotation(perp, tilt) @ w2
        x = np.cross(z, _unit(g))
        x /= np.linalg.norm(x)
        M[:3, :3] = np.column_stack([x, np.cross(z, x), z])
        M[:3, 3] = [0.4, 0.1, -0.2]
        _check(poe_mod.POEModel(tw, M, "RP", length_unit="m"))
