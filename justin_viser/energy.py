"""The energy the closed loop stores and spends: the storage function S and the work through each of its ports.

S = T + V_imp + sum_s V_s: the kinetic energy of the 20 controlled coordinates in the controller's inertia
(eq. 25's M: the admittance's virtual mass M_b for the base, M_qq for the upper body), the TCP springs of
eq. (4) and the subtasks' potentials (eqs. 9-19).  Since the last reset (docs/equations.md, "Energy")::

    S - S_0 = E_external + E_targets + E_null_space - E_dissipated + E_residual

- E_external: the pushes' and the mouse springs' work on the upper body (force times the velocity where it
  acts, less the work on the base's coordinates: that goes to the base's velocity servo, Assumption 1);
- E_targets: what the moving or jumping desired frames did to the springs, and the user's changes of the
  controller (a subtask switched, a torso or base target set, the stiffness changed);
- E_null_space: the work of N(J) tau_null - tau_null, the exchange through eq. (24)'s projection, which theory
  does not make passive;
- E_dissipated: the main task's damping (eq. 6), the admittance's (eq. 2), and what each subtask's torque did
  that its potential does not store: its damping (eq. 9 and eq. 17 at level I, eq. 20), or for a field without
  a potential (eq. 14's, over velocities) all its work;
- E_residual: the rest, what the plant did that the controller's model of it leaves out (Assumptions 1-3: the
  base's own servo and inertia, clipped torques, the hands and neck, contacts, the integrator).

The works are integrated every cycle by one compiled kernel, at the mean of the velocities before and after
each plant step; S and the subtasks' potentials, which cost a Python call each, every ``period_s``.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .compiled import kernel
from .controller.cartesian import spring_potentials
from .controller.coordinates import N_BASE, N_CONTROLLED
from .controller.subtasks.base import Subtask
from .controller.whole_body import WholeBodyController

ENERGY = ("storage", "injected_external", "injected_targets", "dissipated", "null_space", "residual")  # logged
EXTERNAL, TARGETS, MAIN_DAMPING, ADMITTANCE_DAMPING, NULL_SPACE, ON_BASE = range(6)  # the ports; then the subtasks
N_PORTS = 6


@dataclass
class EnergyParams:
    """How often the storage function and the subtasks' potentials are evaluated (the works: every cycle)."""

    period_s: float = 0.01


class EnergyBalance(NamedTuple):
    """The storage function now and every port's energy since the last reset (J), as of the last sample."""

    time: float
    storage: float  # S = kinetic + springs + the potentials
    kinetic: float
    springs: float  # V_imp of eq. (4)
    potentials: dict[str, float]  # each subtask's V_s (0 while off)
    injected_external: float
    external_on_base: float  # what the external forces did on the base's coordinates, taken up by its servo
    injected_targets: float
    null_space: float
    dissipated: dict[str, float]  # "main task" (eq. 6), "admittance" (eq. 2), then each subtask
    residual: float


@kernel
def kinetic_energy(
    base_velocity: np.ndarray, base_mass: np.ndarray, velocity: np.ndarray, inertia_upper: np.ndarray
) -> float:
    """T = 1/2 v^T M_b v + 1/2 qdot^T M_qq qdot: eq. (25)'s block-diagonal M (Assumption 2), the admittance's v."""
    upper = velocity[N_BASE:]
    return 0.5 * (base_velocity @ (base_mass * base_velocity)) + 0.5 * (upper @ (inertia_upper @ upper))


