"""Static singularity avoidance for the arms, eqs. (11)-(13), with the manipulability's exact gradient."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...robot import SIDES
from ..coordinates import LEFT_ARM, N_CONTROLLED, RIGHT_ARM
from .base import CycleContext, Subtask

_ARM_SLICES = {"right": RIGHT_ARM, "left": LEFT_ARM}


@dataclass
class ArmSingularityParams:
    """Gain k_s and activation bound m_0 of eq. (12)."""

    gain: float = 2.0e5  # k_s, N m per (unit of m_kin)^2
    m0: float = 0.009  # m_kin below which the potential acts (m^6: each arm contributes m^3); home has 0.0128


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product over the last axis (np.cross is slow on small arrays)."""
    return a[..., [1, 2, 0]] * b[..., [2, 0, 1]] - a[..., [2, 0, 1]] * b[..., [1, 2, 0]]


def arm_jacobian_derivative(origins: np.ndarray, axes: np.ndarray, tcp: np.ndarray) -> np.ndarray:
    """dJ/dq_k (n x 6 x n) of a revolute chain's geometric Jacobian at ``tcp``.

    Column j is (z_j x (p - o_j), z_j); turning joint k rotates every later axis and origin and
    the TCP about z_k, which gives the derivative in closed form (no finite differences).
    """
    lever = tcp - origins
    zk, zj = axes[:, None, :], axes[None, :, :]
    dz = _cross(zk, zj)  # d z_j / d q_k for k <= j
    later = _cross(dz, lever[None, :, :]) + _cross(zj, _cross(zk, lever[None, :, :]))
    earlier = _cross(zj, _cross(zk, lever[:, None, :]))  # k > j: only the TCP moves
    upper = np.triu(np.ones((len(axes), len(axes)), dtype=bool))[:, :, None]
    d = np.concatenate([np.where(upper, later, earlier), np.where(upper, dz, 0.0)], axis=-1)
    return d.transpose(0, 2, 1)


def manipulability_and_gradient(jac: np.ndarray, d_jac: np.ndarray) -> tuple[float, np.ndarray]:
    """m = sqrt(det(J J^T)) of eq. (11) for one arm and dm/dq = m tr((J J^T)^-1 J dJ_k^T)."""
    a = jac @ jac.T
    m = float(np.sqrt(max(np.linalg.det(a), 0.0)))
    b = np.linalg.solve(a, jac)  # (J J^T)^-1 J
    grad = m * np.einsum("ij,kij->k", b, d_jac)
    return m, grad


class ArmSingularityAvoidance(Subtask):
    """tau_q,sa of eq. (13): m_kin = m_right * m_left (J_arms is block-diagonal), kept above m_0."""

    name = "arm_singularity"

    def __init__(self, robot, params: ArmSingularityParams | None = None):
        super().__init__()
        self.params = params or ArmSingularityParams()
        model = robot.pin_model
        self.joints = {s: [model.getJointId(n) for n in robot.groups[f"{s}_arm"].names] for s in SIDES}
        self.last_m = 0.0

    def manipulability(self, ctx: CycleContext, gradient: bool = True) -> tuple[float, np.ndarray]:
        """m_kin of eq. (11) and (if asked) its gradient over the 20 controlled coordinates."""
        data = ctx.evaluator.data
        ms, grads = {}, {}
        for k, side in enumerate(SIDES):
            jac = ctx.terms.jacobian[6 * k:6 * k + 6, _ARM_SLICES[side]]
            if not gradient:
                ms[side] = float(np.sqrt(max(np.linalg.det(jac @ jac.T), 0.0)))
                continue
            origins = np.array([data.oMi[j].translation for j in self.joints[side]])
            axes = np.array([data.oMi[j].rotation[:, 2] for j in self.joints[side]])
            d_jac = arm_jacobian_derivative(origins, axes, ctx.terms.tcp_position[side])
            ms[side], grads[side] = manipulability_and_gradient(jac, d_jac)
        m = ms["right"] * ms["left"]
        if not gradient:
            return m, np.zeros(N_CONTROLLED)
        grad = np.zeros(N_CONTROLLED)
        grad[RIGHT_ARM] = grads["right"] * ms["left"]
        grad[LEFT_ARM] = grads["left"] * ms["right"]
        return m, grad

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
