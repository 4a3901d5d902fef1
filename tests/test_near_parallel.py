"""Near-parallel revolute axes (SPEC section 3, last paragraph).

Two consecutive revolute axes offset by a distance comparable to the length
scale and tilted towards each other by a small angle eps (in the plane that
contains both axes: the classic ill-conditioned case, |d| ~ offset / eps; and
out of that plane).  The chain is a 4-joint arm, the pair in the middle,
turned by a random rotation and moved off the origin, so nothing is
axis-aligned.  For every eps:

* the FK error of the converted D-H table vs the POE model over random q
  (|s_i q_i| <= pi) is within the documented ``poe2dh.error_bound(conv)``;
* a ``ConditioningWarning`` naming both joints fires;
* and, for a sweep of milder angles, a conversion that does not warn
  reproduces FK to the accuracy target (SPEC: warn wherever conditioning
  costs more than the target).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import poe2dh
from poe2dh.core import dh as dhmod
from poe2dh.core import lie, poe
from poe2dh.conversion.standard import rotation_bound

ANGLES = [1e-3, 1e-5, 1e-7, 1e-9, 1e-11]
SEEDS = range(4)
TILTS = [0.0, 0.7]  # direction of the tilt: 0 = in the plane of the two axes (worst case)
NAMES = ("waist", "upper_arm", "forearm", "wrist")
OFFSET = 1.0  # distance between the near-parallel axes
SHIFT = 2.0  # distance the whole robot is moved from the base origin
N_Q = 4000


def random_rotation(g) -> np.ndarray:
    a, b, c, d = (lambda x: x / np.linalg.norm(x))(g.standard_normal(4))
    return np.array([
        [a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)],
        [2 * (b * c + a * d), a * a - b * b + c * c - d * d, 2 * (c * d - a * b)],
        [2 * (b * d - a * c), 2 * (c * d + a * b), a * a - b * b - c * c + d * d],
    ])


def near_parallel_model(eps: float, seed: int, tilt: float = 0.0):
    """(model, scales): joints 2 and 3 (upper_arm, forearm) are at angle eps, OFFSET apart."""
    g = np.random.default_rng(1000 + seed)
    local = [
        (np.array([1.0, 0, 0]), np.array([0.0, 0, -0.5])),  # waist
        (np.array([0.0, 0, 1]), np.array([0.0, 0, 0])),  # upper_arm
        (np.array([math.sin(eps) * math.cos(tilt), math.sin(eps) * math.sin(tilt), math.cos(eps)]),
         np.array([OFFSET, 0, 0.3])),  # forearm
        (np.array([0.0, 1, 0]), np.array([OFFSET, 0, 0.8])),  # wrist
    ]
    R = random_rotation(g)
    t = g.standard_normal(3)
    t *= SHIFT / np.linalg.norm(t)
    scales = g.uniform(0.5, 2.0, 4)
    twists = []
    for (u, r), s in zip(local, scales):
        u, r = R @ u, R @ r + t
        twists.append(s * np.concatenate([u, -np.cross(u, r)]))
    M = np.eye(4)
    M[:3, :3] = R @ random_rotation(g)
    M[:3, 3] = R @ np.array([OFFSET, 0.2, 1.0]) + t
    model = poe.POEModel(np.array(twists), M, ("R",) * 4, names=NAMES)
    return model, scales


def convert_recording(model):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        conv = poe2dh.convert(model)
    return conv, [w for w in caught if issubclass(w.category, poe2dh.ConditioningWarning)]


def fk_error(model, conv, scales, seed: int = 0) -> float:
    """max |p_DH(q) - p_POE(q)| over random q with |s_i q_i| <= pi."""
    g = np.random.default_rng(seed)
    q = g.uniform(-math.pi, math.pi, (N_Q, model.n)) / scales
    q[0] = 0.0
    q[1] = math.pi / scales
    q[2] = -math.pi / scales
    p_dh = dhmod.fk(conv.dh, q)[:, :3, 3]
    p_poe = poe.fk(model, q)[:, :3, 3]
    return float(np.abs(p_dh - p_poe).max())


def rotation_error(model, conv, scales, seed: int = 0) -> float:
    """max rotation angle between FK of the table and of the model over the same q as fk_error."""
    g = np.random.default_rng(seed)
    q = g.uniform(-math.pi, math.pi, (N_Q, model.n)) / scales
    R = np.einsum("nji,njk->nik", poe.fk(model, q)[:, :3, :3], dhmod.fk(conv.dh, q)[:, :3, :3])
    return float(np.linalg.norm(lie.log3(R), axis=1).max())


def test_geometry_is_what_it_claims():
    """The fixture: axes 2 and 3 at angle eps, the robot off the origin and not axis-aligned."""
    for eps in ANGLES:
        for tilt in TILTS:
            model, scales = near_parallel_model(eps, 0, tilt)
            w2 = model.twists[1, :3] / scales[1]
            w3 = model.twists[2, :3] / scales[2]
            assert abs(np.linalg.norm(np.cross(w2, w3)) - math.sin(eps)) <= 1e-15 + 1e-9 * eps
            assert np.abs(w2).min() > 1e-3  # not axis-aligned
            assert poe.length_scale(model) > SHIFT / 2


@pytest.mark.parametrize("tilt", TILTS)
@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("eps", ANGLES)
def test_fk_error_within_documented_bound(eps, seed, tilt):
    model, scales = near_parallel_model(eps, seed, tilt)
    conv, _ = convert_recording(model)
    err = fk_error(model, conv, scales)
    bound = poe2dh.error_bound(conv)
    assert err <= bound, f"eps={eps:g}: FK error {err:.3g} exceeds documented bound {bound:.3g}"
    rot = rotation_error(model, conv, scales)
    rbound = rotation_bound(conv)
    assert rot <= rbound, f"eps={eps:g}: rotation error {rot:.3g} exceeds documented bound {rbound:.3g}"


@pytest.mark.parametrize("tilt", TILTS)
@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("eps", ANGLES)
def test_conditioning_warning_names_both_joints(eps, seed, tilt):
    model, _ = near_parallel_model(eps, seed, tilt)
    with pytest.warns(poe2dh.ConditioningWarning) as record:
        poe2dh.convert(model)
    messages = [str(w.message) for w in record if issubclass(w.category, poe2dh.ConditioningWarning)]
    assert any("upper_arm" in m and "forearm" in m for m in messages), messages


@pytest.mark.parametrize("eps", ANGLES)
def test_conversion_warnings_method_agrees_with_emitted(eps):
    model, _ = near_parallel_model(eps, 0)
    conv, caught = convert_recording(model)
    assert [str(w.message) for w in caught] == conv.warnings()
    # warn=False silences them and changes nothing else
    with warnings.catch_warnings():
        warnings.simplefilter("error", poe2dh.ConditioningWarning)
        quiet = poe2dh.convert(model, warn=False)
    np.testing.assert_array_equal(quiet.dh.joints, conv.dh.joints)


@pytest.mark.parametrize("eps", ANGLES)
def test_well_separated_control_does_not_warn(eps):
    """Control: the same robot with the pair turned 90 degrees apart is well conditioned."""
    model, _ = near_parallel_model(math.pi / 2 - eps, 0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", poe2dh.ConditioningWarning)
        poe2dh.convert(model)


@pytest.mark.parametrize("tilt", TILTS)
@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("eps", [3e-2, 1e-2, 5e-3, 3e-3, 1e-3])
def test_no_warning_means_fk_within_target(eps, seed, tilt):
    """SPEC: warn wherever conditioning costs more than the accuracy target.

    So a conversion that stays silent must reproduce FK to the target (relative
    to L).  Allowance: the same again for the plain rounding of two float64 FK
    evaluations (the well-conditioned control of this 4-joint robot measures
    0.9e-15..2.7e-15 of L, a quarter of that allowance at the default 1e-14).
    """
    model, scales = near_parallel_model(eps, seed, tilt)
    conv, caught = convert_recording(model)
    if caught:
        return
    err = fk_error(model, conv, scales)
    limit = 2 * conv.target * conv.length_scale
    assert err <= limit, (
        f"no ConditioningWarning, but FK error {err:.3g} = {err / conv.length_scale:.2g} L exceeds "
        f"2 x target ({conv.target:g} L); the largest estimated step cost was "
        f"{max(s.cost for s in conv.steps) / conv.length_scale:.2g} L")
