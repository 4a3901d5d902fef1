"""SE(3) primitives of poe2dh.lie, one class per primitive.

Expected values come from Pinocchio (an independent implementation) or from
mathematical identities; never from the function under test alone.  Our
twists are (w, v), angular first; Pinocchio's Motion is (linear, angular),
so ``pin.Motion(v, w)``.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from poe2dh.core import lie

RNG_SEED = 20190201


def rng(k: int = 0) -> np.random.Generator:
    return np.random.default_rng(RNG_SEED + k)


def unit(x):
    x = np.asarray(x, dtype=float)
    return x / np.linalg.norm(x, axis=-1, keepdims=True)


def random_unit(g, size=()):
    return unit(g.standard_normal(tuple(np.atleast_1d(size)) + (3,) if size != () else (3,)))


def random_twists(g, n, angles):
    """n twists (w, v) with |w| = angles (broadcast), random axis and random v of order 1."""
    u = unit(g.standard_normal((n, 3)))
    w = u * np.asarray(angles, dtype=float).reshape(-1, 1)
    v = g.uniform(-2.0, 2.0, (n, 3))
    return np.concatenate([w, v], axis=1)


def pin_exp(xi) -> np.ndarray:
    xi = np.asarray(xi, dtype=float)
    return pin.exp6(pin.Motion(xi[3:].copy(), xi[:3].copy())).homogeneous


def pin_log(T) -> np.ndarray:
    m = pin.log6(pin.SE3(np.asarray(T, dtype=float).copy()))
    return np.concatenate([m.angular, m.linear])


#: The series' number type: 80-bit long double where the platform has it (x86), else 28-digit decimals (long
#: double is plain float64 on MSVC and Apple arm64): the reference's precision is checked, never assumed.
EXTENDED = np.longdouble if np.finfo(np.longdouble).eps <= 2.0**-63 else None


def exp_series(xi, number=None) -> np.ndarray:
    """exp of the 4x4 matrix [xi] by scaling-and-squaring Taylor series in extended precision.

    A reference independent of both lie.exp and Pinocchio, accurate to ~1e-18
    (long double with a 64-bit mantissa, or decimal.Decimal in a 28-digit context); rounded to float64 on return.
    """
    import decimal

    number = number or EXTENDED or _decimal
    with decimal.localcontext(decimal.Context(prec=28)):
        return _series(xi, number)


def _series(xi, number) -> np.ndarray:
    X = np.array([[number(0.0)] * 4 for _ in range(4)], dtype=object if number is _decimal else number)
    w = [number(float(c)) for c in xi[:3]]
    X[0, 1], X[0, 2], X[1, 0], X[1, 2], X[2, 0], X[2, 1] = -w[2], w[1], w[2], -w[0], -w[1], w[0]
    for r in range(3):
        X[r, 3] = number(float(xi[3 + r]))
    k = 10
    X = X / number(2**k)
    E = np.array([[number(float(r == c)) for c in range(4)] for r in range(4)], dtype=X.dtype)
    term = E.copy()
    for i in range(1, 25):
        term = term @ X / number(i)
        E = E + term
    for _ in range(k):
        E = E @ E
    return np.array([[float(x) for x in row] for row in E])


def _decimal(x):
    import decimal

    return decimal.Decimal(x)  # exact for a float or an int; the arithmetic rounds to the context's 28 digits


def test_the_series_reference_is_the_same_in_either_number_type():
    """Both reference paths run on every platform: the decimal one (where long double is float64) agrees
    with long double to the reference's own accuracy where that is extended."""
    for xi in random_twists(rng(23), 3, 2.5):
        D = exp_series(xi, _decimal)
        np.testing.assert_allclose(D, lie.exp(xi), rtol=0, atol=2e-15)
        if EXTENDED is not None:
            # each is within ~1e-18 of exp before its rounding to float64: at most one ulp apart after it
            assert np.all(np.abs(D - exp_series(xi, EXTENDED)) <= np.spacing(np.abs(D)))