@kernel
def cycle_work(
    works: np.ndarray,
    step: np.ndarray,
    positions: np.ndarray,
    rotations: np.ndarray,
    desired_positions: np.ndarray,
    desired_rotations: np.ndarray,
    previous_positions: np.ndarray,
    previous_rotations: np.ndarray,
    k_t: float,
    k_r: float,
    reach_m: float,
    taus: np.ndarray,
    top: np.ndarray,
    jacobian: np.ndarray,
    projected: np.ndarray,
    damping_wrench: np.ndarray,
    base_damping: np.ndarray,
    base_before: np.ndarray,
    base_after: np.ndarray,
    velocity_before: np.ndarray,
    qvel_after: np.ndarray,
    velocity_index: np.ndarray,
    dt: float,
) -> float:
    """Add one cycle's work through each port to ``works``, the plant step's also to ``step`` (zeroed first); return
    V_imp of eq. (4) now.

    The targets': how much V_imp of eq. (4) the desired frames' move since the previous cycle put in, at the TCPs'
    present poses (exact for a jump too); the previous frames then become the present ones.  The plant step's,
    at the mean of the controlled velocities before and after it (the admittance's v for the base): the
    dissipation of F_d (eq. 6) and of D_b (eq. 2, implicit in D_b as admittance_step integrates it), the null-space
    exchange x'^T (N(J) tau_null - tau_null) (eq. 24; ``projected`` is the controller's N(J) tau_null), and each
    subtask's own work x'^T tau_s (unprojected; after the ports, in subtask order).  Empty ``taus`` (a cycle whose
    command was not sound): the targets' work only.
    """
    now = spring_potentials(positions, rotations, desired_positions, desired_rotations, k_t, k_r, reach_m)
    before = spring_potentials(positions, rotations, previous_positions, previous_rotations, k_t, k_r, reach_m)
    works[TARGETS] += now - before
    previous_positions[:] = desired_positions
    previous_rotations[:] = desired_rotations
    step[:] = 0.0
    if taus.shape[0] == 0:
        return now
    x = np.empty(N_CONTROLLED)
    for i in range(N_BASE):
        x[i] = 0.5 * (base_before[i] + base_after[i])
    for i in range(N_BASE, N_CONTROLLED):
        x[i] = 0.5 * (velocity_before[i] + qvel_after[velocity_index[i]])
    step[MAIN_DAMPING] = -dt * (damping_wrench @ (jacobian @ x))
    step[ADMITTANCE_DAMPING] = dt * ((base_damping * base_after) @ x[:N_BASE])
    tau_null = np.zeros(N_CONTROLLED)
    for k in range(taus.shape[0]):  # loops: a BLAS call per 20-element dot costs more than its arithmetic
        power = 0.0
        for i in range(N_CONTROLLED):
            power += taus[k, i] * x[i]
            if not top[k]:
                tau_null[i] += taus[k, i]
        step[N_PORTS + k] = dt * power
    step[NULL_SPACE] = dt * ((projected - tau_null) @ x)
    works += step
    return now


@kernel
def settle(
    works: np.ndarray,
    step: np.ndarray,
    potentials: np.ndarray,
    enabled: np.ndarray,
    last_potentials: np.ndarray,
    last_enabled: np.ndarray,
    sampled_works: np.ndarray,
    dissipated: np.ndarray,
    ports: np.ndarray,
    values: np.ndarray,
    stored_else: float,
    start: float,
    started: bool,
) -> float:
    """The books at a sample (before the last plant step's works): each subtask's dissipation since the last sample,
    its work less what its potential stored (a subtask switched on or off: the jump is the targets'); the ports'
    energies; the logged values (ENERGY order) with S = ``stored_else`` (kinetic and springs) + the potentials.
    Returns S at the first sample (``start``, unchanged later)."""
    for i in range(potentials.size):
        stored = potentials[i] - last_potentials[i]
        if started and enabled[i] != last_enabled[i]:
            works[TARGETS] += stored
            stored = 0.0
        done = works[N_PORTS + i] - step[N_PORTS + i]
        if started:
            dissipated[i] -= done - sampled_works[i] + stored
        sampled_works[i] = done
        last_potentials[i], last_enabled[i] = potentials[i], enabled[i]
    for k in range(N_PORTS):
        ports[k] = works[k] - step[k]
    storage = stored_else + potentials.sum()
    if not started:
        start = storage
    total = ports[MAIN_DAMPING] + ports[ADMITTANCE_DAMPING] + dissipated.sum()
    values[0], values[1], values[2] = storage, ports[EXTERNAL], ports[TARGETS]
    values[3], values[4] = total, ports[NULL_SPACE]
    values[5] = storage - start - (ports[EXTERNAL] + ports[TARGETS] + ports[NULL_SPACE] - total)
    return start


