"""The batch engine's Runge-Kutta methods as data: order conditions and observed order.

Independent truth: the Runge-Kutta order conditions (Butcher trees up to
order 5; Hairer, Norsett, Wanner, Solving ODEs I, Table II.2.2) in exact
rational arithmetic for Dormand-Prince 5(4) and its continuous extension,
and for Radau IIA the collocation conditions its constants must satisfy, its
convergence order observed on a non-autonomous problem with a known
solution, and its stiff accuracy on the Prothero-Robinson problem.
"""

from fractions import Fraction

import numpy as np
import pytest

from airsusp.engine import tableau as T

A = [[x for x in row] + [Fraction(0)] * (7 - len(row)) for row in T._A]
C = T._C


def _sum(f):
    return sum(f(i) for i in range(7))


def _dot_a(vector):
    return [sum(A[i][j] * vector[j] for j in range(7)) for i in range(7)]


def _conditions(b, theta=Fraction(1)):
    """Residuals of the order conditions up to order 4 (and c^4 of order 5)."""
    ac = _dot_a(C)
    ac2 = _dot_a([c * c for c in C])
    aac = _dot_a(ac)
    return {
        "1": _sum(lambda i: b[i]) - theta,
        "c": _sum(lambda i: b[i] * C[i]) - theta ** 2 / 2,
        "c2": _sum(lambda i: b[i] * C[i] ** 2) - theta ** 3 / 3,
        "ac": _sum(lambda i: b[i] * ac[i]) - theta ** 3 / 6,
        "c3": _sum(lambda i: b[i] * C[i] ** 3) - theta ** 4 / 4,
        "cac": _sum(lambda i: b[i] * C[i] * ac[i]) - theta ** 4 / 8,
        "ac2": _sum(lambda i: b[i] * ac2[i]) - theta ** 4 / 12,
        "aac": _sum(lambda i: b[i] * aac[i]) - theta ** 4 / 24,
        "c4": _sum(lambda i: b[i] * C[i] ** 4) - theta ** 5 / 5,
    }


def test_dormand_prince_rows_are_consistent():
    assert all(sum(A[i]) == C[i] for i in range(7))
    # first-same-as-last: the last stage is the fifth-order solution
    assert A[6][:6] == T._B[:6]


def test_fifth_order_weights_satisfy_the_order_conditions():
    residuals = _conditions(T._B)
    assert all(value == 0 for value in residuals.values())
    # a few of the order-5 trees as well
    ac = _dot_a(C)
    assert _sum(lambda i: T._B[i] * C[i] ** 2 * ac[i]) == Fraction(1, 10)
    assert _sum(lambda i: T._B[i] * ac[i] ** 2) == Fraction(1, 20)


def test_embedded_weights_are_fourth_order_not_fifth():
    residuals = _conditions(T._B_HAT)
    assert all(value == 0 for name, value in residuals.items() if name != "c4")
    assert residuals["c4"] != 0
    np.testing.assert_allclose(T.E, np.array([float(b - bh) for b, bh in
                                              zip(T._B, T._B_HAT, strict=True)]))


@pytest.mark.parametrize("theta", [Fraction(1, 3), Fraction(1, 2), Fraction(4, 5), Fraction(1)])
def test_dense_output_is_fourth_order_and_continuous(theta):
    weights = [sum(T._P[i][m] * theta ** (m + 1) for m in range(4)) for i in range(7)]
    residuals = _conditions(weights, theta)
    assert all(value == 0 for name, value in residuals.items() if name != "c4")
    if theta == 1:
        assert weights == T._B


def _radau_matrix():
    """Radau IIA coefficients from the collocation conditions sum_j a_ij c_j^(k-1) = c_i^k / k."""
    c = T.RADAU_C
    vandermonde = np.array([[cj ** (k - 1) for cj in c] for k in (1, 2, 3)])
    powers = np.array([[ci ** k / k for k in (1, 2, 3)] for ci in c])
    return np.linalg.solve(vandermonde, powers.T).T