def random_transform(g, scale: float = 2.0) -> np.ndarray:
    """A random rigid transform built with Pinocchio (independent of lie.exp)."""
    w = random_unit(g) * g.uniform(0, math.pi)
    v = g.uniform(-scale, scale, 3)
    return pin_exp(np.concatenate([w, v]))


def rot_about(u, angle) -> np.ndarray:
    """Rodrigues rotation written out by hand: cos I + sin [u] + (1 - cos) u u^T."""
    u = unit(u)
    K = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    return math.cos(angle) * np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * np.outer(u, u)


# A spread of rotation angles: tiny (incl. the Taylor branch and 1e-9), the
# branch switch at 1e-4, generic, and near pi (down to pi - 1e-9).
ANGLES = [0.0, 1e-12, 1e-9, 1e-6, 9.9e-5, 1e-4, 1.01e-4, 1e-2, 0.5, 1.0, 2.0, 2.0943951, 2.1, 3.0,
          math.pi - 1e-3, math.pi - 1e-6, math.pi - 1e-9, math.pi]


# --------------------------------------------------------------------------- hat / vee
class TestHat3Vee3:
    def test_hat3_is_cross_product(self):
        g = rng(1)
        w = g.standard_normal((50, 3))
        x = g.standard_normal((50, 3))
        np.testing.assert_allclose(np.einsum("nij,nj->ni", lie.hat3(w), x), np.cross(w, x), rtol=0, atol=1e-14)

    def test_hat3_is_skew(self):
        W = lie.hat3(rng(2).standard_normal((7, 3)))
        np.testing.assert_array_equal(W, -np.swapaxes(W, -1, -2))

    def test_vee3_inverts_hat3_exactly(self):
        w = rng(3).standard_normal((40, 3))
        np.testing.assert_array_equal(lie.vee3(lie.hat3(w)), w)

    def test_hat3_inverts_vee3_on_skew_matrices(self):
        A = rng(4).standard_normal((10, 3, 3))
        S = A - np.swapaxes(A, -1, -2)
        np.testing.assert_allclose(lie.hat3(lie.vee3(S)), S, rtol=0, atol=1e-15)

    def test_vee3_takes_antisymmetric_part(self):
        A = rng(5).standard_normal((10, 3, 3))
        Asym = A + np.swapaxes(A, -1, -2)
        np.testing.assert_allclose(lie.vee3(Asym), 0.0, atol=1e-15)


class TestHatVee:
    def test_hat_layout(self):
        xi = np.array([1.0, 2, 3, 4, 5, 6])
        X = lie.hat(xi)
        expected = np.array([[0, -3, 2, 4], [3, 0, -1, 5], [-2, 1, 0, 6], [0, 0, 0, 0]], dtype=float)
        np.testing.assert_array_equal(X, expected)

    def test_vee_inverts_hat_exactly(self):
        xi = rng(6).standard_normal((3, 4, 6))
        np.testing.assert_array_equal(lie.vee(lie.hat(xi)), xi)

    def test_hat_inverts_vee_on_se3(self):
        xi = rng(7).standard_normal((25, 6))
        X = lie.hat(xi)
        np.testing.assert_array_equal(lie.hat(lie.vee(X)), X)

    def test_hat_acts_on_points_as_velocity(self):
        # [xi] (p, 1) = (w x p + v, 0)
        g = rng(8)
        xi = g.standard_normal(6)
        p = g.standard_normal(3)
        out = lie.hat(xi) @ np.append(p, 1.0)
        np.testing.assert_allclose(out[:3], np.cross(xi[:3], p) + xi[3:], atol=1e-14)
        assert out[3] == 0.0

    def test_batch_shapes(self):
        xi = np.zeros((2, 3, 6))
        assert lie.hat(xi).shape == (2, 3, 4, 4)
        assert lie.vee(np.zeros((2, 3, 4, 4))).shape == (2, 3, 6)
        assert lie.hat3(np.zeros((2, 3, 3))).shape == (2, 3, 3, 3)
        assert lie.vee3(np.zeros((2, 3, 3, 3))).shape == (2, 3, 3)


