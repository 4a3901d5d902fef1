"""Golden data, SPEC section 5: the PUMA 560 of Okamura & Park (lengths in mm).

The POE matrices are the exact inputs of SPEC section 5 (columns 1-6 joint
twists, unnormalised; column 7 the tool twist xi_T = log(M), so M = exp(xi_T)).
The expected D-H tables, pitches and scales are the SPEC's digits (12
significant digits for the actual robot).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

import poe2dh
from poe2dh.core import dh as dhmod
from poe2dh.core import joints, lie, poe

PI = math.pi

POE_NOMINAL = np.array([
    [0, 0, 0, 0, 0, 0, 0],
    [0, -1, -1, 0, -1, 0, 0],
    [1, 0, 0, -1, 0, -1, 0],
    [0, 0, 0, -50, -20, -50, 250],
    [0, 0, 0, 250, 0, 250, 50],
    [0, 0, -100, 0, -250, 0, -20],
], dtype=float)

POE_ACTUAL = np.array([
    [0.04, 0, 0.178, 0.062, 0.001, 0.095, 0.02],
    [-0.02, -1.00002, -0.984, 0.013, -1.00004, 0.031, -0.01],
    [0.999, 0, -0.001, -0.998, 0, -0.995, 0.01],
    [0.02, -0.02, -0.07, -51, -20.6, -51, 249],
    [0.04, 0, 0.009, 249, -0.0206, 249, 51],
    [0, 0.05, -101, 0.0752, -249, 0, -20.6],
], dtype=float)



def matrix_text(P: np.ndarray, header: str = "") -> str:
    """A SPEC matrix as the seed's text format (one row per line), for tests that write POE files."""
    return header + "".join(" ".join(repr(float(x)) for x in row) + "\n" for row in P)


# rows: base, joints 1-6, tool; columns theta, d, alpha, a
DH_NOMINAL = [
    (0, 0, 0, 0),
    (0, 0, PI / 2, 0),
    (0, 0, 0, 100),
    (0, -50, PI / 2, 150),
    (PI, 20, PI / 2, 0),
    (PI, 0, PI / 2, 0),
    (0, 0, PI, 0),
    (0, 0),
]
DH_ACTUAL = [
    (1.107148717794, 1.000000000000, 0.044736257719, 0),
    (2.034043655921, -1.021387604553, -1.550795003223, 0.009150842795),
    (-1.536395582082, -567.655372960, 0.178961809836, 0.511360527045),
    (-1.501902354354, 552.751756313, 1.571554342786, 153.303501360),
    (-2.964042829706, 30.1921974154, 1.583734573805, 1.836492160596),
    (-3.108430442480, -0.792683495265, 1.601706066855, 3.176146127619),
    (1.445164068675, -37.0572699657, 3.055632217495, -0.720188434419),
    (1.451891056363, -35.4327607617),
]
PITCH_ACTUAL = [0, 0, 0.0796887016334, -4.9599157e-5, 8.239333e-7, 2.87396838635]
SCALE_ACTUAL = [1.0000005, 1.00002, 0.99997049956, 1.0000085, 1.0000405, 1.0000055]
TYPES_ACTUAL = ("R", "R", "H", "H", "H", "H")

CASES = {
    "nominal": (POE_NOMINAL, DH_NOMINAL, [0.0] * 6, [1.0] * 6, ("R",) * 6),
    "actual": (POE_ACTUAL, DH_ACTUAL, PITCH_ACTUAL, SCALE_ACTUAL, TYPES_ACTUAL),
}


def split(P):
    """6 x (n+1) POE matrix -> (twists (n, 6), M = exp(xi_T))."""
    return P[:, :-1].T.copy(), lie.exp(P[:, -1])


def infer_types(P):
    tw, M = split(P)
    # length_scale only uses the types to skip prismatic joints; none here.
    L = poe.length_scale(poe.POEModel(tw, M, ("R",) * tw.shape[0]))
    return tuple(joints.infer_type(xi, L) for xi in tw), L


