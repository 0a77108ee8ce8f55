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
    """tau_q,torso of eq. (19): the chest held at a desired frame relative to the base (default: its frame at the
    first cycle after a reset, i.e. home)."""

    name = "torso"

    def __init__(self, robot: Robot, params: TorsoImpedanceParams | None = None):
        super().__init__()
        self.params = params or TorsoImpedanceParams()
        model = robot.pin_model
        self.joint = model.getJointId(f"{self.params.frame}_joint")
        self.base_joint = model.getJointId(robot.groups["base"].names[2])  # the yaw joint: the base frame, raised
        # V_t depends on the torso joints only (the frame is taken relative to the base): model dofs -> torso 1-3.
        self._torso_map = np.zeros((model.nv, len(robot.torso_coupling.T)))
        self._torso_map[robot.groups["torso_all"].dof] = robot.torso_coupling
        # The yaw joint's frame is the floor-plane base frame lifted by a constant: targets are kept in the former.
        data = model.createData()
        pin.forwardKinematics(model, data, robot.home)
        floor_r, floor_p = planar_frame(*robot.home[robot.groups["base"].qpos])
        self._joint_from_floor = data.oMi[self.base_joint].actInv(pin.SE3(floor_r, floor_p))
        self._desired: pin.SE3 | None = None  # the chest in the yaw joint's frame

    def set_target(self, position_in_base: np.ndarray, rotation_in_base: np.ndarray) -> None:
        """Desired chest frame relative to the base (base_link frame on the floor plane)."""
        self._desired = self._joint_from_floor * pin.SE3(np.array(rotation_in_base, dtype=float),
                                                         np.array(position_in_base, dtype=float))

    def potential(self, ctx: CycleContext) -> float:
        """V_s of the chest spring, 1/2 k_t |dp|^2 + k_r (1 - cos phi)."""
        p = self.params
        chest, desired = self._frames(ctx)
        return spring_potential(chest.translation - desired.translation, chest.rotation, desired.rotation,
                                p.translational_stiffness_n_per_m, p.rotational_stiffness_nm_per_rad, np.inf)

    def _frames(self, ctx: CycleContext) -> tuple[pin.SE3, pin.SE3]:
        """The chest's frame and its desired frame, in the world."""
        data = ctx.evaluator.data
        chest, base = data.oMi[self.joint], data.oMi[self.base_joint]
        if self._desired is None:
            self._desired = base.actInv(chest)
        return chest, base * self._desired

    def torque(self, ctx: CycleContext) -> np.ndarray:
        p = self.params
        chest, desired = self._frames(ctx)
        wrench = spring_wrench(chest.translation - desired.translation, orientation_error(chest.rotation, desired.rotation),
                               p.translational_stiffness_n_per_m, p.rotational_stiffness_nm_per_rad, np.inf)
        jac = pin.getJointJacobian(ctx.robot.pin_model, ctx.evaluator.data, self.joint, pin.LOCAL_WORLD_ALIGNED)
        tau = np.zeros(N_CONTROLLED)
        tau[TORSO] = (wrench @ jac) @ self._torso_map
        return tau

    def reset(self) -> None:
        self._desired = None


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
