"""``Simulation``: the headless public API (the paper's low-dimensional task-space interface).

Plant (MuJoCo) and whole-body controller, stepped together at 1 kHz::

    sim = Simulation()
    p, wxyz = sim.tcp_pose["right"]
    sim.set_tcp_target("right", p + [0.2, 0, 0], wxyz)
    sim.step(2.0)

State is read through properties (per-TCP ones are mappings by side); everything that changes the
simulation is a method that validates its input and raises ``ValueError`` without changing anything
when it is unusable.  ``step`` is the one way to advance time: a diverging plant is reset to home
and the reason kept in ``messages``.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Callable, Hashable, Iterator, Mapping
from typing import Any, NamedTuple

import mujoco
import numpy as np
import pinocchio as pin

from . import external
from . import validation as check
from .channels import ADDENDS, Channel, channels
from .compiled import compiling, kernel
from .controller.admittance import AdmittanceParams
from .controller.cartesian import CartesianImpedanceParams
from .controller.subtasks.base import Subtask
from .controller.trajectory import PoseTrajectory, TrajectoryLimits
from .controller.views import (
    CollisionPair,
    JointRange,
    collision_pairs,
    instantaneous_centre,
    joint_ranges,
    manipulabilities,
    to_world,
)
from .controller.whole_body import Command, WholeBodyController
from .energy import ENERGY, EnergyBalance, EnergyMonitor
from .external import MAX_PUSH_DURATION_S, MAX_PUSH_FORCE_N, MAX_PUSH_TORQUE_NM, Push, Spring
from .feedback import BLOCKED, CONTACT, KINEMATICS, OUT_OF_REACH, PUSH, TORQUE_LIMITS, TcpFeedback, blocker
from .log import RollingLog
from .plant import Plant, PlantDiverged
from .plant.obstacles import Obstacle
from .plant.plant import base_frame_twist
from .robot import SIDES, Robot, load

MAX_STEP_S = 3600.0
LOG_SECONDS = 60.0
IMPEDANCE_LIMITS = {  # accepted range of each main-task parameter set_impedance may change
    "translational_stiffness_n_per_m": (10.0, 5000.0),
    "rotational_stiffness_nm_per_rad": (1.0, 1000.0),
    "damping_ratio": (0.05, 2.0),
}


class Pose(NamedTuple):
    """A frame: world position (m) and orientation (unit quaternion, scalar first)."""

    position: np.ndarray
    wxyz: np.ndarray


class PerSide(Mapping):
    """A read-only mapping side -> value, each value computed when it is read."""

    def __init__(self, read: Callable[[str], Any]):
        self._read = read

    def __getitem__(self, side: str) -> Any:
        if side not in SIDES:
            raise KeyError(f"side must be one of {SIDES}, got {side!r}")
        return self._read(side)

    def __iter__(self) -> Iterator[str]:
        return iter(SIDES)

    def __len__(self) -> int:
        return len(SIDES)


def wxyz_to_matrix(wxyz: np.ndarray) -> np.ndarray:
    """Rotation matrix of a unit quaternion, scalar first."""
    return pin.Quaternion(float(wxyz[0]), float(wxyz[1]), float(wxyz[2]), float(wxyz[3])).matrix()


def matrix_to_wxyz(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternion (scalar first, w >= 0) of a rotation matrix."""
    q = pin.Quaternion(rotation)
    out = np.array([q.w, q.x, q.y, q.z])
    return out if out[0] >= 0 else -out


