"""The whole-body impedance controller: the centre and left of the paper's Fig. 3, composed by eq. (21).

One cycle: evaluate the model, the main task's torque (eq. 8), the top-priority subtasks
(collision avoidance level I), the null-space subtasks (eqs. 22-23) projected by N(J) (eq. 24);
the base part of the sum drives the admittance (eq. 2), the upper-body part the torque-controlled
joints, saturated at their limits.  The hands and the neck are commanded beside it.
"""

from __future__ import annotations

import numpy as np

from ..compiled import kernel
from ..plant.tof import TimeOfFlightParams
from ..robot import Robot
from .admittance import AdmittanceParams, admittance_step
from .cartesian import CartesianImpedanceParams, main_task, stiffness_diagonal, stiffness_wrenches
from .coordinates import N_BASE, N_CONTROLLED, UPPER, Coordinates
from .hands import HandPosture
from .model_terms import ModelEvaluator
from .neck import LookAt
from .projection import null_space_torque
from .subtasks.arm_singularity import ArmSingularityAvoidance
from .subtasks.base import CycleContext, Level, Subtask, paper_norm
from .subtasks.damping import NullSpaceDamping
from .subtasks.end_stops import END_STOPS_I, END_STOPS_II, EndStops
from .subtasks.platform_collision import PLATFORM_LEVEL_I, PLATFORM_LEVEL_II, PlatformCollisionAvoidance
from .subtasks.platform_singularity import PlatformSingularityAvoidance
from .subtasks.self_collision import LEVEL_I, LEVEL_II, SelfCollisionAvoidance, SelfCollisionScene
from .subtasks.torso_base import BaseImpedance, TorsoImpedance


class Command:
    """What the controller sends to the plant in one cycle, and what it reports: one instance, refilled every cycle."""

    def __init__(self, nv: int, subtask_names: list[str]):
        self.joint_torques = np.zeros(nv)  # over model dofs (nv): torso, arms, hands; zero elsewhere
        self.base_velocity = np.zeros(N_BASE)  # v^d of eq. (2), base frame
        self.neck = np.zeros(2)  # pan, tilt set-points (rad)
        self.tcp_errors = np.zeros(12)  # x - x_d of eq. (5), 12
        self.addends = np.zeros(len(ADDENDS))  # footnote-4 norms of the addends of eq. (21), ADDENDS order
        self.norms = np.zeros(len(subtask_names))  # footnote-4 norm of every subtask's torque, in their order
        self.subtask_names = subtask_names
        self.saturated = False  # a joint torque was clipped at its limit
        self.out_of_reach = np.zeros(2, dtype=bool)  # per TCP: spring at its cap
        self.fault: str | None = None  # set when the safe command replaced a non-finite one

    @property
    def addend_norms(self) -> dict[str, float]:
        """The three addends' norms by name."""
        return dict(zip(ADDENDS, self.addends.tolist()))

    @property
    def subtask_norms(self) -> dict[str, float]:
        """Every subtask's norm by name."""
        return dict(zip(self.subtask_names, self.norms.tolist()))


ADDENDS = ("cart", "ca_I", "null")  # tau_cart, the top-priority subtasks, N(J) tau_null: eq. (21)'s three terms


@kernel
def whole_body_torque(
    tau_cart: np.ndarray,
    taus: np.ndarray,
    top: np.ndarray,
    jacobian: np.ndarray,
    inertia_inverse: np.ndarray,
    lam: np.ndarray,
    addends: np.ndarray,
    norms: np.ndarray,
    projected: np.ndarray,
    tau: np.ndarray,
) -> bool:
    """Eq. (21): tau_cart + the top-priority subtasks (rows of taus where ``top``) + N(J) (the null-space ones,
    eqs. 22-24) written into ``tau``, and whether it is finite; writes the footnote-4 norms of the three addends and
    of every row, and the projected null-space torque N(J) tau_null into ``projected``."""
    tau_top = np.zeros(tau_cart.size)
    tau_null = np.zeros(tau_cart.size)
    for k in range(taus.shape[0]):
        norms[k] = paper_norm(taus[k])
        if top[k]:
            tau_top += taus[k]
        else:
            tau_null += taus[k]
    projected[:] = null_space_torque(tau_null, jacobian, inertia_inverse, lam)
    addends[0], addends[1], addends[2] = paper_norm(tau_cart), paper_norm(tau_top), paper_norm(projected)
    tau[:] = tau_cart + tau_top + projected
    return np.isfinite(tau).all()


