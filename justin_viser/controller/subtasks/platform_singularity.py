"""Dynamic singularity avoidance for the platform, eqs. (14)-(16), after the paper's [28].

The instantaneous centre of rotation (ICR) of the base twist v = (vx, vy, w) is
z = G(v) = (-vy / w, vx / w) in the base frame (eq. 15).  When it reaches a wheel's steering axis
a_i, that wheel's contact velocity vanishes and its heading, hence its steering rate, is
undefined.  The distance rho_i = |z - a_i| = |v_i| / |w| (v_i the wheel's contact velocity) is kept
above r_0 by V = s(w) sum_i k/2 (r_0 - rho_i)^2, where s(w) = w^2 / (w^2 + w_0^2) lets the field
fade as the rotation (and with it the ICR's meaning) vanishes.  The avoidance acceleration is
dv/dt = -(dV/dv)^T (eq. 14), applied through the admittance as tau_b,sa = M_b dv/dt (eq. 16).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...robot import Robot
from ..coordinates import N_CONTROLLED
from .base import CycleContext, Subtask


@dataclass
class PlatformSingularityParams:
    """Radius r_0 around each steering axis, gain k, and the fading rate w_0."""

    radius_m: float = 0.35
    gain: float = 30.0  # k: (m/s^2) of avoidance per (m of ICR intrusion) per (s of 1/|w|)
    fade_rate_radps: float = 0.05
    speed_floor_mps: float = 1e-3  # smooths |v_i| at the singularity itself
    rate_floor_radps: float = 1e-4  # smooths |w| where the base does not turn


def icr_potential_and_gradient(v: np.ndarray, axes_xy: np.ndarray, p: PlatformSingularityParams) -> tuple[float, np.ndarray]:
    """V_b,sa of eqs. (14)-(15) at twist ``v`` and its gradient dV/dv (3)."""
    vx, vy, w = v
    fade = w * w / (w * w + p.fade_rate_radps ** 2)
    dfade = 2.0 * w * p.fade_rate_radps ** 2 / (w * w + p.fade_rate_radps ** 2) ** 2
    w_abs = math.sqrt(w * w + p.rate_floor_radps ** 2)
    ax, ay = axes_xy[:, 0], axes_xy[:, 1]
    ux, uy = vx - w * ay, vy + w * ax  # contact velocities of the wheels
    n = np.sqrt(ux * ux + uy * uy + p.speed_floor_mps ** 2)
    intrusion = np.maximum(p.radius_m - n / w_abs, 0.0)
    if not intrusion.any():
        return 0.0, np.zeros(3)
    total = 0.5 * p.gain * float(intrusion @ intrusion)
    scale = -p.gain * intrusion / (n * w_abs)  # -k (r0 - rho_i) * d rho_i / d (.) factors
    grad = np.array([scale @ ux, scale @ uy, scale @ (uy * ax - ux * ay) + p.gain * float(intrusion @ n) * w / w_abs ** 3])
    return fade * total, fade * grad + np.array([0.0, 0.0, dfade * total])


class PlatformSingularityAvoidance(Subtask):
    """tau_b,sa of eq. (16): keeps the ICR of the commanded base twist off the steering axes."""

    name = "platform_singularity"

    def __init__(self, robot: Robot, params: PlatformSingularityParams | None = None):
        super().__init__()
        self.design = robot.design
        self.params = params or PlatformSingularityParams()

    def potential(self, ctx: CycleContext) -> float:
        """V_b,sa at the admittance's present twist."""
        axes = self.design.wheel_axes_xy(ctx.leg_lengths)
        return icr_potential_and_gradient(ctx.base_velocity, axes, self.params)[0]

    def torque(self, ctx: CycleContext) -> np.ndarray:
        axes = self.design.wheel_axes_xy(ctx.leg_lengths)
        _, grad = icr_potential_and_gradient(ctx.base_velocity, axes, self.params)
        tau = np.zeros(N_CONTROLLED)
        tau[:3] = ctx.base_mass * -grad  # eq. (16) with eq. (14)
        return tau