class Simulation:
    """Justin under whole-body impedance control, headless, at 1 kHz."""

    def __init__(
        self,
        robot: Robot | None = None,
        cartesian: CartesianImpedanceParams | None = None,
        admittance: AdmittanceParams | None = None,
        trajectory: TrajectoryLimits | None = None,
    ):
        self.robot = robot or load()
        self.plant = Plant(self.robot)
        self.controller = WholeBodyController(self.robot, cartesian, admittance)
        self.trajectory_limits = trajectory or TrajectoryLimits()
        self.messages: list[str] = []
        self.recoveries = 0  # how many times a diverging plant was reset to home
        self._last_command: Command | None = None
        self._pushes: list[Push] = []
        self._springs: dict[Hashable, Spring] = {}
        self._wrenched = False  # external wrenches were written last step (and must be cleared when they end)
        self._trajectories: dict[str, PoseTrajectory] = {}
        self._desired_positions = np.zeros((len(SIDES), 3))  # the trajectories' desired frames (their storage)
        self._desired_rotations = np.zeros((len(SIDES), 3, 3))
        self._tcp_sites = np.array([self.robot.tcp_sites[s] for s in SIDES])
        self._neck_actuators = self.robot.groups["neck"].actuators
        self._obstacle_points = np.zeros((0, 3))
        self._next_scan = 0.0
        self._feedback = TcpFeedback(SIDES)
        names = {self.robot.qpos_of(name): name for name in self.robot.joint_names}
        self._end_stop_names = [names[i] for i in self.controller.coords.upper_dofs]
        self.tcp_state_changes: list[tuple[float, str, str]] = []  # (time, side, state) of every change
        self._energy = EnergyMonitor(self.controller)
        self._make_log()
        self.reset()
        self._warm_up()

    def _warm_up(self) -> None:
        """One cycle through every kernel of the control cycle (an obstacle point, a base target, a turning base and
        a moving desired frame make every part compute), then home again: a first start compiles them here, with a
        progress line, not inside the first real-time cycles."""
        with compiling():
            p, wxyz = self.tcp_pose["right"]
            self.set_tcp_target("right", p + [1e-3, 0.0, 0.0], wxyz)
            self.set_base_target(*self.base_pose)
            self.controller.base_velocity = np.array([0.0, 0.0, 0.1])
            self._obstacle_points, self._next_scan = np.array([[5.0, 0.0, 0.25]]), np.inf
            self._cycle()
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
    def base_pose(self) -> np.ndarray:
        """(x, y, theta) of the base in the world (odometry)."""
        return self.plant.base_pose()

    @property
    def base_velocity(self) -> np.ndarray:
        """(vx, vy, vtheta) commanded by the admittance (eq. 2), base frame."""
        return self.controller.base_velocity.copy()

    @property
    def joint_positions(self) -> dict[str, float]:
        """Joint name -> position (rad or m), every joint of the model."""
        qpos = self.plant.data.qpos
        return {name: float(qpos[self.robot.qpos_of(name)]) for name in self.robot.joint_names}

    @property
    def body_poses(self) -> tuple[np.ndarray, np.ndarray]:
        """Every MuJoCo body's world position (nbody x 3) and orientation (nbody x 4, wxyz), copies."""
        return self.plant.data.xpos.copy(), self.plant.data.xquat.copy()

    @property
    def tcp_pose(self) -> PerSide:
        """Measured TCP pose by side."""

        def read(side: str) -> Pose:
            site, d = self.robot.tcp_sites[side], self.plant.data
            return Pose(d.site_xpos[site].copy(), matrix_to_wxyz(d.site_xmat[site].reshape(3, 3)))

        return PerSide(read)

    @property
    def tcp_target(self) -> PerSide:
        """The target set for each TCP (where its trajectory generator is heading)."""
        return PerSide(lambda side: self._trajectory_frame(side, target=True))

    @property
    def tcp_desired(self) -> PerSide:
        """The desired frame of eq. (4) of each TCP at this instant (on its way to the target)."""
        return PerSide(lambda side: self._trajectory_frame(side, target=False))

    def _trajectory_frame(self, side: str, target: bool) -> Pose:
        t = self._trajectories[side]
        if target:
            return Pose(t.target_position.copy(), matrix_to_wxyz(t.target_rotation))
        return Pose(t.position.copy(), matrix_to_wxyz(t.rotation))

    @property
    def tcp_error(self) -> PerSide:
        """x - x_d of eq. (5) of each TCP at the last cycle (6: position, sin(phi) axis); zero before the first."""

        def read(side: str) -> np.ndarray:
            if self._last_command is None:
                return np.zeros(6)
            k = SIDES.index(side)
            return self._last_command.tcp_errors[6 * k : 6 * k + 6].copy()

        return PerSide(read)

    def tcp_state(self, side: str) -> str:
        """What TCP ``side`` is doing: "tracking", "moving", "out of reach" or "blocked by <what>" (see
        justin_viser.feedback); every change is in ``tcp_state_changes``."""
        return self._feedback.states[check.side(side)]

    @property
    def last_command(self) -> Command | None:
        """What the controller sent at the last cycle (None before the first)."""
        return self._last_command

    @property
    def subtask_names(self) -> list[str]:
        """Names of the controller's subtasks, in the order they are summed."""
        return [t.name for t in self.controller.subtasks]

    @property
    def subtask_enabled(self) -> dict[str, bool]:
        """Subtask name -> whether it is on."""
        return {t.name: t.enabled for t in self.controller.subtasks}

    @property
    def impedance(self) -> CartesianImpedanceParams:
        """The main task's parameters (a copy: change them with set_impedance)."""
        return dataclasses.replace(self.controller.cartesian)

    @property
    def obstacles(self) -> dict[str, Obstacle]:
        """The placed obstacles by name."""
        return dict(self.plant.obstacles.placed)

    @property
    def obstacle_points(self) -> np.ndarray:
        """The obstacle points X_obs the time-of-flight cameras saw at their last scan (world, n x 3)."""
        return self._obstacle_points

    @property
    def contacts(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Where the robot touches an obstacle: each contact's point and the force on the robot (world, N)."""
        return self.plant.obstacles.contacts()

    @property
    def camera_rays(self) -> np.ndarray:
        """The time-of-flight rays of the last scan: start and end (world, n x 2 x 3)."""
        return self.plant.tof.rays_world

    @property
    def pushes(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """The pushes acting now: the point each acts at and its force (world)."""
        return [(p.point(self.plant.data), p.force.copy()) for p in self._pushes if p.until > self.time]

    @property
    def springs(self) -> dict[Hashable, tuple[np.ndarray, np.ndarray]]:
        """The springs pulling now, by key: grabbed point and force (world)."""
        d = self.plant.data
        return {key: s.point_and_force(d) for key, s in self._springs.items()}

    @property
    def collision_pairs(self) -> list[CollisionPair]:
        """The pairs of links that self-collision avoidance (eq. 9) pushes apart now, with their witness points."""
        return collision_pairs(self.controller.subtasks)

    @property
    def icr(self) -> np.ndarray | None:
        """The instantaneous centre of rotation (eq. 15) of the commanded base twist, on the floor (world x, y);
        None while the base does not turn."""
        z = instantaneous_centre(self.controller.base_velocity)
        return None if z is None else to_world(z, self.base_pose)[0]

    @property
    def steering_axes(self) -> np.ndarray:
        """Where the wheels' steering axes meet the floor (world, 4 x 2): the ICR is kept r_0 from each (eq. 14)."""
        return to_world(self.robot.design.wheel_axes_xy(self.plant.leg_lengths()), self.base_pose)

    @property
    def joint_ranges(self) -> list[JointRange]:
        """Every limited joint of the torso and arms within its range, with the end-stop zones (eq. 17)."""
        return joint_ranges(self.controller.subtasks, self._end_stop_names, self.plant.data.qpos)

    @property
    def manipulability(self) -> dict[str, float]:
        """m = sqrt(det(J J^T)) of eq. (11) of each arm at the last cycle (eq. 12 acts on their product)."""
        if self._last_command is None:
            return {side: 0.0 for side in SIDES}
        return dict(zip(SIDES, manipulabilities(self.controller.evaluator.terms.jacobian)))

    @property
    def energy(self) -> EnergyBalance | None:
        """The closed loop's energy balance since the last reset (justin_viser.energy): the storage function S and
        every port's energy (J), as of its last sample (every 10 ms); None before the first cycle."""
        return self._energy.balance

    @property
    def channels(self) -> tuple[Channel, ...]:
        """What ``log`` records, in the order of its columns (see justin_viser.channels)."""
        return self._channels

    # -- commands ------------------------------------------------------------------------------
    def set_tcp_target(self, side: str, position, wxyz, smooth: bool = True) -> None:
        """New target for a TCP (world frame); ``smooth=False`` jumps the desired frame to it."""
        side = check.side(side)
        p = check.vector("position", position, 3)
        rotation = wxyz_to_matrix(check.unit_quaternion(wxyz))
        if smooth:
            self._trajectories[side].set_target(p, rotation)
        else:
            self._trajectories[side].jump(p, rotation)

    def reset_targets(self) -> None:
        """Targets and desired frames back onto the measured TCPs."""
        d = self.plant.data
        for k, side in enumerate(SIDES):
            site = self.robot.tcp_sites[side]
            self._trajectories[side] = PoseTrajectory(
                d.site_xpos[site],
                d.site_xmat[site].reshape(3, 3),
                self.trajectory_limits,
                out=(self._desired_positions[k], self._desired_rotations[k]),
            )

    def set_impedance(self, **values: float) -> None:
        """Change main-task parameters by name (see IMPEDANCE_LIMITS), all or none; they act from the next cycle."""
        accepted = {}
        for name, value in values.items():
            if name not in IMPEDANCE_LIMITS:
                raise ValueError(f"unknown impedance parameter {name!r}; have {sorted(IMPEDANCE_LIMITS)}")
            accepted[name] = check.number(name, value, *IMPEDANCE_LIMITS[name])
        with self._energy.change():
            for name, value in accepted.items():
                setattr(self.controller.cartesian, name, value)

    def push(self, link: str, force, duration: float, torque=None) -> None:
        """Apply an external wrench (world frame, N and N m) to ``link`` for ``duration`` seconds.

        ``link`` is a body name or ``"right_tcp"`` / ``"left_tcp"`` (the force then acts at the TCP).
        """
        m = self.robot.mj_model
        site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, link) if isinstance(link, str) else -1
        body = (
            int(m.site_bodyid[site])
            if site >= 0
            else (mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, link) if isinstance(link, str) else -1)
        )
        if body <= 0:
            raise ValueError(f"unknown link {link!r}: use a body name or 'right_tcp' / 'left_tcp'")
        f = check.vector("force", force, 3)
        t = np.zeros(3) if torque is None else check.vector("torque", torque, 3)
        if np.linalg.norm(f) > MAX_PUSH_FORCE_N:
            raise ValueError(f"force {np.linalg.norm(f):.0f} N exceeds {MAX_PUSH_FORCE_N:.0f} N")
        if np.linalg.norm(t) > MAX_PUSH_TORQUE_NM:
            raise ValueError(f"torque {np.linalg.norm(t):.0f} N m exceeds {MAX_PUSH_TORQUE_NM:.0f} N m")
        duration = check.seconds("duration", duration, MAX_PUSH_DURATION_S)
        self._pushes.append(Push(body, site, f, t, self.time + duration))

    def grab(self, key: Hashable, link: str, point, pointer) -> None:
        """Grab ``link`` of the robot at ``point`` (world) with a spring toward ``pointer`` (world), as a mouse drag
        does; ``key`` names the spring (one per hand or mouse)."""
        m = self.robot.mj_model
        body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, link) if isinstance(link, str) else -1
        if body <= 0 or link.startswith("obstacle"):
            raise ValueError(f"{link!r} is not a link of the robot")
        g, p = check.point("grabbed point", point), check.point("pointer", pointer)
        d = self.plant.data
        self._springs[key] = Spring(body, d.xmat[body].reshape(3, 3).T @ (g - d.xpos[body]), p)

    def pull(self, key: Hashable, pointer) -> None:
        """Move the pointer of the spring ``key``."""
        if key not in self._springs:
            raise ValueError(f"no spring {key!r}: grab a link first")
        self._springs[key].pointer = check.point("pointer", pointer)

    def holds(self, key: Hashable) -> bool:
        """Whether the spring ``key`` is pulling."""
        return key in self._springs

    def release(self, key: Hashable) -> None:
        """Let go of the spring ``key`` (nothing if there is none)."""
        self._springs.pop(key, None)

    def set_subtask_enabled(self, name: str, enabled: bool) -> None:
        """Switch a subtask on or off."""
        task = self.subtask(name)
        with self._energy.change(task):
            task.enabled = bool(enabled)

    def subtask(self, name: str) -> Subtask:
        """The subtask called ``name`` (its ``params`` are its paper values; see subtask_names)."""
        try:
            return self.controller.subtask(name)
        except KeyError as error:
            raise ValueError(str(error)) from None

    def set_torso_target(self, position_in_base, wxyz_in_base) -> None:
        """Desired chest (torso4) frame relative to the base, eq. (18); default: its home frame."""
        p = check.vector("position_in_base", position_in_base, 3)
        rotation = wxyz_to_matrix(check.unit_quaternion(wxyz_in_base))
        task = self.subtask("torso")
        with self._energy.change(task):
            task.set_target(p, rotation)

    def set_base_target(self, x: float, y: float, theta: float) -> None:
        """Desired base pose in the world (m, m, rad) for the base impedance of eq. (18)."""
        target = check.vector("base target", [x, y, theta], 3)
        task = self.subtask("base")
        with self._energy.change(task):
            task.target = target

    def clear_base_target(self) -> None:
        """No desired base pose: the base follows the hands alone."""
        task = self.subtask("base")
        with self._energy.change(task):
            task.target = None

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

    def add_subtask(self, task: Subtask) -> None:
        """Add your own subtask (its ``level`` says where: Level.TOP beside the main task, Level.NULL projected);
        the log gains its channel and starts again."""
        if any(t.name == task.name for t in self.controller.subtasks):
            raise ValueError(f"a subtask named {task.name!r} exists already")
        self.controller.add_subtask(task)
        self._energy.reset()
        self._make_log()

    # -- running -------------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to home at rest, targets on the TCPs, pushes, springs and log cleared; obstacles stay."""
        self.plant.reset()
        self.controller.reset()
        self._obstacle_points = np.zeros((0, 3))
        self._next_scan = 0.0
        self._feedback.reset()
        self.tcp_state_changes.clear()
        self._pushes.clear()
        self._springs.clear()
        self._wrenched = False
        self._last_command = None
        self._energy.reset()
        self.log.clear()
        self.reset_targets()

    def step(self, seconds: float | None = None) -> None:
        """Advance simulated time by ``seconds`` (rounded to whole 1 ms cycles; default: one cycle).  A diverging
        plant is reset to home (the reason kept in ``messages``) and the step goes on from there."""
        cycles = 1 if seconds is None else int(round(check.seconds("seconds", seconds, MAX_STEP_S) / self.dt))
        for _ in range(cycles):
            try:
                self._cycle()
            except PlantDiverged as error:
                self._recover(str(error))

    def _cycle(self) -> None:
        """One 1 ms cycle: trajectory, controller, external forces, plant step, log."""
        d, dt = self.plant.data, self.plant.dt  # the clock read as d.time: a property's call costs more than the read
        for trajectory in self._trajectories.values():  # each steps its rows of the desired frames in place
            trajectory.step(dt)
        if d.time >= self._next_scan:
            self._obstacle_points = self.plant.sense_obstacles()
            self._next_scan = d.time + self.plant.tof.params.period_s - 0.5 * dt
        command = self.controller.compute(
            d.qpos,
            d.qvel,
            self._desired_positions,
            self._desired_rotations,
            self._trajectories["right"].target_position,
            dt,
            self._obstacle_points,
        )
        self.plant.apply_joint_torques(command.joint_torques)
        self.plant.command_base_velocity(command.base_velocity)
        self.plant.set_actuators(self._neck_actuators, command.neck)
        if self._pushes:
            self._pushes = [p for p in self._pushes if p.until > d.time]
        if self._pushes or self._springs or self._wrenched:
            external.apply(d, self._pushes, list(self._springs.values()))
            self._wrenched = bool(self._pushes or self._springs)
        qvel_before = d.qvel.copy() if self._wrenched else None
        self.plant.step()
        self._energy.cycle(d.time, self._desired_positions, self._desired_rotations, d.qvel, dt, command.fault is None)
        if qvel_before is not None:
            work = external.work(self.plant.model, d, qvel_before, dt)
            self._energy.add_external(float(work.sum()), float(work[self.plant.base_dofs].sum()))
        self._last_command = command
        if command.fault and (not self.messages or self.messages[-1] != command.fault):
            self.messages.append(command.fault)
        if self._feedback.due(d.time):
            self._update_feedback(command)
        record_row(
            self.log.next_row(),
            self._columns,
            d.time,
            d.qpos,
            d.qvel,
            self.plant.base_qpos,
            self.plant.base_dofs,
            command.base_velocity,
            d.site_xpos,
            self._tcp_sites,
            self._desired_positions,
            command.tcp_errors,
            command.addends,
            command.norms,
            self._energy.values,
        )

    def _update_feedback(self, command: Command) -> None:
        """The TCPs' states (justin_viser.feedback); every change is kept, getting out of reach or blocked is also a
        message."""
        changes = self._feedback.update(
            self.time,
            self.plant.data.site_xpos[self._tcp_sites],
            command.tcp_errors,
            [not t.moving for t in self._trajectories.values()],
            command.out_of_reach.tolist(),
            self._blocker,
        )
        for side, state in changes:
            self.tcp_state_changes.append((self.time, side, state))
            if state == OUT_OF_REACH:
                cap = self.controller.cartesian.max_extension_m
                self.messages.append(f"{side} TCP target out of reach: its spring pulls with its {cap:.2f} m cap")
            elif state.startswith(BLOCKED):
                short = 100 * self._feedback.params.error_m
                self.messages.append(
                    f"{side} TCP {state}: it stopped more than {short:.0f} cm short of its desired frame"
                )

    def _blocker(self, k: int) -> str:
        """What blocks TCP k: the subtask working most against its spring, else contact, a push, the torque limits or
        the kinematics."""
        scores, own = self.controller.opposition(k)
        if self.contacts:
            fallback = CONTACT
        elif self._pushes or self._springs:
            fallback = PUSH
        elif self._last_command is not None and self._last_command.saturated:
            fallback = TORQUE_LIMITS
        else:
            fallback = KINEMATICS
        enabled = {name: value for name, value in scores.items() if self.subtask_enabled[name]}
        return blocker(enabled, own, self._feedback.params.opposing_share, fallback)

    def _recover(self, reason: str) -> None:
        message = f"{reason}; reset to home"
        self.messages.append(message)
        self.recoveries += 1
        warnings.warn(message, RuntimeWarning, stacklevel=4)
        self.reset()

    def _make_log(self) -> None:
        """The log of the channel table, and where record_row writes each of its values."""
        self._channels = channels(self.subtask_names)
        self.log = RollingLog({c.name: c.size for c in self._channels}, int(LOG_SECONDS / self.dt))
        names = ["time", "base_pose", "base_velocity", "base_velocity_measured"]
        for side in SIDES:
            names += [f"tcp_position_{side}", f"tcp_desired_{side}", f"tcp_error_{side}", f"tcp_distance_{side}"]
        names += [f"addend_{k}" for k in ADDENDS] + [f"subtask_{n}" for n in self.subtask_names]
        names += [f"energy_{k}" for k in ENERGY]
        if set(names) != set(self.log.columns):
            raise RuntimeError(
                f"record_row writes {sorted(names)}, the channel table declares {sorted(self.log.columns)}"
            )
        self._columns = np.array([self.log.columns[n].start for n in names])


