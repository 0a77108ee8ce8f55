"""Null-space damping, eq. (20): tau_q,d = -D_q,d qdot."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...compiled import kernel
from ..coordinates import N_ARM, N_BASE, N_TORSO
from .base import CycleContext, InPlaceSubtask


@dataclass
class NullSpaceDampingParams:
    """Diagonal D_q,d of eq. (20)."""

    torso_nms: float = 15.0
    arm_nms: float = 2.0


@kernel
def damping_torque(velocity: np.ndarray, torso_nms: float, arm_nms: float, tau: np.ndarray) -> None:
    """tau_q,d of eq. (20) on the 20 controlled coordinates, written into ``tau`` (none on the base: its admittance
    damps it)."""
    tau[:N_BASE] = 0.0
    tau[N_BASE : N_BASE + N_TORSO] = -torso_nms * velocity[N_BASE : N_BASE + N_TORSO]
    tau[N_BASE + N_TORSO : N_BASE + N_TORSO + 2 * N_ARM] = -arm_nms * velocity[N_BASE + N_TORSO :]


class NullSpaceDamping(InPlaceSubtask):
    """Dissipates the upper body's null-space motion so no oscillation builds up."""

    name = "damping"

    def __init__(self, params: NullSpaceDampingParams | None = None):
        super().__init__()
        self.params = params or NullSpaceDampingParams()

    def write_torque(self, ctx: CycleContext, out: np.ndarray) -> None:
        damping_torque(ctx.terms.velocity, self.params.torso_nms, self.params.arm_nms, out)
