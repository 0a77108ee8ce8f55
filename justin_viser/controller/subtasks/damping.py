"""Null-space damping, eq. (20): tau_q,d = -D_q,d qdot."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..coordinates import ARMS, N_CONTROLLED, TORSO
from .base import CycleContext, Subtask


@dataclass
class NullSpaceDampingParams:
    """Diagonal D_q,d of eq. (20)."""

    torso_nms: float = 15.0
    arm_nms: float = 2.0


class NullSpaceDamping(Subtask):
    """Dissipates the upper body's null-space motion so no oscillation builds up."""

    name = "damping"

    def __init__(self, params: NullSpaceDampingParams | None = None):
        super().__init__()
        self.params = params or NullSpaceDampingParams()

    def torque(self, ctx: CycleContext) -> np.ndarray:
        tau = np.zeros(N_CONTROLLED)
        v = ctx.terms.velocity
        tau[TORSO] = -self.params.torso_nms * v[TORSO]
        tau[ARMS] = -self.params.arm_nms * v[ARMS]
        return tau
