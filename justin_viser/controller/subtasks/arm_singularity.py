"""Static singularity avoidance for the arms, eqs. (11)-(13), with the manipulability's exact gradient.

The gradient needs dJ/dq.  For a chain's Jacobian taken at a point fixed in space (here: where
the TCP is now, so it equals the TCP Jacobian of eq. 7 at this instant), column j is the joint's
twist xi_j, and turning an earlier joint k moves it by the Lie bracket: d xi_j / d q_k =
ad(xi_k) xi_j for k < j, zero otherwise.  Moving the reference point changes J by a 6 x 6 matrix
of determinant one, so m = sqrt(det(J J^T)) is the same for either.  With B = (J J^T)^-1 J,
dm/dq_k = m sum_{j>k} B_j . ad(xi_k) xi_j = m xi_k . sum_{j>=k} G_j, where G_j = -ad(xi_j)^T B_j
(the j = k term vanishes): linear in the number of joints, no finite differences.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
from scipy.linalg import lapack

from ..coordinates import LEFT_ARM, N_CONTROLLED, RIGHT_ARM
from .base import CycleContext, Subtask

_ARM_ROWS_COLUMNS = ((slice(0, 6), RIGHT_ARM), (slice(6, 12), LEFT_ARM))


@dataclass
class ArmSingularityParams:
    """Gain k_s and activation bound m_0 of eq. (12)."""

    gain: float = 2.0e5  # k_s, N m per (unit of m_kin)^2
    m0: float = 0.009  # m_kin below which the potential acts (m^6: each arm contributes m^3); home has 0.0128


def _bracket_map() -> np.ndarray:
    """36 x 6: the bilinear map (xi, B) -> G = -ad(xi)^T B = (w x b_v, v x b_v + w x b_b) as one matrix on xi (x) B."""
    out = np.empty((6, 6, 6))
    for a, xi in enumerate(np.eye(6)):
        for b, row in enumerate(np.eye(6)):
            v, w, b_v, b_w = xi[:3], xi[3:], row[:3], row[3:]
            out[a, b] = np.concatenate((np.cross(w, b_v), np.cross(v, b_v) + np.cross(w, b_w)))
    return out.reshape(36, 6)


_BRACKET = _bracket_map()


@cache
def _suffix_sum(n: int) -> np.ndarray:
    """n x n: row k sums rows j >= k."""
    return np.triu(np.ones((n, n)))


def arm_manipulability(jac: np.ndarray) -> tuple[float, np.ndarray | None]:
    """m = sqrt(det(J J^T)) of eq. (11) for one arm (6 x n), with the Cholesky factor of J J^T (None where the arm
    is singular): det(U^T U) = prod(diag U)^2."""
    factor, info = lapack.dpotrf(jac @ jac.T)
    if info != 0:
        return 0.0, None
    return float(factor.diagonal().prod()), factor


def manipulability_gradient(arms: tuple[np.ndarray, ...], m: np.ndarray, factors: tuple[np.ndarray, ...]) -> np.ndarray:
    """dm/dq (k x n) of eq. (11) for k arms (6 x n each), from their twists (the columns of J, see the module
    docstring), given m and the Cholesky factors of arm_manipulability."""
    jac = np.array(arms)  # k x 6 x n (np.array joins equal shapes for less than np.stack costs)
    b = np.array([lapack.dpotrs(f, a)[0] for f, a in zip(factors, arms)])  # rows B_j of (J J^T)^-1 J
    twists, bt = np.swapaxes(jac, -1, -2), np.swapaxes(b, -1, -2)  # k x n x 6: (v_j, w_j) per joint
    k, n, _ = twists.shape
    g = (twists[..., :, None] * bt[..., None, :]).reshape(k, n, 36) @ _BRACKET  # G_j = -ad(xi_j)^T B_j
    later = _suffix_sum(n) @ g  # sum over j >= k
    return m[:, None] * (twists * later).sum(axis=-1)


class ArmSingularityAvoidance(Subtask):
    """tau_q,sa of eq. (13): m_kin = m_right * m_left (J_arms is block-diagonal), kept above m_0."""

    name = "arm_singularity"

    def __init__(self, params: ArmSingularityParams | None = None):
        super().__init__()
        self.params = params or ArmSingularityParams()
        self.last_m = 0.0

    def manipulability(self, ctx: CycleContext, gradient: bool = True) -> tuple[float, np.ndarray]:
        """m_kin of eq. (11) and (if asked) its gradient over the 20 controlled coordinates."""
        m, grad = self._evaluate(ctx, gradient_below=np.inf if gradient else -np.inf)
        return m, np.zeros(N_CONTROLLED) if grad is None else grad

    def _evaluate(self, ctx: CycleContext, gradient_below: float) -> tuple[float, np.ndarray | None]:
        """m_kin, and its gradient only where m_kin <= gradient_below (None otherwise): one factorization serves
        both."""
        arms = tuple(ctx.terms.jacobian[rows, cols] for rows, cols in _ARM_ROWS_COLUMNS)
        (m_r, f_r), (m_l, f_l) = (arm_manipulability(a) for a in arms)
        m = m_r * m_l
        if m > gradient_below:
            return m, None
        grad = np.zeros(N_CONTROLLED)
        if f_r is not None and f_l is not None:  # an arm exactly singular: sqrt(det) has no gradient there
            g_r, g_l = manipulability_gradient(arms, np.array([m_r, m_l]), (f_r, f_l))
            grad[RIGHT_ARM] = g_r * m_l
            grad[LEFT_ARM] = g_l * m_r
        return m, grad

    def potential(self, ctx: CycleContext) -> float:
        """V_q,sa of eq. (12)."""
        m, _ = self.manipulability(ctx, gradient=False)
        return self.params.gain * (m - self.params.m0) ** 2 if m <= self.params.m0 else 0.0

    def torque(self, ctx: CycleContext) -> np.ndarray:
        m, grad = self._evaluate(ctx, gradient_below=self.params.m0)
        self.last_m = m
        if grad is None:
            return np.zeros(N_CONTROLLED)
        return -2.0 * self.params.gain * (m - self.params.m0) * grad
