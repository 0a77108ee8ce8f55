"""Desired impedances for the torso and the mobile base, eqs. (18)-(19)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ...compiled import kernel
from ...robot import Robot
from ..cartesian import orientation_error, spring_potential, spring_wrench
from ..coordinates import N_BASE, N_TORSO, Coordinates
from ..model_terms import point_jacobian, rotation_of
from .base import CycleContext, InPlaceSubtask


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


@kernel
def chest_goal(
    base: np.ndarray, desired_rotation: np.ndarray, desired_position: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The chest's desired frame of eq. (18) in the world (rotation, position): fixed to the base (a placement row)."""
    base_rotation = rotation_of(base)
    return base_rotation @ desired_rotation, base_rotation @ desired_position + base[9:]


@kernel
def torso_potential(
    chest: np.ndarray,
    base: np.ndarray,
    desired_rotation: np.ndarray,
    desired_position: np.ndarray,
    k_t: float,
    k_r: float,
) -> float:
    """V_s of the chest spring of eq. (18): 1/2 k_t |dp|^2 + k_r (1 - cos phi) toward chest_goal."""
    rotation, position = chest_goal(base, desired_rotation, desired_position)
    return spring_potential(chest[9:] - position, rotation_of(chest), rotation, k_t, k_r, np.inf)


@kernel
def torso_torque(
    chest: np.ndarray,
    base: np.ndarray,
    desired_rotation: np.ndarray,
    desired_position: np.ndarray,
    world_jacobian: np.ndarray,
    support: np.ndarray,
    torso_map: np.ndarray,
    k_t: float,
    k_r: float,
    tau: np.ndarray,
) -> None:
    """tau_q,torso of eq. (19), written into ``tau``: the chest spring's wrench (eq. 18, its desired frame fixed to
    the base) through the chest's Jacobian, on torso 1-3; chest and base are joint placement rows (see
    model_terms.placements_view)."""
    rotation, position = chest_goal(base, desired_rotation, desired_position)
    wrench = spring_wrench(chest[9:] - position, orientation_error(rotation_of(chest), rotation), k_t, k_r, np.inf)
    tau[:] = 0.0
    tau[N_BASE : N_BASE + N_TORSO] = (wrench @ point_jacobian(world_jacobian, support, chest[9:])) @ torso_map


class TorsoImpedance(InPlaceSubtask):
    """tau_q,torso of eq. (19): the chest held at a desired frame relative to the base (default: its frame at the
    first cycle after a reset, i.e. home)."""

    name = "torso"
    stores_energy = True

    def __init__(self, robot: Robot, params: TorsoImpedanceParams | None = None):
        super().__init__()
        self.params = params or TorsoImpedanceParams()
        model = robot.pin_model
        self.joint = model.getJointId(f"{self.params.frame}_joint")
        self.base_joint = model.getJointId(robot.groups["base"].names[2])  # the yaw joint: the base frame, raised
        coords = Coordinates.of(robot)
        self._support = coords.support(model, self.joint)
        # V_t depends on the torso joints only (the frame is taken relative to the base): controlled dofs -> torso 1-3.
        torso_map = np.zeros((model.nv, len(robot.torso_coupling.T)))
        torso_map[robot.groups["torso_all"].dof] = robot.torso_coupling
        self._torso_map = np.ascontiguousarray(torso_map[coords.controlled_dofs])
        # The yaw joint's frame is the floor-plane base frame lifted by a constant: targets are kept in the former.
        data = model.createData()
        pin.forwardKinematics(model, data, robot.home)
        floor_r, floor_p = planar_frame(*robot.home[robot.groups["base"].qpos])
        self._joint_from_floor = data.oMi[self.base_joint].actInv(pin.SE3(floor_r, floor_p))
        self._desired: pin.SE3 | None = None  # the chest in the yaw joint's frame
        self._desired_rotation, self._desired_position = np.eye(3), np.zeros(3)  # the same, as the kernel reads it

    def set_target(self, position_in_base: np.ndarray, rotation_in_base: np.ndarray) -> None:
        """Desired chest frame relative to the base (base_link frame on the floor plane)."""
        self._keep(
            self._joint_from_floor
            * pin.SE3(np.array(rotation_in_base, dtype=float), np.array(position_in_base, dtype=float))
        )

    def _keep(self, desired: pin.SE3) -> None:
        self._desired = desired
        self._desired_rotation, self._desired_position = desired.rotation.copy(), desired.translation.copy()

    def _placements(self, ctx: CycleContext) -> tuple[np.ndarray, np.ndarray]:
        """The chest's and the base's placement rows (the desired chest in the base is kept at the first call)."""
        placements = ctx.terms.placements
        chest, base = placements[self.joint], placements[self.base_joint]
        if self._desired is None:
            self._keep(
                pin.SE3(rotation_of(base), base[9:].copy()).actInv(pin.SE3(rotation_of(chest), chest[9:].copy()))
            )
        return chest, base

    def potential(self, ctx: CycleContext) -> float:
        """V_s of the chest spring, 1/2 k_t |dp|^2 + k_r (1 - cos phi)."""
        p = self.params
        chest, base = self._placements(ctx)
        return torso_potential(
            chest,
            base,
            self._desired_rotation,
            self._desired_position,
            p.translational_stiffness_n_per_m,
            p.rotational_stiffness_nm_per_rad,
        )

    def write_torque(self, ctx: CycleContext, out: np.ndarray) -> None:
        p = self.params
        chest, base = self._placements(ctx)
        torso_torque(
            chest,
            base,
            self._desired_rotation,
            self._desired_position,
            ctx.terms.jacobian_world,
            self._support,
            self._torso_map,
            p.translational_stiffness_n_per_m,
            p.rotational_stiffness_nm_per_rad,
            out,
        )

    def reset(self) -> None:
        self._desired = None


@dataclass
class BaseImpedanceParams:
    """Planar spring of the base toward a desired pose, eq. (18) second term."""

    translational_stiffness_n_per_m: float = 150.0
    rotational_stiffness_nm_per_rad: float = 60.0


class BaseImpedance(InPlaceSubtask):
    """tau_b,base of eq. (19): off until a desired base pose (x, y, theta) is set."""

    name = "base"
    stores_energy = True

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
        return 0.5 * p.translational_stiffness_n_per_m * float(dp @ dp) + p.rotational_stiffness_nm_per_rad * (
            1.0 - math.cos(ctx.base_pose[2] - self.target[2])
        )

    def write_torque(self, ctx: CycleContext, out: np.ndarray) -> None:
        if self.target is None:
            out[:] = 0.0
            return
        p = self.params
        base_torque(
            ctx.base_pose, self.target, p.translational_stiffness_n_per_m, p.rotational_stiffness_nm_per_rad, out
        )


@kernel
def base_torque(pose: np.ndarray, target: np.ndarray, k_t: float, k_r: float, tau: np.ndarray) -> None:
    """tau_b,base of eq. (19), written into ``tau``: the planar spring's force, turned into the base frame, and its
    torque."""
    tau[:] = 0.0
    c, s = math.cos(pose[2]), math.sin(pose[2])
    fx, fy = -k_t * (pose[0] - target[0]), -k_t * (pose[1] - target[1])
    tau[0] = c * fx + s * fy
    tau[1] = -s * fx + c * fy
    tau[2] = -k_r * math.sin(pose[2] - target[2])