@kernel
def record_row(
    row: np.ndarray,
    at: np.ndarray,
    time: float,
    qpos: np.ndarray,
    qvel: np.ndarray,
    base_qpos: np.ndarray,
    base_dofs: np.ndarray,
    base_velocity: np.ndarray,
    site_xpos: np.ndarray,
    tcp_sites: np.ndarray,
    desired_positions: np.ndarray,
    tcp_errors: np.ndarray,
    addends: np.ndarray,
    norms: np.ndarray,
    energy: np.ndarray,
) -> None:
    """One log row, each value at its channel's first column ``at[i]`` (Simulation._make_log names them): time, base
    pose, commanded and measured base twist (base frame), per TCP its position, desired position, error of eq. (5)
    and position distance, the three addends of eq. (21), every subtask's norm, the energy balance (ENERGY order)."""
    row[at[0]] = time
    for k in range(3):
        row[at[1] + k] = qpos[base_qpos[k]]
        row[at[2] + k] = base_velocity[k]
    row[at[3] : at[3] + 3] = base_frame_twist(qpos, qvel, base_qpos, base_dofs)
    for k in range(tcp_sites.size):
        a = at[4 + 4 * k : 8 + 4 * k]
        row[a[0] : a[0] + 3] = site_xpos[tcp_sites[k]]
        row[a[1] : a[1] + 3] = desired_positions[k]
        row[a[2] : a[2] + 6] = tcp_errors[6 * k : 6 * k + 6]
        e = tcp_errors[6 * k : 6 * k + 3]
        row[a[3]] = np.sqrt(e @ e)
    first = 4 + 4 * tcp_sites.size
    for i in range(addends.size):
        row[at[first + i]] = addends[i]
    for i in range(norms.size):
        row[at[first + addends.size + i]] = norms[i]
    for i in range(energy.size):
        row[at[first + addends.size + norms.size + i]] = energy[i]