def model_of(name) -> poe.POEModel:
    P, _, _, _, types = CASES[name]
    tw, M = split(P)
    return poe.POEModel(tw, M, types, names=tuple(f"j{i + 1}" for i in range(6)), length_unit="mm")


def golden_dh(name) -> dhmod.DHModel:
    """The SPEC's table typed in by hand (not produced by the converter)."""
    _, rows, pitch, scale, types = CASES[name]
    return dhmod.DHModel(np.array(rows[0], float), np.array(rows[1:7], float), np.array(rows[7], float),
                         types, pitch=np.array(pitch, float), scale=np.array(scale, float))


def assert_angle(actual, expected, what):
    assert abs(actual - expected) <= 1e-9, f"{what}: {actual!r} != {expected!r}"


def assert_length(actual, expected, what):
    assert abs(actual - expected) <= 1e-9 * max(abs(expected), 1.0), f"{what}: {actual!r} != {expected!r}"


class TestInputs:
    def test_tool_column_is_log_of_M(self):
        for P in (POE_NOMINAL, POE_ACTUAL):
            M = lie.exp(P[:, -1])
            ref = pin.exp6(pin.Motion(P[3:, -1].copy(), P[:3, -1].copy())).homogeneous
            np.testing.assert_allclose(M, ref, atol=1e-12)
            np.testing.assert_allclose(lie.log(M), P[:, -1], atol=1e-12)

    def test_nominal_tool_is_a_pure_translation(self):
        M = lie.exp(POE_NOMINAL[:, -1])
        np.testing.assert_array_equal(M[:3, :3], np.eye(3))
        np.testing.assert_array_equal(M[:3, 3], [250, 50, -20])

    @pytest.mark.parametrize("name", ["nominal", "actual"])
    def test_infer_type(self, name):
        types, L = infer_types(CASES[name][0])
        assert types == CASES[name][4]
        assert L > 0

    def test_infer_type_basics(self):
        L = 100.0
        assert joints.infer_type(np.array([0, 0, 0, 0, 0, 2.0]), L) == "P"
        assert joints.infer_type(np.array([0, 0, 1.0, 5, 0, 0]), L) == "R"
        assert joints.infer_type(np.array([0, 0, 1.0, 5, 0, 1e-3]), L) == "H"
        # a pitch of a few eps of the length scale is rounding, not a screw
        assert joints.infer_type(np.array([0, 0, 1.0, 5, 0, 1e-15 * L]), L) == "R"

    def test_actual_pitch_is_w_dot_v(self):
        # The H joints' pitch is wbar . vbar = w . v / |w|^2 (SPEC section 1).
        tw, _ = split(POE_ACTUAL)
        for i, xi in enumerate(tw):
            h = xi[:3] @ xi[3:] / (xi[:3] @ xi[:3])
            assert abs(h - PITCH_ACTUAL[i]) <= 1e-9