@kernel
def actuate(
    tau: np.ndarray,
    base_velocity: np.ndarray,
    base_mass: np.ndarray,
    base_damping: np.ndarray,
    dt: float,
    max_velocity: np.ndarray,
    max_acceleration: np.ndarray,
    effort: np.ndarray,
    upper_index: np.ndarray,
    hand_dofs: np.ndarray,
    hand_desired: np.ndarray,
    q: np.ndarray,
    qvel: np.ndarray,
    gravity: np.ndarray,
    hand_stiffness: float,
    hand_damping: float,
    joint_torques: np.ndarray,
) -> tuple[np.ndarray, bool]:
    """Eq. (21)'s torque to the actuators: its base part through the admittance (eq. 2) into the next base velocity
    command, returned; the model's joint torques written: the upper body's part within the effort limits, the hands'
    posture (HandPosture's law); and whether a torque was clipped."""
    velocity = admittance_step(base_velocity, tau[:N_BASE], base_mass, base_damping, dt, max_velocity, max_acceleration)
    joint_torques[:] = 0.0
    clipped = False
    for i in range(upper_index.size):
        value = tau[N_BASE + i]
        limited = min(max(value, -effort[i]), effort[i])
        clipped = clipped or limited != value
        joint_torques[upper_index[i]] = limited
    for i in range(hand_dofs.size):
        d = hand_dofs[i]
        joint_torques[d] = gravity[d] + hand_stiffness * (hand_desired[i] - q[d]) - hand_damping * qvel[d]
    return velocity, clipped


def default_subtasks(robot: Robot, coords: Coordinates) -> list[Subtask]:
    """Every subtask of Sec. III-B: collision avoidance (and end stops) at two levels (eq. 21), the rest in the
    null space (eqs. 22-23)."""
    scene = SelfCollisionScene(robot, range_m=LEVEL_II.activation_distance_m)
    rays = TimeOfFlightParams().rays_per_camera
    return [
        SelfCollisionAvoidance(scene, LEVEL_I, Level.TOP),
        PlatformCollisionAvoidance(robot, PLATFORM_LEVEL_I, Level.TOP, rays),
        EndStops(robot, coords, END_STOPS_I, Level.TOP),
        SelfCollisionAvoidance(scene, LEVEL_II, Level.NULL),
        PlatformCollisionAvoidance(robot, PLATFORM_LEVEL_II, Level.NULL, rays),
        PlatformSingularityAvoidance(robot),
        ArmSingularityAvoidance(),
        EndStops(robot, coords, END_STOPS_II, Level.NULL),
        TorsoImpedance(robot),
        BaseImpedance(),
        NullSpaceDamping(),
    ]


def _check_level(task: Subtask) -> None:
    """A level that is not a Level (e.g. the string "top") would silently land in the null space."""
    if not isinstance(task.level, Level):
        raise TypeError(f"subtask {task.name!r}: level must be Level.TOP or Level.NULL, not {task.level!r}")


