"""``Simulation``: the headless public API (the paper's low-dimensional task-space interface).

Plant (MuJoCo) and whole-body controller, stepped together at 1 kHz::

    sim = Simulation()
    p, wxyz = sim.tcp_pose("right")
    sim.set_tcp_target("right", p + [0.2, 0, 0], wxyz)
    sim.step(2.0)

Every setter validates its input and raises ``ValueError`` without changing anything when it is
unusable; a diverging plant is reset to home and the reason kept in ``messages``.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import mujoco
import numpy as np
import pinocchio as pin

from .controller.admittance import AdmittanceParams
from .controller.cartesian import CartesianImpedanceParams
from .controller.subtasks.base import Subtask
from .controller.trajectory import PoseTrajectory, TrajectoryLimits
from .compiled import compiling, kernel
from .controller.whole_body import ADDENDS, Command, WholeBodyController
from .log import RollingLog
from .plant import Plant, PlantDiverged
from .plant.plant import base_frame_twist
from .plant.obstacles import Obstacle
from .robot import SIDES, Robot, load

MAX_PUSH_FORCE_N = 1000.0
MAX_PUSH_TORQUE_NM = 200.0
MAX_PUSH_DURATION_S = 60.0
MAX_STEP_S = 3600.0
LOG_SECONDS = 60.0


def _vector(name: str, value, size: int) -> np.ndarray:
    try:
        out = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {size} numbers, got {value!r}") from None
    if out.shape != (size,):
        raise ValueError(f"{name} must have shape ({size},), got {out.shape}")
    if not np.all(np.isfinite(out)):
        raise ValueError(f"{name} must be finite, got {out}")
    return out


def _seconds(name: str, value, maximum: float) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number of seconds, got {value!r}") from None
    if not (np.isfinite(out) and 0.0 <= out <= maximum):
        raise ValueError(f"{name} must be within [0, {maximum:.0f}] s, got {out}")
    return out


def _unit_quaternion(wxyz) -> np.ndarray:
    q = _vector("wxyz", wxyz, 4)
    norm = float(np.linalg.norm(q))
    if abs(norm - 1.0) > 0.01:
        raise ValueError(f"wxyz must be a unit quaternion (norm within 1 %), got norm {norm:.4g}")
    return q / norm


def _side(side) -> str:
    if side not in SIDES:
        raise ValueError(f"side must be one of {SIDES}, got {side!r}")
    return side


def wxyz_to_matrix(wxyz: np.ndarray) -> np.ndarray:
    """Rotation matrix of a unit quaternion, scalar first."""
    return pin.Quaternion(float(wxyz[0]), float(wxyz[1]), float(wxyz[2]), float(wxyz[3])).matrix()


def matrix_to_wxyz(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternion (scalar first, w >= 0) of a rotation matrix."""
    q = pin.Quaternion(rotation)
    out = np.array([q.w, q.x, q.y, q.z])
    return out if out[0] >= 0 else -out


@dataclass
class Push:
    """An external wrench (world frame) on a body, at a point, until ``until`` (simulated seconds)."""

    body: int
    site: int  # -1: at the body's centre of mass
    force: np.ndarray
    torque: np.ndarray
    until: float