def test_radau_constants_are_those_of_the_collocation_method():
    A = _radau_matrix()
    # the last row is the quadrature weights (stiffly accurate), which integrate t^4 exactly
    assert np.isclose(A[2] @ T.RADAU_C ** 4, 1.0 / 5.0, rtol=1e-13)
    # T and TI decouple A^-1 into the real eigenvalue and the complex pair
    assert np.allclose(T.RADAU_TI @ T.RADAU_T, np.eye(3), atol=1e-14)
    alpha, beta = T.RADAU_MU_COMPLEX.real, -T.RADAU_MU_COMPLEX.imag
    blocks = np.array([[T.RADAU_MU_REAL, 0, 0], [0, alpha, beta], [0, -beta, alpha]])
    assert np.allclose(T.RADAU_TI @ np.linalg.inv(A) @ T.RADAU_T, blocks, atol=1e-12)
    # the dense output is the polynomial through 0 at theta = 0 and Z_i at c_i
    Z = np.random.default_rng(1).normal(size=(3, 2))
    Q = Z.T @ T.RADAU_P
    for i, ci in enumerate(T.RADAU_C):
        assert np.allclose(Q @ np.array([ci, ci ** 2, ci ** 3]), Z[i], atol=1e-12)


def _radau_step(f, jacobian, t, y, h):
    """One Radau IIA step solved to convergence (full Newton on the stages)."""
    A = _radau_matrix()
    n = y.size
    Z = np.zeros((3, n))
    for _ in range(50):
        stages = [f(t + T.RADAU_C[i] * h, y + Z[i]) for i in range(3)]
        residual = (Z - h * A @ np.array(stages)).ravel()
        J = np.block([[np.eye(n) * (i == j) - h * A[i, j] * jacobian(t + T.RADAU_C[j] * h,
                                                                       y + Z[j])[0]
                       for j in range(3)] for i in range(3)])
        delta = np.linalg.solve(J, -residual).reshape(3, n)
        Z += delta
        if np.abs(delta).max() < 1e-15:
            break
    J0, _ = jacobian(t, y)
    error = np.linalg.solve(T.RADAU_MU_REAL / h * np.eye(n) - J0,
                            f(t, y) + T.RADAU_E @ Z / h)
    return y + Z[2], error


def test_radau_is_fifth_order_with_a_third_order_error_estimate():
    # y0' = -(y0 - sin t) + cos t + 0.1 (y1^2 - cos^2 t), y1' = -2 (y1 - cos t) - sin t:
    # exact solution (sin t, cos t).
    def f(t, y):
        return np.array([-(y[0] - np.sin(t)) + np.cos(t) + 0.1 * (y[1] ** 2 - np.cos(t) ** 2),
                         -2.0 * (y[1] - np.cos(t)) - np.sin(t)])

    def jacobian(t, y):
        return np.array([[-1.0, 0.2 * y[1]], [0.0, -2.0]]), None

    errors, estimates = [], []
    for steps in (8, 16, 32):
        h = 2.0 / steps
        y = np.array([0.0, 1.0])
        for i in range(steps):
            y, estimate = _radau_step(f, jacobian, i * h, y, h)
        errors.append(np.abs(y - np.array([np.sin(2.0), np.cos(2.0)])).max())
        _, estimate = _radau_step(f, jacobian, 0.0, np.array([0.0, 1.0]), h)
        estimates.append(np.abs(estimate).max())
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    estimate_orders = np.log2(np.array(estimates[:-1]) / np.array(estimates[1:]))
    assert np.all(orders > 4.6)  # measured 4.99
    # the local estimate is of an order-3 embedded solution: O(h^4)
    assert np.all((estimate_orders > 3.5) & (estimate_orders < 4.6))


def test_radau_is_stiffly_accurate_where_the_explicit_pair_is_unstable():
    # Prothero-Robinson y' = lambda (y - sin t) + cos t, lambda = -1e6: one step of
    # h = 0.1 (lambda h = -1e5) lands on the slow solution sin t.
    lam = -1e6

    def f(t, y):
        return lam * (y - np.sin(t)) + np.cos(t)

    def jacobian(t, y):
        return np.array([[lam]]), None

    y, estimate = _radau_step(f, jacobian, 0.0, np.array([0.0]), 0.1)
    assert abs(y[0] - np.sin(0.1)) < 1e-10  # measured 7e-13
    assert abs(estimate[0]) < 1e-10
