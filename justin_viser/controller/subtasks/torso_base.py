"""Desired impedances for the torso and the mobile base, eqs. (18)-(19)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..cartesian import orientation_error
from ..coordinates import N_CONTROLLED, TORSO
from .base import CycleContext, Subtask


def planar_pose(x: float, y: float, theta: float) -> pin.SE3:
    """The base frame on the floor plane as SE(3)."""
    c, s = np.cos(theta), np.sin(theta)
    return pin.SE3(np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]), np.array([x, y, 0.0]))


@dataclass
class TorsoImpedanceParams:
    """Spatial spring on the chest frame (torso4) relative to the base, eq. (18) first term."""

    translational_stiffness_n_per_m: float = 400.0
    rotational_stiffness_nm_per_rad: float = 80.0
    frame: str = "torso4"


class TorsoImpedance(Subtask):
    """tau_q,torso of eq. (19): the chest held at a desired frame relative to the base (default: home)."""

    name = "torso"

    def __init__(self, params: TorsoImpedanceParams | None = None):
        super().__init__()
        self.params = params or TorsoImpedanceParams()
        self.desired_in_base: pin.SE3 | None = None
        self._frame: int | None = None

    def frame_id(self, ctx: CycleContext) -> int:
        """Pinocchio frame of the chest."""
        if self._frame is None:
            self._frame = ctx.robot.pin_model.getFrameId(self.params.frame, pin.FrameType.BODY)
        return self._frame

    def torque(self, ctx: CycleContext) -> np.ndarray:
        p = self.params
        frame = self.frame_id(ctx)
        current = pin.updateFramePlacement(ctx.robot.pin_model, ctx.evaluator.data, frame)
        base = planar_pose(*ctx.base_pose)
        if self.desired_in_base is None:
            self.desired_in_base = base.actInv(current)
        desired = base.act(self.desired_in_base)
        wrench = np.concatenate([
            -p.translational_stiffness_n_per_m * (current.translation - desired.translation),
            -p.rotational_stiffness_nm_per_rad * orientation_error(current.rotation, desired.rotation),
        ])
        jac = pin.getFrameJacobian(ctx.robot.pin_model, ctx.evaluator.data, frame, pin.LOCAL_WORLD_ALIGNED)
        tau = np.zeros(N_CONTROLLED)
        # V_t depends on the torso joints only (the frame is taken relative to the base).
        tau[TORSO] = (ctx.coords.controlled_jacobian(jac, ctx.terms.q)[:, TORSO]).T @ wrench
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
