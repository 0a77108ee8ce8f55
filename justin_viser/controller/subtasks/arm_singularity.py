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

from ...compiled import kernel
from ..coordinates import N_ARM, N_BASE, N_CONTROLLED, N_TORSO
from ..linalg import cholesky, cholesky_solve
from .base import CycleContext, InPlaceSubtask


@dataclass
class ArmSingularityParams:
    """Gain k_s and activation bound m_0 of eq. (12)."""

    gain: float = 2.0e5  # k_s, N m per (unit of m_kin)^2
    m0: float = 0.009  # m_kin below which the potential acts (m^6: each arm contributes m^3); home has 0.0128


ARM_COLUMNS = N_BASE + N_TORSO  # the right arm's first column in eq. (7)'s Jacobian; the left arm's follow it


@kernel
def arm_blocks(jacobian: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each arm's own block of eq. (7)'s Jacobian (12 x 20): its TCP's rows and its joints' columns (6 x 7), right
    then left."""
    right = np.ascontiguousarray(jacobian[0:6, ARM_COLUMNS : ARM_COLUMNS + N_ARM])
    left = np.ascontiguousarray(jacobian[6:12, ARM_COLUMNS + N_ARM : ARM_COLUMNS + 2 * N_ARM])
    return right, left


@kernel
def arm_manipulability(jac: np.ndarray) -> tuple[float, np.ndarray]:
    """m = sqrt(det(J J^T)) of eq. (11) for one arm (6 x n), with the Cholesky factor L of J J^T: det(L L^T) =
    prod(diag L)^2.  m is 0 where the arm is singular (J J^T not positive definite)."""
    factor, definite = cholesky(jac @ jac.T)
    if not definite:
        return 0.0, factor
    return np.prod(np.diag(factor)), factor


@kernel
def manipulability_gradient(jac: np.ndarray, m: float, factor: np.ndarray) -> np.ndarray:
    """dm/dq (n) of eq. (11) for one arm (6 x n, m > 0) from its twists, the columns of J (module docstring), and
    the Cholesky factor of J J^T: dm/dq_k = m xi_k . sum_{j>=k} G_j, G_j = -ad(xi_j)^T B_j = (w_j x b_v,
    v_j x b_v + w_j x b_w), B = (J J^T)^-1 J."""
    b = cholesky_solve(factor, jac)
    n = jac.shape[1]
    out = np.empty(n)
    later = np.zeros(6)
    for k in range(n - 1, -1, -1):
        v, w, b_v, b_w = jac[:3, k], jac[3:, k], b[:3, k], b[3:, k]
        later[:3] += np.cross(w, b_v)
        later[3:] += np.cross(v, b_v) + np.cross(w, b_w)
        rate = 0.0
        for i in range(6):
            rate += jac[i, k] * later[i]
        out[k] = m * rate
    return out


@kernel
def arm_singularity_field(jacobian: np.ndarray, gradient_below: float) -> tuple[float, np.ndarray]:
    """m_kin = m_right * m_left (J_arms is block-diagonal) from eq. (7)'s Jacobian (12 x 20), and its gradient over the
    20 coordinates where m_kin <= gradient_below (zeros elsewhere, and where an arm is exactly singular)."""
    right, left = arm_blocks(jacobian)
    (m_r, f_r), (m_l, f_l) = arm_manipulability(right), arm_manipulability(left)
    m = m_r * m_l
    grad = np.zeros(N_CONTROLLED)
    if m > gradient_below or m_r == 0.0 or m_l == 0.0:
        return m, grad
    grad[ARM_COLUMNS : ARM_COLUMNS + N_ARM] = manipulability_gradient(right, m_r, f_r) * m_l
    grad[ARM_COLUMNS + N_ARM : ARM_COLUMNS + 2 * N_ARM] = manipulability_gradient(left, m_l, f_l) * m_r
    return m, grad


@kernel
def arm_singularity_torque(jacobian: np.ndarray, gain: float, m0: float, tau: np.ndarray) -> float:
    """tau_q,sa of eq. (13), written into ``tau``: -dV/dq of V = k_s (m_kin - m_0)^2 below m_0 (eq. 12); returns
    m_kin."""
    m, grad = arm_singularity_field(jacobian, m0)
    tau[:] = grad if m > m0 else -2.0 * gain * (m - m0) * grad
    return m


class ArmSingularityAvoidance(InPlaceSubtask):
    """tau_q,sa of eq. (13): m_kin = m_right * m_left (J_arms is block-diagonal), kept above m_0."""

    name = "arm_singularity"
    stores_energy = True

    def __init__(self, params: ArmSingularityParams | None = None):
        super().__init__()
        self.params = params or ArmSingularityParams()
        self.last_m = 0.0

    def manipulability(self, ctx: CycleContext, gradient: bool = True) -> tuple[float, np.ndarray]:
        """m_kin of eq. (11) and (if asked) its gradient over the 20 controlled coordinates."""
        return arm_singularity_field(ctx.terms.jacobian, np.inf if gradient else -np.inf)

    def potential(self, ctx: CycleContext) -> float:
        """V_q,sa of eq. (12)."""
        m, _ = self.manipulability(ctx, gradient=False)
        return self.params.gain * (m - self.params.m0) ** 2 if m <= self.params.m0 else 0.0

    def write_torque(self, ctx: CycleContext, out: np.ndarray) -> None:
        self.last_m = arm_singularity_torque(ctx.terms.jacobian, self.params.gain, self.params.m0, out)