# --------------------------------------------------------------------------- exp
class TestExp:
    @pytest.mark.parametrize("angle", ANGLES)
    def test_exp_matches_pinocchio_exp6(self, angle):
        g = rng(10 + int(angle * 1e6) % 1000)
        xis = random_twists(g, 20, angle)
        for xi in xis:
            np.testing.assert_allclose(lie.exp(xi), pin_exp(xi), rtol=0, atol=5e-15)

    def test_exp_matches_pinocchio_for_random_twists(self):
        g = rng(11)
        xis = np.concatenate([random_twists(g, 200, g.uniform(0, 3 * math.pi, 200)),
                              random_twists(g, 50, 10.0 ** g.uniform(-12, -2, 50))])
        T = lie.exp(xis)
        for xi, Ti in zip(xis, T):
            # Pinocchio's own exp6 loses up to ~4e-13 for angles in (1e-4, 1e-2)
            # (measured against the extended-precision series below), so the
            # Pinocchio comparison is 1e-12 and the tight one is against the series.
            np.testing.assert_allclose(Ti, pin_exp(xi), rtol=0, atol=1e-12)
            np.testing.assert_allclose(Ti, exp_series(xi), rtol=0, atol=3e-15)

    @pytest.mark.parametrize("angle", ANGLES + [3e-4, 1e-3, 3e-3])
    def test_exp_matches_extended_precision_series(self, angle):
        for xi in random_twists(rng(19), 40, angle):
            np.testing.assert_allclose(lie.exp(xi), exp_series(xi), rtol=0, atol=2e-15)

    def test_exp_of_pure_translation(self):
        v = np.array([0.3, -2.0, 5.0])
        T = lie.exp(np.concatenate([np.zeros(3), v]))
        np.testing.assert_array_equal(T[:3, :3], np.eye(3))
        np.testing.assert_array_equal(T[:3, 3], v)
        np.testing.assert_array_equal(T[3], [0, 0, 0, 1])

    def test_exp_of_zero_is_identity(self):
        np.testing.assert_array_equal(lie.exp(np.zeros(6)), np.eye(4))

    def test_exp_of_revolute_screw_fixes_the_axis(self):
        # A pure rotation about the line through r with direction u leaves points of the line fixed.
        g = rng(12)
        for _ in range(20):
            u, r, th = random_unit(g), g.uniform(-3, 3, 3), g.uniform(-4, 4)
            xi = np.concatenate([u, -np.cross(u, r)]) * th
            T = lie.exp(xi)
            for t in (-1.0, 0.0, 2.5):
                p = r + t * u
                np.testing.assert_allclose(T[:3, :3] @ p + T[:3, 3], p, atol=1e-13)
            np.testing.assert_allclose(T[:3, :3], rot_about(u, th), atol=1e-14)

    def test_exp_of_helical_screw_advances_along_axis(self):
        g = rng(13)
        u, r, th, h = random_unit(g), g.uniform(-3, 3, 3), 1.3, 0.7
        xi = np.concatenate([u, -np.cross(u, r) + h * u]) * th
        T = lie.exp(xi)
        np.testing.assert_allclose(T[:3, :3] @ r + T[:3, 3], r + h * th * u, atol=1e-13)

    def test_exp_is_a_rigid_transform(self):
        T = lie.exp(random_twists(rng(14), 100, rng(15).uniform(0, 10, 100)))
        R = T[:, :3, :3]
        np.testing.assert_allclose(np.swapaxes(R, -1, -2) @ R, np.broadcast_to(np.eye(3), R.shape), atol=1e-14)
        np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-14)
        np.testing.assert_array_equal(T[:, 3], np.broadcast_to([0, 0, 0, 1], (100, 4)))

    def test_exp_one_parameter_subgroup(self):
        # exp(a xi) exp(b xi) = exp((a + b) xi)
        g = rng(16)
        for xi in random_twists(g, 20, 1.0):
            a, b = g.uniform(-2, 2, 2)
            np.testing.assert_allclose(lie.exp(a * xi) @ lie.exp(b * xi), lie.exp((a + b) * xi), atol=1e-13)

    def test_exp_batch_two_leading_axes(self):
        g = rng(17)
        xi = random_twists(g, 15, g.uniform(0, math.pi, 15)).reshape(3, 5, 6)
        xi[0, 0, :3] *= 1e-9
        xi[1, 2, :3] = unit(xi[1, 2, :3]) * (math.pi - 1e-9)
        T = lie.exp(xi)
        assert T.shape == (3, 5, 4, 4)
        for i in range(3):
            for j in range(5):
                np.testing.assert_allclose(T[i, j], pin_exp(xi[i, j]), rtol=0, atol=1e-14)

    def test_exp3_matches_pinocchio(self):
        g = rng(18)
        for angle in ANGLES:
            w = random_unit(g) * angle
            np.testing.assert_allclose(lie.exp3(w), pin.exp3(w), rtol=0, atol=5e-15)
        W = random_unit(g, (2, 4)) * g.uniform(0, 3, (2, 4, 1))
        R = lie.exp3(W)
        assert R.shape == (2, 4, 3, 3)
        for i in range(2):
            for j in range(4):
                np.testing.assert_allclose(R[i, j], pin.exp3(W[i, j]), atol=1e-14)