@pytest.mark.parametrize("name", ["nominal", "actual"])
class TestPuma:
    def test_table(self, name):
        _, rows, pitch, scale, types = CASES[name]
        dh = poe2dh.poe_to_dh(model_of(name))
        got = [tuple(dh.base)] + [tuple(r) for r in dh.joints] + [tuple(dh.tool)]
        labels = ["base"] + [f"joint {i}" for i in range(1, 7)] + ["tool"]
        for label, g, e in zip(labels, got, rows):
            assert len(g) == len(e)
            assert_angle(g[0], e[0], f"{label} theta")
            assert_length(g[1], e[1], f"{label} d")
            if len(e) == 4:
                assert_angle(g[2], e[2], f"{label} alpha")
                assert_length(g[3], e[3], f"{label} a")
        assert dh.types == types
        for i in range(6):
            assert_length(dh.pitch[i], pitch[i], f"joint {i + 1} pitch")
            assert_length(dh.scale[i], scale[i], f"joint {i + 1} scale")

    def test_table_with_inferred_types(self, name):
        P = CASES[name][0]
        types, _ = infer_types(P)
        tw, M = split(P)
        dh = poe2dh.poe_to_dh(poe.POEModel(tw, M, types))
        ref = poe2dh.poe_to_dh(model_of(name))
        np.testing.assert_array_equal(dh.joints, ref.joints)
        np.testing.assert_array_equal(dh.base, ref.base)
        np.testing.assert_array_equal(dh.tool, ref.tool)

    def test_hand_built_table_reproduces_poe_fk(self, name):
        # The golden digits are rounded to 12 significant digits, so 1e-6 (mm / rad).
        model = model_of(name)
        table = golden_dh(name)
        q = np.random.default_rng(5).uniform(-PI, PI, (500, 6))
        q[0] = 0.0
        T_dh = dhmod.fk(table, q)
        T_poe = poe.fk(model, q)
        np.testing.assert_allclose(T_dh[:, :3, 3], T_poe[:, :3, 3], rtol=0, atol=1e-6)
        np.testing.assert_allclose(T_dh[:, :3, :3], T_poe[:, :3, :3], rtol=0, atol=1e-6)

    def test_poe_fk_matches_pinocchio_product(self, name):
        model = model_of(name)
        P = CASES[name][0]
        g = np.random.default_rng(6)
        for q in g.uniform(-PI, PI, (20, 6)):
            T = np.eye(4)
            for i in range(6):
                xi = P[:, i] * q[i]
                T = T @ pin.exp6(pin.Motion(xi[3:].copy(), xi[:3].copy())).homogeneous
            T = T @ pin.exp6(pin.Motion(P[3:, 6].copy(), P[:3, 6].copy())).homogeneous
            np.testing.assert_allclose(poe.fk(model, q), T, rtol=0, atol=1e-9)

    def test_converted_table_fk_is_exact(self, name):
        model = model_of(name)
        dh = poe2dh.poe_to_dh(model)
        q = np.random.default_rng(7).uniform(-PI, PI, (500, 6))
        L = poe.length_scale(model)
        T_dh, T_poe = dhmod.fk(dh, q), poe.fk(model, q)
        assert np.abs(T_dh[:, :3, 3] - T_poe[:, :3, 3]).max() <= 1e-12 * L
        assert np.abs(T_dh[:, :3, :3] - T_poe[:, :3, :3]).max() <= 1e-12

    def test_back_to_poe(self, name):
        model = model_of(name)
        back = poe2dh.dh_to_poe(poe2dh.poe_to_dh(model))
        L = poe.length_scale(model)
        np.testing.assert_allclose(back.twists[:, :3], model.twists[:, :3], rtol=0, atol=1e-12)
        np.testing.assert_allclose(back.twists[:, 3:], model.twists[:, 3:], rtol=0, atol=1e-12 * L)
        np.testing.assert_allclose(back.M[:3, :3], model.M[:3, :3], rtol=0, atol=1e-12)
        np.testing.assert_allclose(back.M[:3, 3], model.M[:3, 3], rtol=0, atol=1e-12 * L)


def test_nominal_exact_entries():
    """The nominal table's 0, pi/2 and pi entries: zeros exactly 0 (never -0.0), pi exactly +pi."""
    dh = poe2dh.poe_to_dh(model_of("nominal"))
    flat = np.concatenate([dh.base, dh.joints.ravel(), dh.tool])
    exp = np.concatenate([np.array(DH_NOMINAL[0], float), np.array(DH_NOMINAL[1:7], float).ravel(),
                          np.array(DH_NOMINAL[7], float)])
    for g, e in zip(flat, exp):
        if e == 0.0:
            assert g == 0.0 and math.copysign(1.0, g) == 1.0
        elif e == PI:
            assert g == PI
        else:
            assert abs(g - e) <= 1e-12 * max(1.0, abs(e))


def test_actual_ill_conditioned_pair():
    """Joints 2-3 of the actual robot: d ~ -+560 from a 0.18 rad deviation (SPEC section 5)."""
    dh = poe2dh.poe_to_dh(model_of("actual"))
    assert dh.joints[1, 1] < -500 and dh.joints[2, 1] > 500
    assert abs(dh.joints[1, 2] - 0.178961809836) <= 1e-9