class Simulation:
    """Justin under whole-body impedance control, headless, at 1 kHz."""

    def __init__(self, robot: Robot | None = None, cartesian: CartesianImpedanceParams | None = None,
                 admittance: AdmittanceParams | None = None, trajectory: TrajectoryLimits | None = None):
        self.robot = robot or load()
        self.plant = Plant(self.robot)
        self.controller = WholeBodyController(self.robot, cartesian, admittance)
        self.trajectory_limits = trajectory or TrajectoryLimits()
        self.messages: list[str] = []
        self.last_command: Command | None = None
        self._pushes: list[Push] = []
        self._trajectories: dict[str, PoseTrajectory] = {}
        self._desired_positions = np.zeros((len(SIDES), 3))  # the trajectories' desired frames, this cycle
        self._desired_rotations = np.zeros((len(SIDES), 3, 3))
        self._tcp_sites = np.array([self.robot.tcp_sites[s] for s in SIDES])
        self._neck_actuators = self.robot.groups["neck"].actuators
        self.log = self._make_log()
        self.reset()
        self._warm_up()

    def _warm_up(self) -> None:
        """One cycle through every kernel of the control cycle (an obstacle point, a base target, a turning base and
        a moving desired frame make every part compute), then home again: a first start compiles them here, with a
        progress line, not inside the first real-time cycles."""
        with compiling():
            p, wxyz = self.tcp_pose("right")
            self.set_tcp_target("right", p + [1e-3, 0.0, 0.0], wxyz)
            self.set_base_target(*self.base_pose())
            self.controller.base_velocity = np.array([0.0, 0.0, 0.1])
            self.obstacle_points, self._next_scan = np.array([[5.0, 0.0, 0.25]]), np.inf
            self.cycle()
        self.clear_base_target()
        self.reset()

    # -- state ---------------------------------------------------------------------------------
    @property
    def dt(self) -> float:
        """Control and plant period (s)."""
        return self.plant.dt

    @property
    def time(self) -> float:
        """Simulated time (s)."""
        return self.plant.time

    @property
    def base_velocity(self) -> np.ndarray:
        """(vx, vy, vtheta) commanded by the admittance (eq. 2), base frame."""
        return self.controller.base_velocity.copy()

    @property
    def joint_positions(self) -> dict[str, float]:
        """Joint name -> position (rad or m), every joint of the model."""
        qpos = self.plant.data.qpos
        return {name: float(qpos[self.robot.qpos_of(name)]) for name in self.robot.joint_names}

    def base_pose(self) -> np.ndarray:
        """(x, y, theta) of the base in the world (odometry)."""
        return self.plant.base_pose()

    def tcp_pose(self, side: str) -> tuple[np.ndarray, np.ndarray]:
        """Measured TCP pose: world position (m) and orientation (wxyz)."""
        site = self.robot.tcp_sites[_side(side)]
        d = self.plant.data
        return d.site_xpos[site].copy(), matrix_to_wxyz(d.site_xmat[site].reshape(3, 3))

    def tcp_target(self, side: str) -> tuple[np.ndarray, np.ndarray]:
        """The target set for a TCP (where the trajectory generator is heading)."""
        t = self._trajectories[_side(side)]
        return t.target_position.copy(), matrix_to_wxyz(t.target_rotation)

    def tcp_desired(self, side: str) -> tuple[np.ndarray, np.ndarray]:
        """The desired frame of eq. (4) at this instant (on its way to the target)."""
        t = self._trajectories[_side(side)]
        return t.position.copy(), matrix_to_wxyz(t.rotation)

    # -- commands ------------------------------------------------------------------------------
    def set_tcp_target(self, side: str, position, wxyz, smooth: bool = True) -> None:
        """New target for a TCP (world frame); ``smooth=False`` jumps the desired frame to it."""
        side = _side(side)
        p = _vector("position", position, 3)
        rotation = wxyz_to_matrix(_unit_quaternion(wxyz))
        if smooth:
            self._trajectories[side].set_target(p, rotation)
        else:
            self._trajectories[side].jump(p, rotation)

    def reset_targets(self) -> None:
        """Targets and desired frames back onto the measured TCPs."""
        for side in SIDES:
            site = self.robot.tcp_sites[side]
            d = self.plant.data
            self._trajectories[side] = PoseTrajectory(d.site_xpos[site].copy(), d.site_xmat[site].reshape(3, 3).copy(),
                                                      self.trajectory_limits)

    def push(self, link: str, force, duration: float, torque=None) -> None:
        """Apply an external wrench (world frame, N and N m) to ``link`` for ``duration`` seconds.

        ``link`` is a body name or ``"right_tcp"`` / ``"left_tcp"`` (the force then acts at the TCP).
        """
        m = self.robot.mj_model
        site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, link) if isinstance(link, str) else -1
        body = int(m.site_bodyid[site]) if site >= 0 else (
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, link) if isinstance(link, str) else -1)
        if body <= 0:
            raise ValueError(f"unknown link {link!r}: use a body name or 'right_tcp' / 'left_tcp'")
        f = _vector("force", force, 3)
        t = np.zeros(3) if torque is None else _vector("torque", torque, 3)
        if np.linalg.norm(f) > MAX_PUSH_FORCE_N:
            raise ValueError(f"force {np.linalg.norm(f):.0f} N exceeds {MAX_PUSH_FORCE_N:.0f} N")
        if np.linalg.norm(t) > MAX_PUSH_TORQUE_NM:
            raise ValueError(f"torque {np.linalg.norm(t):.0f} N m exceeds {MAX_PUSH_TORQUE_NM:.0f} N m")
        duration = _seconds("duration", duration, MAX_PUSH_DURATION_S)
        self._pushes.append(Push(body, site, f, t, self.time + duration))

    # -- subtasks, torso and base, obstacles ------------------------------------------------------
    @property
    def subtask_names(self) -> list[str]:
        """Names of the controller's subtasks, in the order they are summed."""
        return [t.name for t in self.controller.subtasks]

    def subtask_enabled(self, name: str) -> bool:
        """Whether a subtask is on."""
        return self._subtask(name).enabled

    def set_subtask_enabled(self, name: str, enabled: bool) -> None:
        """Switch a subtask on or off."""
        self._subtask(name).enabled = bool(enabled)

    def _subtask(self, name: str) -> Subtask:
        try:
            return self.controller.subtask(name)
        except KeyError as error:
            raise ValueError(str(error)) from None

    def set_torso_target(self, position_in_base, wxyz_in_base) -> None:
        """Desired chest (torso4) frame relative to the base, eq. (18); default: its home frame."""
        p = _vector("position_in_base", position_in_base, 3)
        rotation = wxyz_to_matrix(_unit_quaternion(wxyz_in_base))
        self._subtask("torso").set_target(p, rotation)

    def set_base_target(self, x: float, y: float, theta: float) -> None:
        """Desired base pose in the world (m, m, rad) for the base impedance of eq. (18)."""
        self._subtask("base").target = _vector("base target", [x, y, theta], 3)

    def clear_base_target(self) -> None:
        """No desired base pose: the base follows the hands alone."""
        self._subtask("base").target = None

    def add_obstacle(self, name: str, shape: str, size, position) -> None:
        """Place a box (size: x, y, z lengths) or cylinder (size: radius, height), centred at ``position``
        (x, y, z) or standing on the floor at (x, y); the time-of-flight cameras see it, the robot can hit it."""
        self.plant.obstacles.add(name, shape, size, position)

    def move_obstacle(self, name: str, position) -> None:
        """Move an obstacle (centre, or (x, y) on the floor)."""
        self.plant.obstacles.move(name, position)

    def remove_obstacle(self, name: str) -> None:
        """Take an obstacle away."""
        self.plant.obstacles.remove(name)

    @property
    def obstacles(self) -> dict[str, Obstacle]:
        """The placed obstacles by name."""
        return dict(self.plant.obstacles.placed)

    def add_subtask(self, task: Subtask) -> None:
        """Add your own subtask (its ``level`` says where: "top" beside the main task, "null" projected)."""
        if any(t.name == task.name for t in self.controller.subtasks):
            raise ValueError(f"a subtask named {task.name!r} exists already")
        self.controller.add_subtask(task)
        self.log = self._make_log()

    def active_pushes(self) -> list[Push]:
        """Pushes acting now."""
        return [p for p in self._pushes if p.until > self.time]

    # -- running -------------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to home at rest, targets on the TCPs, pushes and log cleared."""
        self.plant.reset()
        self.controller.reset()
        self.obstacle_points = np.zeros((0, 3))
        self._next_scan = 0.0
        self._out_of_reach = {side: False for side in SIDES}
        self._pushes.clear()
        self.log.clear()
        self.reset_targets()

    def step(self, seconds: float) -> None:
        """Advance simulated time by ``seconds`` (rounded to whole 1 ms cycles)."""
        seconds = _seconds("seconds", seconds, MAX_STEP_S)
        for _ in range(int(round(seconds / self.dt))):
            self.advance()

    def advance(self) -> None:
        """One cycle (``dt``); a diverging plant is reset to home and the reason kept in ``messages``."""
        try:
            self.cycle()
        except PlantDiverged as error:
            self._recover(str(error))

    def cycle(self) -> Command:
        """One 1 ms cycle: trajectory, controller, external forces, plant step, log."""
        d = self.plant.data
        for k, trajectory in enumerate(self._trajectories.values()):
            trajectory.step(self.dt)
            self._desired_positions[k], self._desired_rotations[k] = trajectory.position, trajectory.rotation
        if self.time >= self._next_scan:
            self.obstacle_points = self.plant.sense_obstacles()
            self._next_scan = self.time + self.plant.tof.params.period_s - 0.5 * self.dt
        command = self.controller.compute(d.qpos, d.qvel, self._desired_positions, self._desired_rotations,
                                          self._trajectories["right"].target_position, self.dt, self.obstacle_points)
        self.plant.apply_joint_torques(command.joint_torques)
        self.plant.command_base_velocity(command.base_velocity)
        self.plant.set_actuators(self._neck_actuators, command.neck)
        if self._pushes:
            self._apply_pushes()
        self.plant.step()
        self.last_command = command
        if command.fault and (not self.messages or self.messages[-1] != command.fault):
            self.messages.append(command.fault)
        for side, far in zip(SIDES, command.out_of_reach.tolist()):
            if far and not self._out_of_reach[side]:
                self.messages.append(f"{side} TCP target out of reach or blocked: its spring pulls with its "
                                     f"{self.controller.cartesian.max_extension_m:.2f} m cap")
            self._out_of_reach[side] = far
        self._record(command)
        return command

    def _apply_pushes(self) -> None:
        d = self.plant.data
        d.xfrc_applied[:] = 0.0  # a push that has ended leaves nothing behind
        self._pushes = self.active_pushes()
        for p in self._pushes:
            lever = (d.site_xpos[p.site] if p.site >= 0 else d.xipos[p.body]) - d.xipos[p.body]
            d.xfrc_applied[p.body, :3] += p.force
            d.xfrc_applied[p.body, 3:] += p.torque + np.cross(lever, p.force)

    def _recover(self, reason: str) -> None:
        message = f"{reason}; reset to home"
        self.messages.append(message)
        warnings.warn(message, RuntimeWarning, stacklevel=4)
        self.reset()

    # -- log -----------------------------------------------------------------------------------
    def _make_log(self) -> RollingLog:
        channels = {"time": 1, "base_pose": 3, "base_velocity": 3, "base_velocity_measured": 3}
        for side in SIDES:
            channels |= {f"tcp_position_{side}": 3, f"tcp_desired_{side}": 3, f"tcp_error_{side}": 6}
        channels |= {f"addend_{k}": 1 for k in ADDENDS}
        channels |= {f"subtask_{t.name}": 1 for t in self.controller.subtasks}
        return RollingLog(channels, int(LOG_SECONDS / self.dt))

    def _record(self, command: Command) -> None:
        d = self.plant.data
        record_row(self.log.next_row(), self.time, d.qpos, d.qvel, self.plant.base_qpos, self.plant.base_dofs,
                   command.base_velocity, d.site_xpos, self._tcp_sites, self._desired_positions, command.tcp_errors,
                   command.addends, command.norms)


@kernel
def record_row(row: np.ndarray, time: float, qpos: np.ndarray, qvel: np.ndarray, base_qpos: np.ndarray,
               base_dofs: np.ndarray, base_velocity: np.ndarray, site_xpos: np.ndarray, tcp_sites: np.ndarray,
               desired_positions: np.ndarray, tcp_errors: np.ndarray, addends: np.ndarray, norms: np.ndarray) -> None:
    """One log row in Simulation._make_log's order: time, base pose, commanded and measured base twist (base frame),
    per TCP its position, desired position and error, the three addends of eq. (21), every subtask's norm."""
    row[0] = time
    for k in range(3):
        row[1 + k] = qpos[base_qpos[k]]
        row[4 + k] = base_velocity[k]
    row[7:10] = base_frame_twist(qpos, qvel, base_qpos, base_dofs)
    at = 10
    for k in range(tcp_sites.size):
        row[at:at + 3] = site_xpos[tcp_sites[k]]
        row[at + 3:at + 6] = desired_positions[k]
        row[at + 6:at + 12] = tcp_errors[6 * k:6 * k + 6]
        at += 12
    row[at:at + addends.size] = addends
    row[at + addends.size:at + addends.size + norms.size] = norms