# --------------------------------------------------------------------------- log
class TestLog:
    @pytest.mark.parametrize("angle", [a for a in ANGLES if a < math.pi])
    def test_log_inverts_exp_below_pi(self, angle):
        g = rng(20 + int(angle * 1e6) % 1000)
        xis = random_twists(g, 30, angle)
        out = lie.log(lie.exp(xis))
        # log is well conditioned on |w| < pi (V^-1 stays bounded up to pi and
        # the axis near pi comes from the symmetric part): a few eps throughout.
        np.testing.assert_allclose(out, xis, rtol=0, atol=5e-15)

    def test_log_matches_pinocchio_log6(self):
        g = rng(21)
        for _ in range(200):
            T = random_transform(g)
            ours, ref = lie.log(T), pin_log(T)
            t = np.linalg.norm(ref[:3])
            # Pinocchio's log6 itself loses ~1e-14/(pi - t) near pi (measured: its
            # exp(log(T)) misses T by 1.4e-12 at pi - t = 0.01), so compare
            # tightly only away from pi; everywhere, exp(log(T)) must be T.
            if t < math.pi - 0.2:
                assert abs(np.linalg.norm(ours[:3]) - t) <= 1e-14
                np.testing.assert_allclose(ours, ref, rtol=0, atol=1e-13)
            np.testing.assert_allclose(exp_series(ours), T, rtol=0, atol=2e-15)

    @pytest.mark.parametrize("angle", [math.pi - 1e-9, math.pi])
    @pytest.mark.parametrize("k", range(8))
    def test_log_near_and_at_pi(self, angle, k):
        g = rng(30 + k)
        u = random_unit(g)
        if k == 0:
            u = np.array([0.0, 0.0, 1.0])
        elif k == 1:
            u = unit([1.0, 1.0, 0.0])
        R = rot_about(u, angle)
        if angle == math.pi:
            R = 2.0 * np.outer(u, u) - np.eye(3)  # exactly symmetric: the rotation by pi
        T = np.eye(4)
        T[:3, :3] = R
        T[:3, 3] = g.uniform(-2, 2, 3) if k % 2 else 0.0
        xi = lie.log(T)
        t = np.linalg.norm(xi[:3])
        assert abs(t - angle) <= 1e-14
        # the axis is +-u (at exactly pi both signs are valid)
        assert min(np.abs(xi[:3] / t - u).max(), np.abs(xi[:3] / t + u).max()) <= 1e-14
        np.testing.assert_allclose(pin_exp(xi), T, rtol=0, atol=1e-14)
        np.testing.assert_allclose(lie.exp(xi), T, rtol=0, atol=1e-14)
        if angle < math.pi:
            # below pi the sign is determined: it is +u
            np.testing.assert_allclose(xi[:3] / t, u, atol=1e-7)

    def test_log_angle_in_zero_pi(self):
        g = rng(40)
        xis = random_twists(g, 200, g.uniform(0, 4 * math.pi, 200))
        t = np.linalg.norm(lie.log(lie.exp(xis))[:, :3], axis=-1)
        assert np.all(t >= 0) and np.all(t <= math.pi + 1e-15)
        np.testing.assert_allclose(lie.exp(lie.log(lie.exp(xis))), lie.exp(xis), atol=1e-12)

    def test_log_of_identity_and_translation(self):
        np.testing.assert_array_equal(lie.log(np.eye(4)), np.zeros(6))
        T = np.eye(4)
        T[:3, 3] = [1.0, -2.0, 3.0]
        np.testing.assert_allclose(lie.log(T), [0, 0, 0, 1, -2, 3], atol=1e-16)

    def test_log_batch_two_leading_axes(self):
        g = rng(41)
        xi = random_twists(g, 12, g.uniform(0, math.pi - 1e-3, 12)).reshape(4, 3, 6)
        xi[0, 1, :3] = unit(xi[0, 1, :3]) * 1e-9
        xi[2, 2, :3] = unit(xi[2, 2, :3]) * (math.pi - 1e-9)
        T = np.stack([np.stack([pin_exp(x) for x in row]) for row in xi])
        out = lie.log(T)
        assert out.shape == (4, 3, 6)
        for i in range(4):
            for j in range(3):
                np.testing.assert_allclose(lie.exp(out[i, j]), T[i, j], atol=1e-14)
                np.testing.assert_allclose(out[i, j, :3], xi[i, j, :3], atol=1e-7)

    def test_log3_matches_pinocchio(self):
        g = rng(42)
        for angle in [a for a in ANGLES if a < math.pi - 1e-6]:
            R = pin.exp3(random_unit(g) * angle)
            np.testing.assert_allclose(lie.log3(R), pin.log3(R), rtol=0, atol=1e-14)


