"""What every subtask is: a torque (tau_b, tau_q) on the 20 controlled coordinates, switchable, with a norm."""

from __future__ import annotations

import abc
import enum
from dataclasses import dataclass, field

import numpy as np

from ...compiled import kernel
from ...robot import Robot
from ..coordinates import N_CONTROLLED, Coordinates
from ..model_terms import ModelEvaluator, ModelTerms


@dataclass
class CycleContext:
    """What a subtask may read in one control cycle."""

    robot: Robot
    coords: Coordinates
    terms: ModelTerms
    evaluator: ModelEvaluator  # frame placements and Jacobians of this cycle's configuration
    inertia_inverse: np.ndarray  # M^-1 (20 x 20), Assumption 2
    base_pose: np.ndarray  # X_odo: (x, y, theta) in the world
    base_mass: np.ndarray  # M_b of eq. (2)
    dt: float
    base_velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))  # v^d, the admittance's state
    leg_lengths: np.ndarray = field(default_factory=lambda: np.zeros(4))  # lambda (m)
    obstacle_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))  # X_obs (world)


@kernel
def paper_norm(tau: np.ndarray) -> float:
    """The paper's footnote-4 norm, 1e-3/(Nm)^2 tau^T tau, forces taken times 1 m (so numerically the same)."""
    return 1e-3 * (tau @ tau)


class Level(enum.Enum):
    """Where a subtask's torque enters eq. (21)."""

    TOP = "top"  # added beside the main task, unprojected (collision avoidance level I, eq. 21)
    NULL = "null"  # summed into tau_null (eqs. 22-23) and projected by N(J) (eq. 24)

    @property
    def numeral(self) -> str:
        """The paper's name of the level, "I" or "II": the suffix of a family that exists at both."""
        return "I" if self is Level.TOP else "II"


class Subtask(abc.ABC):
    """A term of eq. (21)-(23), at ``level`` (``Level.TOP`` beside the main task, ``Level.NULL`` projected)."""

    name: str = "subtask"
    level: Level = Level.NULL
    stores_energy: bool = False  # its ``potential(ctx)`` is a potential energy over the configuration (J)

    def __init__(self) -> None:
        self.enabled = True

    @abc.abstractmethod
    def torque(self, ctx: CycleContext) -> np.ndarray:
        """This cycle's torque (tau_b, tau_q) over the 20 controlled coordinates: base (3), torso (3), arms (14)."""
        raise NotImplementedError

    def write_torque(self, ctx: CycleContext, out: np.ndarray) -> None:
        """This cycle's torque written into ``out`` (the controller's row for it): ``torque(ctx)``, copied."""
        out[:] = self.torque(ctx)

    def energy(self, ctx: CycleContext) -> float:
        """The energy its potential stores now (J; a term of the storage function S, docs/equations.md): the
        potential of eqs. (9)-(19) if it ``stores_energy``, else 0 (a damping, or a field over velocities)."""
        return self.potential(ctx) if self.stores_energy else 0.0

    def reset(self) -> None:
        """Forget any state (called on simulation reset); nothing by default."""


class InPlaceSubtask(Subtask):
    """A subtask whose kernel writes its torque into the controller's row (``write_torque``); ``torque`` returns a
    copy.  The built-in subtasks are such: a kernel that returns an array makes numba box it, which costs a Python
    call per cycle (docs/architecture.md, "Cost of a cycle")."""

    @abc.abstractmethod
    def write_torque(self, ctx: CycleContext, out: np.ndarray) -> None:
        raise NotImplementedError

    def torque(self, ctx: CycleContext) -> np.ndarray:
        out = np.zeros(N_CONTROLLED)
        self.write_torque(ctx, out)
        return out
