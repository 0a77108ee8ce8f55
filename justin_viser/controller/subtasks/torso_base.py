"""Desired impedances for the torso and the mobile base, eqs. (18)-(19)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ...robot import Robot

from ..cartesian import orientation_error, spring_potential, spring_wrench
from ..coordinates import N_CONTROLLED, TORSO
from .base import CycleContext, Subtask


def planar_frame(x: float, y: float, theta: float) -> tuple[np.ndarray, np.ndarray]:
    """The base frame on the floor plane: rotation (3 x 3) and position."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]), np.array([x, y, 0.0])


@dataclass
class TorsoImpedanceParams:
    """Spatial spring on the chest frame (torso4) relative to the base, eq. (18) first term."""

    translational_stiffness_n_per_m: float = 400.0
    rotational_stiffness_nm_per_rad: float = 80.0
    frame: str = "torso4"  # the chest link (its frame is its joint's)


class TorsoImpedance(Subtask):
    """tau_q,torso of eq. (19): the chest held at a desired frame relative to the base (default: home)."""

    name = "torso"

    def __init__(self, robot: Robot, params: TorsoImpedanceParams | None = None):
        super().__init__()
        self.params = params or TorsoImpedanceParams()
        self.joint = robot.pin_model.getJointId(f"{self.params.frame}_joint")
        self.torso_dofs = robot.groups["torso_all"].dof
        self.coupling = robot.torso_coupling
        self.desired_in_base: tuple[np.ndarray, np.ndarray] | None = None  # (R, p) of the chest in the base frame

    def set_target(self, position_in_base: np.ndarray, rotation_in_base: np.ndarray) -> None:
        """Desired chest frame relative to the base (base_link frame on the floor plane)."""
        self.desired_in_base = (rotation_in_base.copy(), position_in_base.copy())

    def potential(self, ctx: CycleContext) -> float:
        """V_s of the chest spring, 1/2 k_t |dp|^2 + k_r (1 - cos phi)."""
        p = self.params
        chest, desired_p, desired_r = self._frames(ctx)
        return spring_potential(chest.translation - desired_p, chest.rotation, desired_r, p.translational_stiffness_n_per_m,
                                p.rotational_stiffness_nm_per_rad, np.inf)

    def _frames(self, ctx: CycleContext):
        """The chest's frame, and the desired chest position and rotation in the world."""
        chest = ctx.evaluator.data.oMi[self.joint]
        base_r, base_p = planar_frame(*ctx.base_pose)
        if self.desired_in_base is None:
            self.desired_in_base = (base_r.T @ chest.rotation, base_r.T @ (chest.translation - base_p))
        rel_r, rel_p = self.desired_in_base
        return chest, base_r @ rel_p + base_p, base_r @ rel_r

    def torque(self, ctx: CycleContext) -> np.ndarray:
        p = self.params
        chest, desired_p, desired_r = self._frames(ctx)
        wrench = spring_wrench(chest.translation - desired_p, orientation_error(chest.rotation, desired_r),
                               p.translational_stiffness_n_per_m, p.rotational_stiffness_nm_per_rad, np.inf)
        jac = pin.getJointJacobian(ctx.robot.pin_model, ctx.evaluator.data, self.joint, pin.LOCAL_WORLD_ALIGNED)
        tau = np.zeros(N_CONTROLLED)
        # V_t depends on the torso joints only (the frame is taken relative to the base).
        tau[TORSO] = (jac[:, self.torso_dofs] @ self.coupling).T @ wrench
        return tau

    def reset(self) -> None:
        self.desired_in_base = None


@dataclass
class BaseImpedanceParams:
    """Planar spring of the base toward a desired pose, eq. (18) second term."""

    translational_stiffness_n_per_m: float = 150.0
    rotational_stiffness_nm_per_rad: float = 60.0


class BaseImpedance(Subtask):
    """tau_b,base of eq. (19): off until a desired base pose (x, y, theta) is set."""

    name = "base"

    def __init__(self, params: BaseImpedanceParams | None = None):
        super().__init__()
        self.params = params or BaseImpedanceParams()
        self.target: np.ndarray | None = None

    def potential(self, ctx: CycleContext) -> float:
        """V_s of the base spring: 1/2 k_t |dp|^2 + k_r (1 - cos(theta - theta_d))."""
        if self.target is None:
            return 0.0
        p = self.params
        dp = ctx.base_pose[:2] - self.target[:2]
        return 0.5 * p.translational_stiffness_n_per_m * float(dp @ dp) + \
            p.rotational_stiffness_nm_per_rad * (1.0 - math.cos(ctx.base_pose[2] - self.target[2]))

    def torque(self, ctx: CycleContext) -> np.ndarray:
        tau = np.zeros(N_CONTROLLED)
        if self.target is None:
            return tau
        p = self.params
        x, y, theta = ctx.base_pose
        c, s = np.cos(theta), np.sin(theta)
        force_world = -p.translational_stiffness_n_per_m * (np.array([x, y]) - self.target[:2])
        tau[0] = c * force_world[0] + s * force_world[1]
        tau[1] = -s * force_world[0] + c * force_world[1]
        tau[2] = -p.rotational_stiffness_nm_per_rad * np.sin(theta - self.target[2])
        return tau
