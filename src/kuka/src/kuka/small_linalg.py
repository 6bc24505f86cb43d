"""Small dense linear algebra for the compiled kernels (kuka.fast_ik, omni.fast_render).

numba's nopython kernels cannot call numpy.linalg on the tiny systems they solve every step
without an allocation and a LAPACK call each time; this is the plain loop, compiled with the
kernels (kuka.accel.jit) and used as it is by their pure-Python fallbacks' tests.
"""

from kuka import accel


@accel.jit
def solve(A, b):
    """x (m,) with A x = b for a square A (m, m): Gaussian elimination with partial pivoting
    (as LAPACK gesv). A and b are left unchanged."""
    m = b.shape[0]
    M = A.copy()
    x = b.copy()
    for k in range(m):
        p = k
        for r in range(k + 1, m):
            if abs(M[r, k]) > abs(M[p, k]):
                p = r
        if p != k:
            for c in range(m):
                M[k, c], M[p, c] = M[p, c], M[k, c]
            x[k], x[p] = x[p], x[k]
        for r in range(k + 1, m):
            f = M[r, k] / M[k, k]
            for c in range(k, m):
                M[r, c] -= f * M[k, c]
            x[r] -= f * x[k]
    for k in range(m - 1, -1, -1):
        acc = x[k]
        for c in range(k + 1, m):
            acc -= M[k, c] * x[c]
        x[k] = acc / M[k, k]
    return x