class WholeBodyController:
    """Eq. (21): main task + top-priority subtasks + N(J) (null-space subtasks), at every plant step."""

    def __init__(
        self,
        robot: Robot,
        cartesian: CartesianImpedanceParams | None = None,
        admittance: AdmittanceParams | None = None,
        subtasks: list[Subtask] | None = None,
    ):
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
        self.max_velocity = np.array(robot.design.max_velocity)
        self.max_acceleration = np.array(robot.design.max_acceleration)
        self._stiffness_key: tuple[float, float] | None = None  # the parameters _stiffness_value was built from
        self._stiffness_value = np.zeros(12)
        self._no_points = np.zeros((0, 3))
        self._lam = np.eye(12)  # Lambda of the last cycle (eq. 25)
        self._damping_wrench = np.zeros(12)  # F_d of the last cycle (eq. 6)
        self._tau_cart = np.zeros(N_CONTROLLED)  # tau_cart of the last cycle (eq. 8)
        self._tau = np.zeros(N_CONTROLLED)  # eq. (21)'s sum of the last cycle
        self._projected = np.zeros(N_CONTROLLED)  # N(J) tau_null of the last cycle (eq. 24)
        terms = self.evaluator.terms
        self._context = CycleContext(  # its arrays are the terms', refilled in place by every evaluation
            robot,
            self.coords,
            terms,
            self.evaluator,
            terms.inertia_inverse,
            terms.base_pose,
            self.admittance.mass,
            0.0,
            leg_lengths=terms.leg_lengths,
        )
        self._arrange()
        self.reset()

    def _arrange(self) -> None:
        """The per-cycle arrays sized by the subtask list: one torque row per subtask, which are top-priority, the
        command (called again when the list changes)."""
        for task in self.subtasks:
            _check_level(task)
        self._taus = np.zeros((len(self.subtasks), N_CONTROLLED))
        self._top = np.array([task.level is Level.TOP for task in self.subtasks], dtype=bool)
        self.command = Command(self.coords.nv, [task.name for task in self.subtasks])

    def add_subtask(self, task: Subtask) -> None:
        """Add a subtask (after those there are)."""
        _check_level(task)
        self.subtasks.append(task)
        self._arrange()

    def reset(self) -> None:
        """Admittance at rest, subtasks' memories cleared."""
        self.base_velocity = np.zeros(N_BASE)
        self._modes = np.eye(12)  # the main task's U of the last cycle, where the next eigendecomposition starts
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

    @property
    def context(self) -> CycleContext:
        """What the subtasks read at the last cycle (its terms, M^-1, the admittance's velocity before the cycle)."""
        return self._context

    @property
    def subtask_torques(self) -> np.ndarray:
        """Every subtask's torque at the last cycle, a row each in ``subtasks`` order, before eq. (24)'s projection."""
        return self._taus

    @property
    def top_priority(self) -> np.ndarray:
        """Which rows of ``subtask_torques`` enter eq. (21) unprojected (Level.TOP)."""
        return self._top

    @property
    def task_inertia(self) -> np.ndarray:
        """Lambda of eq. (25) at the last cycle (12 x 12)."""
        return self._lam

    @property
    def projected_null_torque(self) -> np.ndarray:
        """N(J) tau_null of eq. (24) at the last cycle: the null-space subtasks' sum, projected."""
        return self._projected

    @property
    def damping_wrench(self) -> np.ndarray:
        """F_d of eq. (6) at the last cycle (12: right TCP, then left)."""
        return self._damping_wrench

    def subtask(self, name: str) -> Subtask:
        """The subtask called ``name``."""
        for task in self.subtasks:
            if task.name == name:
                return task
        raise KeyError(f"no subtask {name!r}; have {[t.name for t in self.subtasks]}")

    def opposition(self, side: int) -> tuple[dict[str, float], float]:
        """Per subtask, how its torque acts on the spring of eq. (5) of TCP ``side`` (0 right, 1 left) at the last
        cycle: F_s . F_k, with F_s = (J^+)^T tau_s = Lambda J M^-1 tau_s the wrench at the TCPs that tau_s amounts to
        (eq. 25's inertia-weighted inverse), negative when it works against the spring's F_k; and F_k . F_k.

        The torques are taken before the projection of eq. (24): projected, a null-space torque amounts to no wrench
        at the TCPs by construction, yet when a hand has stalled at a limit it is what holds the body back, e.g. a
        platform-collision spring against the base's drive."""
        wrench = stiffness_wrenches(self.command.tcp_errors, self.cartesian)
        wrench[: 6 * side], wrench[6 * side + 6 :] = 0.0, 0.0  # TCP ``side``'s spring only
        jacobian, minv = self.evaluator.terms.jacobian, self._context.inertia_inverse
        scores = self._taus @ (minv @ ((self._lam @ wrench) @ jacobian))
        return dict(zip(self.command.subtask_names, scores.tolist())), float(wrench @ wrench)

    def compute(
        self,
        q: np.ndarray,
        qvel: np.ndarray,
        desired_positions: np.ndarray,
        desired_rotations: np.ndarray,
        look_at: np.ndarray,
        dt: float,
        obstacle_points: np.ndarray | None = None,
    ) -> Command:
        """One control cycle at model state (q, qvel) toward the desired TCP frames (2 x 3 positions, 2 x 3 x 3
        rotations: right, then left)."""
        terms = self.evaluator.evaluate(q, qvel, self.admittance.mass)
        ctx, minv = self._context, terms.inertia_inverse
        ctx.dt, ctx.base_velocity = dt, self.base_velocity
        ctx.obstacle_points = self._no_points if obstacle_points is None else obstacle_points
        cmd, p = self.command, self.cartesian
        tau_cart = self._tau_cart
        main_task(
            terms.jacobian,
            minv,
            terms.tcp_positions,
            terms.tcp_rotations,
            desired_positions,
            desired_rotations,
            terms.velocity,
            terms.gravity_upper,
            self._stiffness(),
            p.translational_stiffness_n_per_m,
            p.rotational_stiffness_nm_per_rad,
            p.max_extension_m,
            p.damping_ratio,
            p.min_modal_frequency_radps,
            self._modes,
            tau_cart,
            self._lam,
            cmd.tcp_errors,
            cmd.out_of_reach,
            self._damping_wrench,
        )
        taus = self._taus
        for row, task in zip(taus, self.subtasks):
            if task.enabled:
                task.write_torque(ctx, row)
            else:
                row[:] = 0.0
        tau = self._tau
        finite = whole_body_torque(
            tau_cart, taus, self._top, terms.jacobian, minv, self._lam, cmd.addends, cmd.norms, self._projected, tau
        )
        cmd.fault = None
        if not finite:
            # A subtask or the model went wrong: hold the arms up and still (gravity and joint damping), stop the base.
            cmd.fault = f"non-finite torque from the controller at q = {np.round(q[self.coords.upper_q_index], 3)}"
            tau[:] = 0.0
            tau[UPPER] = terms.gravity_upper - self.safe_damping_nms * terms.velocity[UPPER]
            tau[:N_BASE] = -self.admittance.damping * self.base_velocity
            self._modes[:] = np.eye(12)  # a non-finite U would start every later eigendecomposition from it
        a, h = self.admittance, self.hands
        self.base_velocity, cmd.saturated = actuate(
            tau,
            self.base_velocity,
            a.mass,
            a.damping,
            dt,
            self.max_velocity,
            self.max_acceleration,
            self.effort,
            self.coords.upper_q_index,
            h.dofs,
            h.desired,
            q,
            qvel,
            terms.gravity_model,
            h.params.stiffness_nm_per_rad,
            h.params.damping_nms,
            cmd.joint_torques,
        )
        cmd.base_velocity[:] = self.base_velocity
        cmd.neck[:] = self.neck.setpoints(terms.placements, q, look_at)
        return cmd
