"""Small dense linear algebra for the 1 kHz cycle: Cholesky factors, SPD inverses and solves.

The cycle's matrices are 6 x 6 to 20 x 20.  At those sizes the per-call overhead of LAPACK through
numba (copies, checks, OpenBLAS's dispatch) costs several times the arithmetic, as numba's Cholesky and
inverse of the 17 x 17 M_qq did against these loops (docs/performance.md).
``tests/test_kernels.py`` checks them against their pure-Python forms, and the controller's tests
against numpy.
"""

from __future__ import annotations

import math

import numpy as np

from ..compiled import kernel


@kernel
def cholesky(matrix: np.ndarray) -> tuple[np.ndarray, bool]:
    """Lower Cholesky factor L of a symmetric matrix (L L^T = A, read from its lower triangle), and whether A is
    positive definite (L is not to be used when it is not)."""
    n = matrix.shape[0]
    factor = np.zeros((n, n))
    for j in range(n):
        pivot = matrix[j, j]
        for k in range(j):
            pivot -= factor[j, k] * factor[j, k]
        if not pivot > 0.0:  # also false for a NaN
            return factor, False
        factor[j, j] = math.sqrt(pivot)
        for i in range(j + 1, n):
            value = matrix[i, j]
            for k in range(j):
                value -= factor[i, k] * factor[j, k]
            factor[i, j] = value / factor[j, j]
    return factor, True


@kernel
def triangular_inverse(factor: np.ndarray) -> np.ndarray:
    """L^-1 of a lower triangular matrix with a non-zero diagonal (forward substitution on the identity)."""
    n = factor.shape[0]
    out = np.zeros((n, n))
    for j in range(n):
        out[j, j] = 1.0 / factor[j, j]
        for i in range(j + 1, n):
            value = 0.0
            for k in range(j, i):
                value -= factor[i, k] * out[k, j]
            out[i, j] = value / factor[i, i]
    return out


@kernel
def spd_inverse(matrix: np.ndarray) -> np.ndarray:
    """Inverse of a symmetric positive definite matrix, (L L^T)^-1 = L^-T L^-1 (NaN where it is not SPD: the
    controller's finiteness check then takes over)."""
    factor, definite = cholesky(matrix)
    if not definite:
        return np.full(matrix.shape, np.nan)
    inverse = triangular_inverse(factor)
    return inverse.T @ inverse


@kernel
def cholesky_solve(factor: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """X with L L^T X = B, from the Cholesky factor L (n x n) and B (n x m)."""
    n, m = rhs.shape
    y = np.empty((n, m))
    for c in range(m):
        for i in range(n):  # L y = b
            value = rhs[i, c]
            for k in range(i):
                value -= factor[i, k] * y[k, c]
            y[i, c] = value / factor[i, i]
        for i in range(n - 1, -1, -1):  # L^T x = y
            value = y[i, c]
            for k in range(i + 1, n):
                value -= factor[k, i] * y[k, c]
            y[i, c] = value / factor[i, i]
    return y


@kernel
def symmetric_eigen(matrix: np.ndarray, guess: np.ndarray, sweeps: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (ascending) and orthonormal eigenvectors (columns) of a symmetric matrix by cyclic Jacobi
    rotations, started from ``guess`` (orthonormal columns, e.g. the last cycle's eigenvectors): G^T A G is then
    nearly diagonal, and one or two sweeps bring its off-diagonal part to rounding level."""
    n = matrix.shape[0]
    a = guess.T @ matrix @ guess
    v = guess.copy()
    scale = 0.0
    for i in range(n):
        for j in range(n):
            scale += a[i, j] * a[i, j]
    for _ in range(sweeps):
        off = 0.0
        for i in range(n):
            for j in range(i + 1, n):
                off += a[i, j] * a[i, j]
        if off <= 1e-30 * scale:  # |off-diagonal| within 1e-15 of |A| (Frobenius): rounding level
            break
        for p in range(n - 1):
            for q in range(p + 1, n):
                apq = a[p, q]
                if apq == 0.0:
                    continue
                theta = (a[q, q] - a[p, p]) / (2.0 * apq)
                t = (1.0 if theta >= 0.0 else -1.0) / (abs(theta) + math.sqrt(theta * theta + 1.0))
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                for k in range(n):  # A <- A G (columns p, q), V <- V G
                    akp, akq = a[k, p], a[k, q]
                    a[k, p], a[k, q] = c * akp - s * akq, s * akp + c * akq
                    vkp, vkq = v[k, p], v[k, q]
                    v[k, p], v[k, q] = c * vkp - s * vkq, s * vkp + c * vkq
                for k in range(n):  # A <- G^T A (rows p, q)
                    apk, aqk = a[p, k], a[q, k]
                    a[p, k], a[q, k] = c * apk - s * aqk, s * apk + c * aqk
    values = np.empty(n)
    for i in range(n):
        values[i] = a[i, i]
    order = np.argsort(values)
    return values[order], np.ascontiguousarray(v[:, order])
