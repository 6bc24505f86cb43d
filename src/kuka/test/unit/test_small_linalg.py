"""The kernels' small solver agrees with LAPACK, pivoting included."""

import numpy as np

from kuka.small_linalg import solve


def test_solve_matches_numpy_on_random_and_pivoting_systems():
    rng = np.random.default_rng(3)
    for m in (1, 2, 3, 6):
        A = rng.normal(size=(m, m)) + m * np.eye(m)
        b = rng.normal(size=m)
        np.testing.assert_allclose(solve(A, b), np.linalg.solve(A, b), rtol=1e-10, atol=1e-12)
    A = np.array([[0.0, 1.0], [2.0, 0.0]])  # a zero pivot without row exchange
    np.testing.assert_allclose(solve(A, np.array([3.0, 4.0])), [2.0, 3.0])


def test_solve_leaves_its_inputs_unchanged():
    A, b = np.array([[4.0, 1.0], [1.0, 3.0]]), np.array([1.0, 2.0])
    A0, b0 = A.copy(), b.copy()
    solve(A, b)
    np.testing.assert_array_equal(A, A0)
    np.testing.assert_array_equal(b, b0)
