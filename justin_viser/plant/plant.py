"""MuJoCo simulation of Justin: torque-controlled upper body, velocity-controlled platform.

The platform follows the paper's Assumption 1: a kinematic controller realizes any commanded
base velocity within the feasible acceleration and velocity, here a rate limiter in front of stiff
velocity servos on the planar coordinates.  The wheels are slaved to the resulting twist each
step, so the view shows them and the steering rates the motion demands can be read.
"""

from __future__ import annotations

import copy
import math

import mujoco
import numpy as np

from ..compiled import kernel
from ..robot import Robot, motor_dofs
from ..robot.base_design import CORNERS, wheel_axes
from .obstacles import Obstacles
from .platform import rate_limit, steering_commands
from .tof import TimeOfFlight


class PlantDiverged(RuntimeError):
    """The simulation's state became non-finite or MuJoCo flagged an instability."""


class Plant:
    """Justin's MuJoCo model and data, with the platform's kinematic drive."""

    def __init__(self, robot: Robot):
        self.robot = robot
        self.model = copy.copy(robot.mj_model)  # its own: obstacles reshape the model, and load() shares one
        self.data = mujoco.MjData(self.model)
        self.obstacles = Obstacles(self.model, self.data)
        self.tof = TimeOfFlight(robot)
        g = robot.groups
        self._base_act = g["base"].actuators
        self._yaw = g["base"].qpos[2]
        self.base_qpos = g["base"].qpos
        self.base_dofs = g["base"].dof
        self._legs = g["legs"]
        self._steer = g["steering"]
        self._drive = g["drive"]
        self._motors, motor_dof = motor_dofs(self.model)
        self._motor_fold = robot.coupling_fold[motor_dof]
        self._vmax = np.array(robot.design.max_velocity)
        self._amax = np.array(robot.design.max_acceleration)
        self.dt = float(self.model.opt.timestep)  # s, fixed when the model is built
        self.reset()

    @property
    def time(self) -> float:
        """Simulated time in seconds."""
        return float(self.data.time)

    def reset(self, qpos: np.ndarray | None = None) -> None:
        """Back to ``qpos`` (default: home) at rest, every servo holding it."""
        mujoco.mj_resetData(self.model, self.data)
        for obstacle in self.obstacles.placed.values():
            self.obstacles.move(obstacle.name, obstacle.position)
        self.data.qpos[:] = self.robot.home if qpos is None else qpos
        self.data.ctrl[:] = 0.0
        self.base_velocity_command = np.zeros(3)
        self._base_reference = self.base_pose()
        self.base_velocity_target = np.zeros(3)
        self.steering_rates = np.zeros(len(CORNERS))
        self._steer_angles = self.data.qpos[self._steer.qpos].copy()
        self.data.ctrl[self._steer.actuators] = self._steer_angles
        self.data.ctrl[self._legs.actuators] = self.data.qpos[self._legs.qpos]
        neck = self.robot.groups["neck"]
        self.data.ctrl[neck.actuators] = self.data.qpos[neck.qpos]
        mujoco.mj_forward(self.model, self.data)

    def set_actuators(self, actuators: np.ndarray, values: np.ndarray) -> None:
        """Controls of the given actuators (torques for motors, positions for servos); MuJoCo clamps them to range."""
        self.data.ctrl[actuators] = values

    def apply_joint_torques(self, tau: np.ndarray) -> None:
        """Joint torques (nv) to the torque motors; passive coupled joints' entries go to their drivers."""
        motor_torques(self._motor_fold, tau, self._motors, self.data.ctrl)

    def command_base_velocity(self, twist_base_frame: np.ndarray) -> None:
        """Desired platform twist (vx, vy in m/s, vtheta in rad/s) in the base frame; limits apply each step."""
        self.base_velocity_target[:] = twist_base_frame

    def command_leg_lengths(self, lengths_m: np.ndarray) -> None:
        """Extension of each leg (CORNERS order) along its diagonal, within its travel."""
        self.data.ctrl[self._legs.actuators] = np.clip(lengths_m, *self.robot.design.leg_travel_m)

    def leg_lengths(self) -> np.ndarray:
        """Present extension of each leg (m), CORNERS order."""
        return self.data.qpos[self._legs.qpos].copy()

    def sense_obstacles(self) -> np.ndarray:
        """Obstacle points seen by the time-of-flight cameras now (world, k x 3)."""
        return self.tof.scan(self.model, self.data, bool(self.obstacles.placed))

    def base_pose(self) -> np.ndarray:
        """(x, y, theta) of base_link in the world: the odometry X_odo."""
        return self.data.qpos.take(self.base_qpos)

    def base_twist(self) -> np.ndarray:
        """Measured (vx, vy, vtheta) of base_link in its own frame."""
        return base_frame_twist(self.data.qpos, self.data.qvel, self.base_qpos, self.base_dofs)

    def _drive_platform(self) -> None:
        d = self.robot.design
        drive_platform(
            self.base_velocity_command,
            self.base_velocity_target,
            self._amax,
            self._vmax,
            self.dt,
            self.data.qpos,
            self.base_qpos,
            self._base_reference,
            self.robot.params.base_position_time_constant_s,
            self._legs.qpos,
            d.leg_roots,
            d.leg_directions,
            d.wheel_radius_m,
            self._steer_angles,
            self.steering_rates,
            self.data.ctrl,
            self._base_act,
            self._steer.actuators,
            self._drive.actuators,
        )

    def step(self) -> None:
        """Advance one time step; raises PlantDiverged if the state is no longer sound."""
        self._drive_platform()
        time = self.data.time
        mujoco.mj_step(self.model, self.data)
        # MuJoCo quietly resets a state it finds unsound (bad qpos, qvel or qacc): its clock then starts again at 0.
        unsound = self.data.time < time + 0.5 * self.dt
        if unsound or not finite_state(self.data.qpos, self.data.qvel):
            raise PlantDiverged(f"simulation diverged at t = {time:.3f} s")


