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

import numpy as np

from ..coordinates import LEFT_ARM, N_CONTROLLED, RIGHT_ARM
from .base import CycleContext, Subtask

_ARM_ROWS_COLUMNS = ((slice(0, 6), RIGHT_ARM), (slice(6, 12), LEFT_ARM))


@dataclass
class ArmSingularityParams:
    """Gain k_s and activation bound m_0 of eq. (12)."""

    gain: float = 2.0e5  # k_s, N m per (unit of m_kin)^2
    m0: float = 0.009  # m_kin below which the potential acts (m^6: each arm contributes m^3); home has 0.0128


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product over the last axis (np.cross is slow on small arrays)."""
    return (a * b[..., _NEXT] - a[..., _NEXT] * b)[..., _NEXT]


_NEXT = np.array([1, 2, 0])


def _gram_and_manipulability(arms: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    a = arms @ np.swapaxes(arms, -1, -2)
    return a, np.sqrt(np.maximum(np.linalg.det(a), 0.0))


def manipulability(arms: np.ndarray) -> np.ndarray:
    """m = sqrt(det(J J^T)) of eq. (11) for each arm of a stack (k x 6 x n)."""
    return _gram_and_manipulability(arms)[1]


def manipulability_and_gradient(arms: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """m of eq. (11) for each arm of a stack (k x 6 x n) and dm/dq (k x n), from the arms' twists (the columns of J,
    see the module docstring)."""
    a, m = _gram_and_manipulability(arms)
    if (m < 1e-12).any():  # an arm exactly singular: sqrt(det) has no gradient there
        return m, np.zeros(arms.shape[::2])
    twists = np.swapaxes(arms, -1, -2)  # k x n x 6: (v_j, w_j) per joint
    b = np.swapaxes(np.linalg.solve(a, arms), -1, -2)  # rows B_j of (J J^T)^-1 J
    v, w, bv, bw = twists[..., :3], twists[..., 3:], b[..., :3], b[..., 3:]
    both = _cross(np.concatenate((w, v, w), axis=-2), np.concatenate((bv, bv, bw), axis=-2))
    n = arms.shape[-1]
    g = np.concatenate((both[:, :n], both[:, n:2 * n] + both[:, 2 * n:]), axis=-1)  # G_j = -ad(xi_j)^T B_j
    later = np.cumsum(g[:, ::-1], axis=1)[:, ::-1]  # sum over j >= k
    return m, m[:, None] * np.einsum("akc,akc->ak", twists, later)


class ArmSingularityAvoidance(Subtask):
    """tau_q,sa of eq. (13): m_kin = m_right * m_left (J_arms is block-diagonal), kept above m_0."""

    name = "arm_singularity"

    def __init__(self, params: ArmSingularityParams | None = None):
        super().__init__()
        self.params = params or ArmSingularityParams()
        self.last_m = 0.0

    def manipulability(self, ctx: CycleContext, gradient: bool = True) -> tuple[float, np.ndarray]:
        """m_kin of eq. (11) and (if asked) its gradient over the 20 controlled coordinates."""
        arms = np.stack([ctx.terms.jacobian[rows, cols] for rows, cols in _ARM_ROWS_COLUMNS])
        if not gradient:
            return float(np.prod(manipulability(arms))), np.zeros(N_CONTROLLED)
        (m_r, m_l), (g_r, g_l) = manipulability_and_gradient(arms)
        grad = np.zeros(N_CONTROLLED)
        grad[RIGHT_ARM] = g_r * m_l
        grad[LEFT_ARM] = g_l * m_r
        return float(m_r * m_l), grad

    def potential(self, ctx: CycleContext) -> float:
        """V_q,sa of eq. (12)."""
        m, _ = self.manipulability(ctx, gradient=False)
        return self.params.gain * (m - self.params.m0) ** 2 if m <= self.params.m0 else 0.0

    def torque(self, ctx: CycleContext) -> np.ndarray:
        m, _ = self.manipulability(ctx, gradient=False)
        self.last_m = m
        if m > self.params.m0:
            return np.zeros(N_CONTROLLED)
        m, grad = self.manipulability(ctx)
        return -2.0 * self.params.gain * (m - self.params.m0) * grad