# --------------------------------------------------------------------------- Ad
def pin_Ad_wv(T) -> np.ndarray:
    """Pinocchio's SE3.action acts on (v, w); permute it to act on (w, v)."""
    A = pin.SE3(np.asarray(T, dtype=float).copy()).action
    P = np.zeros((6, 6))
    P[:3, 3:] = np.eye(3)
    P[3:, :3] = np.eye(3)
    return P @ A @ P


class TestAd:
    def test_Ad_matches_pinocchio_action(self):
        g = rng(50)
        for _ in range(50):
            T = random_transform(g)
            np.testing.assert_allclose(lie.Ad(T), pin_Ad_wv(T), rtol=0, atol=1e-14)

    def test_Ad_matrix_equals_adjoint_apply(self):
        g = rng(51)
        T = np.stack([random_transform(g) for _ in range(30)])
        xi = g.standard_normal((30, 6))
        np.testing.assert_allclose(np.einsum("nij,nj->ni", lie.Ad(T), xi), lie.adjoint_apply(T, xi),
                                   rtol=0, atol=1e-14)

    def test_Ad_conjugates_exp(self):
        # exp(Ad(T) xi) = T exp(xi) T^-1
        g = rng(52)
        for _ in range(30):
            T = random_transform(g)
            xi = random_twists(g, 1, g.uniform(0, 3))[0]
            lhs = lie.exp(lie.Ad(T) @ xi)
            rhs = T @ pin_exp(xi) @ np.linalg.inv(T)
            np.testing.assert_allclose(lhs, rhs, rtol=0, atol=1e-13)
            np.testing.assert_allclose(lie.exp(lie.adjoint_apply(T, xi)), rhs, rtol=0, atol=1e-13)

    def test_Ad_conjugates_hat(self):
        # [Ad(T) xi] = T [xi] T^-1 (exact identity on the Lie algebra)
        g = rng(53)
        T = random_transform(g)
        xi = g.standard_normal(6)
        np.testing.assert_allclose(lie.hat(lie.Ad(T) @ xi), T @ lie.hat(xi) @ np.linalg.inv(T), atol=1e-14)

    def test_Ad_is_a_homomorphism(self):
        g = rng(54)
        A, B = random_transform(g), random_transform(g)
        np.testing.assert_allclose(lie.Ad(A @ B), lie.Ad(A) @ lie.Ad(B), atol=1e-13)
        np.testing.assert_allclose(lie.Ad(np.linalg.inv(A)), np.linalg.inv(lie.Ad(A)), atol=1e-13)

    def test_Ad_batch_two_leading_axes(self):
        g = rng(55)
        T = np.stack([np.stack([random_transform(g) for _ in range(3)]) for _ in range(2)])
        xi = g.standard_normal((2, 3, 6))
        A = lie.Ad(T)
        assert A.shape == (2, 3, 6, 6)
        out = lie.adjoint_apply(T, xi)
        assert out.shape == (2, 3, 6)
        for i in range(2):
            for j in range(3):
                np.testing.assert_allclose(A[i, j], pin_Ad_wv(T[i, j]), atol=1e-14)
                np.testing.assert_allclose(out[i, j], pin_Ad_wv(T[i, j]) @ xi[i, j], atol=1e-14)

    def test_adjoint_apply_broadcasts_one_transform_over_many_twists(self):
        g = rng(56)
        T = random_transform(g)
        xi = g.standard_normal((9, 6))
        out = lie.adjoint_apply(T[None], xi)
        np.testing.assert_allclose(out, xi @ pin_Ad_wv(T).T, atol=1e-14)