@kernel
def finite_state(qpos: np.ndarray, qvel: np.ndarray) -> bool:
    """Whether every position and velocity is finite."""
    return np.isfinite(qpos).all() and np.isfinite(qvel).all()


@kernel
def base_frame_twist(qpos: np.ndarray, qvel: np.ndarray, base_qpos: np.ndarray, base_dofs: np.ndarray) -> np.ndarray:
    """The base's measured twist (vx, vy, vtheta) in its own frame: the world velocity of its planar joints turned
    by -yaw."""
    yaw = qpos[base_qpos[2]]
    c, s = math.cos(yaw), math.sin(yaw)
    vx, vy = qvel[base_dofs[0]], qvel[base_dofs[1]]
    return np.array([c * vx + s * vy, -s * vx + c * vy, qvel[base_dofs[2]]])


@kernel
def motor_torques(motor_fold: np.ndarray, tau: np.ndarray, motors: np.ndarray, ctrl: np.ndarray) -> None:
    """T^T tau on the torque motors: a passive coupled joint's torque goes to the joints that drive it."""
    ctrl[motors] = motor_fold @ tau


@kernel
def drive_platform(
    command: np.ndarray,
    target: np.ndarray,
    max_acceleration: np.ndarray,
    max_velocity: np.ndarray,
    dt: float,
    qpos: np.ndarray,
    base_qpos: np.ndarray,
    reference: np.ndarray,
    time_constant_s: float,
    leg_qpos: np.ndarray,
    leg_roots: np.ndarray,
    leg_directions: np.ndarray,
    wheel_radius_m: float,
    steer_angles: np.ndarray,
    steering_rates: np.ndarray,
    ctrl: np.ndarray,
    base_actuators: np.ndarray,
    steer_actuators: np.ndarray,
    drive_actuators: np.ndarray,
) -> None:
    """Assumption 1's kinematic drive, one step: the command rate-limited toward its target, the planar servos'
    velocity references (with the drift back to the integrated pose), each wheel steered and spun for the twist.
    Updates command, reference, steer_angles, steering_rates and ctrl in place."""
    v = rate_limit(command, target, max_acceleration, max_velocity, dt)
    command[:] = v
    yaw = qpos[base_qpos[2]]
    c, s = math.cos(yaw), math.sin(yaw)
    world = np.array([c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]])
    reference += world * dt
    for k in range(3):
        ctrl[base_actuators[k]] = world[k] + (reference[k] - qpos[base_qpos[k]]) / time_constant_s
    if not v.any():  # standing: the wheels keep their headings and stop
        steering_rates[:] = 0.0
        ctrl[drive_actuators] = 0.0
        return
    axes = wheel_axes(leg_roots, leg_directions, qpos[leg_qpos])
    angles, spin = steering_commands(v, axes, steer_angles, wheel_radius_m)
    steering_rates[:] = (angles - steer_angles) / dt
    steer_angles[:] = angles
    ctrl[steer_actuators] = angles
    ctrl[drive_actuators] = spin