class EnergyMonitor:
    """The energy balance of one controller's closed loop (see the module's docstring), updated after each step."""

    def __init__(self, controller: WholeBodyController, params: EnergyParams | None = None):
        self.controller = controller
        self.params = params or EnergyParams()
        self.values = np.zeros(len(ENERGY))  # the logged channels (ENERGY order), as of the last sample
        self.reset()

    def reset(self) -> None:
        """Nothing stored or spent yet: the next sample is the balance's start (call after the subtasks change)."""
        n = len(self.controller.subtasks)
        self._works = np.zeros(N_PORTS + n)
        self._step = np.zeros(N_PORTS + n)  # the last plant step's works (a sample is taken before it)
        self._no_torques = np.zeros((0, N_CONTROLLED))
        self._previous_positions = np.zeros((2, 3))
        self._previous_rotations = np.zeros((2, 3, 3))
        self._started = False  # a sample has been taken since the reset
        self._next = 0.0
        self._start = 0.0  # S at the first sample
        self._potentials = np.zeros(n)  # each subtask's V_s at the last sample (0 while off)
        self._enabled = np.zeros(n, dtype=bool)
        self._potentials_now, self._enabled_now = np.zeros(n), np.zeros(n, dtype=bool)
        self._ports = np.zeros(N_PORTS)  # the ports' energies at the last sample
        self._sampled = (0.0, 0.0, 0.0)  # the last sample's time, kinetic energy and springs' energy
        self._sampled_works = np.zeros(n)  # each subtask's work up to the last sample
        self._dissipated = np.zeros(n)
        self.values[:] = 0.0

    def cycle(
        self,
        time: float,
        desired_positions: np.ndarray,
        desired_rotations: np.ndarray,
        qvel_after: np.ndarray,
        dt: float,
        sound: bool = True,
    ) -> None:
        """After a plant step at the controller's last command (``sound``: a finite one; a fault's safe command is
        left to the residual): this cycle's works, then a sample if one is due (at the state the command was
        computed from: with the works before this plant step's)."""
        c = self.controller
        ctx, p = c.context, c.cartesian
        terms = ctx.terms
        if not self._started:
            self._previous_positions[:], self._previous_rotations[:] = desired_positions, desired_rotations
        springs = cycle_work(
            self._works,
            self._step,
            terms.tcp_positions,
            terms.tcp_rotations,
            desired_positions,
            desired_rotations,
            self._previous_positions,
            self._previous_rotations,
            p.translational_stiffness_n_per_m,
            p.rotational_stiffness_nm_per_rad,
            p.max_extension_m,
            c.subtask_torques if sound else self._no_torques,
            c.top_priority,
            terms.jacobian,
            c.projected_null_torque,
            c.damping_wrench,
            c.admittance.damping,
            ctx.base_velocity,
            c.base_velocity,
            terms.velocity,
            qvel_after,
            c.coords.velocity_index,
            dt,
        )
        if time >= self._next:
            self._sample(time - dt, springs)
            self._next = time + self.params.period_s - 0.5 * dt

    def add_external(self, work: float, on_base: float) -> None:
        """The external wrenches' work over the last step (justin_viser.external.work), after ``cycle``: in all, and
        of it on the base's coordinates (which the base's servo takes up instead of the admittance, Assumption 1)."""
        self._works[EXTERNAL] += work - on_base
        self._works[ON_BASE] += on_base

    @contextmanager
    def change(self, task: Subtask | None = None) -> Iterator[None]:
        """Around a change the user makes to ``task`` (switched, a new target) or, for None, to the main task's
        stiffness: the jump of its energy at the last cycle's state is counted as put in by the targets."""
        before = self._energy_of(task) if self._started else 0.0
        yield
        if not self._started:
            return
        jump = self._energy_of(task) - before
        self._works[TARGETS] += jump
        if task is not None:
            i = self.controller.subtasks.index(task)
            self._potentials[i] += jump
            self._enabled[i] = task.enabled

    def _energy_of(self, task: Subtask | None) -> float:
        """The energy ``task`` stores at the last cycle's state, or (None) the springs of eq. (4) there."""
        ctx, p = self.controller.context, self.controller.cartesian
        if task is not None:
            return task.energy(ctx) if task.enabled else 0.0
        return spring_potentials(
            ctx.terms.tcp_positions,
            ctx.terms.tcp_rotations,
            self._previous_positions,
            self._previous_rotations,
            p.translational_stiffness_n_per_m,
            p.rotational_stiffness_nm_per_rad,
            p.max_extension_m,
        )

    def _sample(self, time: float, springs: float) -> None:
        """S at the last cycle's state, the subtasks' potentials evaluated, and the books settled (settle)."""
        c = self.controller
        ctx = c.context
        for i, task in enumerate(c.subtasks):
            self._enabled_now[i] = task.enabled
            self._potentials_now[i] = task.energy(ctx) if task.enabled else 0.0
        kinetic = kinetic_energy(ctx.base_velocity, ctx.base_mass, ctx.terms.velocity, ctx.terms.inertia_upper)
        self._start = settle(
            self._works,
            self._step,
            self._potentials_now,
            self._enabled_now,
            self._potentials,
            self._enabled,
            self._sampled_works,
            self._dissipated,
            self._ports,
            self.values,
            kinetic + springs,
            self._start,
            self._started,
        )
        self._started = True
        self._sampled = (time, kinetic, springs)

    @property
    def balance(self) -> EnergyBalance | None:
        """The balance at the last sample (None before the first)."""
        if not self._started:
            return None
        time, kinetic, springs = self._sampled
        w, dissipated = self._ports, self._dissipated
        names = [task.name for task in self.controller.subtasks]
        storage, _, _, _, _, residual = self.values.tolist()
        return EnergyBalance(
            time,
            storage,
            kinetic,
            springs,
            dict(zip(names, self._potentials.tolist())),
            float(w[EXTERNAL]),
            float(w[ON_BASE]),
            float(w[TARGETS]),
            float(w[NULL_SPACE]),
            {"main task": float(w[MAIN_DAMPING]), "admittance": float(w[ADMITTANCE_DAMPING])}
            | dict(zip(names, dissipated.tolist())),
            residual,
        )