# --------------------------------------------------------------------------- inv / compose
class TestInv:
    def test_inv_times_T_is_identity(self):
        g = rng(60)
        T = np.stack([random_transform(g, scale=100.0) for _ in range(50)])
        I = np.broadcast_to(np.eye(4), T.shape)
        np.testing.assert_allclose(lie.inv(T) @ T, I, rtol=0, atol=1e-13)
        np.testing.assert_allclose(T @ lie.inv(T), I, rtol=0, atol=1e-13)

    def test_inv_matches_pinocchio(self):
        g = rng(61)
        for _ in range(20):
            T = random_transform(g)
            np.testing.assert_allclose(lie.inv(T), pin.SE3(T.copy()).inverse().homogeneous, atol=1e-15)

    def test_inv_exact_last_row(self):
        T = lie.inv(random_transform(rng(62)))
        np.testing.assert_array_equal(T[3], [0, 0, 0, 1])

    def test_inv_of_exp_is_exp_of_minus(self):
        g = rng(63)
        xi = random_twists(g, 10, g.uniform(0, 3, 10))
        np.testing.assert_allclose(lie.inv(lie.exp(xi)), lie.exp(-xi), atol=1e-14)

    def test_inv_batch_two_leading_axes(self):
        g = rng(64)
        T = np.stack([np.stack([random_transform(g) for _ in range(4)]) for _ in range(3)])
        Ti = lie.inv(T)
        assert Ti.shape == (3, 4, 4, 4)
        np.testing.assert_allclose(Ti @ T, np.broadcast_to(np.eye(4), T.shape), atol=1e-14)


class TestCompose:
    def test_compose_is_the_ordered_product(self):
        g = rng(70)
        A, B, C = (random_transform(g) for _ in range(3))
        np.testing.assert_allclose(lie.compose(A, B, C), A @ B @ C, atol=0)
        np.testing.assert_array_equal(lie.compose(A), A)

    def test_compose_broadcasts(self):
        g = rng(71)
        A = np.stack([random_transform(g) for _ in range(5)])
        B = random_transform(g)
        out = lie.compose(A, B)
        assert out.shape == (5, 4, 4)
        np.testing.assert_allclose(out[3], A[3] @ B, atol=0)
