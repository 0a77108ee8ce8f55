"""Dynamic singularity avoidance for the platform, eqs. (14)-(16), after the paper's [28].

The instantaneous centre of rotation (ICR) of the base twist v = (vx, vy, w) is
z = G(v) = (-vy / w, vx / w) in the base frame (eq. 15).  When it reaches a wheel's steering axis
a_i, that wheel's contact velocity v_i vanishes and its heading, hence its steering rate, is
undefined.  The ICR lies within r_0 of a_i exactly when |v_i| < r_0 |w| (|z - a_i| = |v_i| / |w|),
so the potential V = sum_i k/2 (r_0 |w| - |v_i|)^2 over the wheels where that holds keeps the ICR
at least r_0 from every steering axis; written in v it has a bounded gradient, and vanishes by
itself for pure translations (ICR at infinity).  The avoidance acceleration is
dv/dt = -(dV/dv)^T (eq. 14), applied through the admittance as tau_b,sa = M_b dv/dt (eq. 16).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...compiled import kernel
from ...plant.platform import wheel_contact_velocities
from ...robot import Robot
from ...robot.base_design import wheel_axes
from .base import CycleContext, InPlaceSubtask


@dataclass
class PlatformSingularityParams:
    """Radius r_0 kept between the ICR and each steering axis, and the gain k."""

    radius_m: float = 0.35
    gain_per_s: float = 400.0  # k: avoidance acceleration (m/s^2) per (m/s) of intrusion
    speed_floor_mps: float = 1e-3  # smooths |v_i| at the singularity itself


def icr_potential_and_gradient(
    v: np.ndarray, axes_xy: np.ndarray, p: PlatformSingularityParams
) -> tuple[float, np.ndarray]:
    """icr_field with the radius, gain and speed floor of ``p``."""
    return icr_field(v, axes_xy, p.radius_m, p.gain_per_s, p.speed_floor_mps)


@kernel
def icr_field(
    v: np.ndarray, axes_xy: np.ndarray, radius_m: float, gain_per_s: float, speed_floor_mps: float
) -> tuple[float, np.ndarray]:
    """V_b,sa of eqs. (14)-(15) at twist ``v`` and its gradient dV/dv (3)."""
    w = v[2]
    floor2 = speed_floor_mps**2
    smooth_w = math.sqrt(w * w + floor2)
    reach, d_reach = radius_m * smooth_w, radius_m * w / smooth_w  # r_0 |w|, smoothed, and its slope in w
    total, grad = 0.0, np.zeros(3)
    if reach <= speed_floor_mps:  # no wheel's |v_i| (never below the floor) can be smaller: nothing to avoid
        return total, grad
    contact = wheel_contact_velocities(v, axes_xy)
    for i in range(axes_xy.shape[0]):
        ux, uy, ax, ay = contact[i, 0], contact[i, 1], axes_xy[i, 0], axes_xy[i, 1]
        n = math.sqrt(ux * ux + uy * uy + floor2)
        intrusion = reach - n
        if intrusion <= 0.0:
            continue
        total += 0.5 * gain_per_s * intrusion * intrusion
        k = gain_per_s * intrusion
        grad[0] -= k * ux / n
        grad[1] -= k * uy / n
        grad[2] += k * (d_reach - (uy * ax - ux * ay) / n)
    return total, grad


@kernel
def platform_singularity_torque(
    v: np.ndarray,
    leg_roots: np.ndarray,
    leg_directions: np.ndarray,
    leg_lengths: np.ndarray,
    base_mass: np.ndarray,
    radius_m: float,
    gain_per_s: float,
    speed_floor_mps: float,
    tau: np.ndarray,
) -> None:
    """tau_b,sa of eq. (16) with eq. (14), written into ``tau``: M_b times the avoidance acceleration -dV/dv, on the
    20 coordinates, the steering axes where the legs' extension puts them."""
    axes_xy = wheel_axes(leg_roots, leg_directions, leg_lengths)
    _, grad = icr_field(v, axes_xy, radius_m, gain_per_s, speed_floor_mps)
    tau[:] = 0.0
    tau[:3] = -base_mass * grad


class PlatformSingularityAvoidance(InPlaceSubtask):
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

    def write_torque(self, ctx: CycleContext, out: np.ndarray) -> None:
        p = self.params
        w = float(ctx.base_velocity[2])
        if p.radius_m * math.sqrt(w * w + p.speed_floor_mps**2) <= p.speed_floor_mps:  # as in icr_field: no field
            out[:] = 0.0
            return
        platform_singularity_torque(
            ctx.base_velocity,
            self.design.leg_roots,
            self.design.leg_directions,
            ctx.leg_lengths,
            ctx.base_mass,
            p.radius_m,
            p.gain_per_s,
            p.speed_floor_mps,
            out,
        )
