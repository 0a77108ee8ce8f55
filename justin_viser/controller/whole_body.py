"""The whole-body impedance controller: the centre and left of the paper's Fig. 3, composed by eq. (21).

One cycle: evaluate the model, the main task's torque (eq. 8), the top-priority subtasks
(collision avoidance level I), the null-space subtasks (eqs. 22-23) projected by N(J) (eq. 24);
the base part of the sum drives the admittance (eq. 2), the upper-body part the torque-controlled
joints, saturated at their limits.  The hands and the neck are commanded beside it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..robot import SIDES, Robot
from .admittance import AdmittanceParams, admittance_step
from .cartesian import (
    CartesianImpedanceParams,
    damping_wrenches,
    modal_damping,
    modal_task_inertia,
    pose_errors,
    saturated,
    stiffness_diagonal,
    stiffness_wrenches,
    task_modes,
)
from .coordinates import N_BASE, UPPER, Coordinates
from .hands import HandPosture
from .model_terms import ModelEvaluator, inverse_inertia
from .neck import LookAt
from .projection import null_space_torque
from .subtasks.base import CycleContext, Subtask, paper_norm
from ..plant.tof import TimeOfFlightParams
from .subtasks.arm_singularity import ArmSingularityAvoidance
from .subtasks.damping import NullSpaceDamping
from .subtasks.end_stops import END_STOPS_I, END_STOPS_II, EndStops
from .subtasks.platform_collision import PLATFORM_LEVEL_I, PLATFORM_LEVEL_II, PlatformCollisionAvoidance
from .subtasks.platform_singularity import PlatformSingularityAvoidance
from .subtasks.self_collision import LEVEL_I, LEVEL_II, SelfCollisionAvoidance, SelfCollisionScene
from .subtasks.torso_base import BaseImpedance, TorsoImpedance


@dataclass
class Command:
    """What the controller sends to the plant in one cycle, and what it reports."""

    joint_torques: np.ndarray  # over model dofs (nv): torso, arms, hands; zero elsewhere
    base_velocity: np.ndarray  # v^d of eq. (2), base frame
    neck: np.ndarray  # pan, tilt set-points (rad)
    tcp_errors: np.ndarray  # x - x_d of eq. (5), 12
    addend_norms: dict[str, float] = field(default_factory=dict)  # the three addends of eq. (21)
    subtask_norms: dict[str, float] = field(default_factory=dict)
    saturated: bool = False  # a joint torque was clipped at its limit
    out_of_reach: list[bool] = field(default_factory=lambda: [False, False])  # per TCP: spring at its cap
    fault: str | None = None  # set when the safe command replaced a non-finite one


def default_subtasks(robot: Robot, coords: Coordinates) -> list[Subtask]:
    """Every subtask of Sec. III-B: collision avoidance (and end stops) at two levels (eq. 21), the rest in the
    null space (eqs. 22-23)."""
    scene = SelfCollisionScene(robot, range_m=LEVEL_II.activation_distance_m)
    rays = TimeOfFlightParams().rays_per_camera
    return [
        SelfCollisionAvoidance(scene, LEVEL_I, "top"),
        PlatformCollisionAvoidance(robot, PLATFORM_LEVEL_I, "top", rays),
        EndStops(robot, coords, END_STOPS_I, "top"),
        SelfCollisionAvoidance(scene, LEVEL_II, "null"),
        PlatformCollisionAvoidance(robot, PLATFORM_LEVEL_II, "null", rays),
        PlatformSingularityAvoidance(robot),
        ArmSingularityAvoidance(),
        EndStops(robot, coords, END_STOPS_II, "null"),
        TorsoImpedance(robot),
        BaseImpedance(),
        NullSpaceDamping(),
    ]


class WholeBodyController:
    """Eq. (21): main task + top-priority subtasks + N(J) (null-space subtasks), at every plant step."""

    def __init__(self, robot: Robot, cartesian: CartesianImpedanceParams | None = None,
                 admittance: AdmittanceParams | None = None, subtasks: list[Subtask] | None = None):
        self.robot = robot
        self.coords = Coordinates.of(robot)
        self.evaluator = ModelEvaluator(robot, self.coords)
        self.cartesian = cartesian or CartesianImpedanceParams()
        self.admittance = admittance or AdmittanceParams()
        self.subtasks = subtasks if subtasks is not None else default_subtasks(robot, self.coords)
        self.hands = HandPosture(robot)
        self.neck = LookAt(robot)
        self.effort = robot.pin_model.effortLimit[self.coords.upper_q_index].copy()
        self.safe_damping_nms = 5.0  # joint damping of the fallback command
        self._legs = robot.groups["legs"].qpos
        self.max_velocity = np.array(robot.design.max_velocity)
        self.max_acceleration = np.array(robot.design.max_acceleration)
        self._stiffness_key: tuple[float, float] | None = None  # the parameters _stiffness_value was built from
        self._stiffness_value = np.zeros(12)
        self.reset()

    def reset(self) -> None:
        """Admittance at rest, subtasks' memories cleared."""
        self.base_velocity = np.zeros(N_BASE)
        self.neck.reset()
        for task in self.subtasks:
            task.reset()

    def _stiffness(self) -> np.ndarray:
        """K_c's diagonal, rebuilt only when the stiffness parameters changed (the UI may change them any time)."""
        p = self.cartesian
        key = (p.translational_stiffness_n_per_m, p.rotational_stiffness_nm_per_rad)
        if key != self._stiffness_key:
            self._stiffness_key, self._stiffness_value = key, stiffness_diagonal(p)
        return self._stiffness_value

    def subtask(self, name: str) -> Subtask:
        """The subtask called ``name``."""
        for task in self.subtasks:
            if task.name == name:
                return task
        raise KeyError(f"no subtask {name!r}; have {[t.name for t in self.subtasks]}")

    def compute(self, q: np.ndarray, qvel: np.ndarray, desired: dict[str, tuple[np.ndarray, np.ndarray]],
                look_at: np.ndarray, dt: float, obstacle_points: np.ndarray | None = None) -> Command:
        """One control cycle at model state (q, qvel) toward the desired TCP frames {side: (p, R)}."""
        terms = self.evaluator.evaluate(q, qvel)
        minv = inverse_inertia(terms, self.admittance.mass)
        jac = terms.jacobian
        lam_inv = jac @ minv @ jac.T
        errors = pose_errors(terms.tcp_position, terms.tcp_rotation,
                             {s: desired[s][0] for s in SIDES}, {s: desired[s][1] for s in SIDES})
        stiffness = self._stiffness()
        modes = task_modes(lam_inv, stiffness, self.cartesian.min_modal_frequency_radps)
        damping = modal_damping(modes, self.cartesian.damping_ratio)
        wrenches = stiffness_wrenches(errors, self.cartesian) + damping_wrenches(jac @ terms.velocity, damping)
        tau_cart = jac.T @ wrenches
        tau_cart[UPPER] += terms.gravity_upper  # eq. (8)

        ctx = CycleContext(self.robot, self.coords, terms, self.evaluator, minv, base_pose=q[self.coords.base_dofs],
                           base_mass=self.admittance.mass, dt=dt, base_velocity=self.base_velocity,
                           leg_lengths=q[self._legs],
                           obstacle_points=np.zeros((0, 3)) if obstacle_points is None else obstacle_points)
        taus = np.zeros((len(self.subtasks), len(tau_cart)))  # one row per subtask, zero while it is off
        tau_top = np.zeros(len(tau_cart))
        for row, task in zip(taus, self.subtasks):
            if task.enabled:
                row[:] = task.torque(ctx)
                if task.level == "top":
                    tau_top += row
        tau_null = taus.sum(axis=0) - tau_top
        norms = dict(zip([task.name for task in self.subtasks], paper_norm(taus).tolist()))
        tau_projected = null_space_torque(tau_null, jac, minv, modal_task_inertia(modes))
        tau = tau_cart + tau_top + tau_projected  # eq. (21)
        fault = None
        if not math.isfinite(float(tau.sum())):  # a NaN or an infinity anywhere makes the sum one
            # A subtask or the model went wrong: hold the arms up and still (gravity and joint damping), stop the base.
            fault = f"non-finite torque from the controller at q = {np.round(q[self.coords.upper_q_index], 3)}"
            tau = np.zeros_like(tau)
            tau[UPPER] = terms.gravity_upper - self.safe_damping_nms * terms.velocity[UPPER]
            tau[:N_BASE] = -self.admittance.damping * self.base_velocity
        self.base_velocity = admittance_step(self.base_velocity, tau[:N_BASE], self.admittance, dt,
                                             self.max_velocity, self.max_acceleration)
        tau_upper = np.minimum(np.maximum(tau[UPPER], -self.effort), self.effort)
        joint_torques = self.coords.upper_torques_to_model(tau_upper)
        joint_torques[self.hands.dofs] = self.hands.torque(q, qvel, terms.gravity_model)
        return Command(
            joint_torques=joint_torques,
            base_velocity=self.base_velocity.copy(),
            neck=self.neck.setpoints(self.evaluator.data, q, look_at),
            tcp_errors=errors,
            addend_norms={"cart": paper_norm(tau_cart), "ca_I": paper_norm(tau_top), "null": paper_norm(tau_projected)},
            subtask_norms=norms,
            saturated=bool((tau_upper != tau[UPPER]).any()),
            out_of_reach=saturated(errors, self.cartesian),
            fault=fault,
        )
