"""Mechanical end stops, eq. (17): progressive unilateral springs near every controlled joint's limits.

Two instances, as for collision avoidance: the paper's wide spring in the null space (level II),
and a narrow, strong, damped one beside the main task (level I) that stands in for the real
robot's mechanical stops, which the simulation's hard joint limits would only meet with impact.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...compiled import kernel
from ...robot import Robot
from ..coordinates import N_BASE, Coordinates
from .base import CycleContext, InPlaceSubtask, Level


@dataclass
class EndStopParams:
    """Zone width before each limit, the spring's torque at the limit itself, and its damping ratio."""

    zone_rad: float = 0.25  # the spring starts this far inside the limit
    torque_at_limit_nm: float = 60.0
    damping_ratio: float = 0.0


END_STOPS_I = EndStopParams(zone_rad=0.09, torque_at_limit_nm=150.0, damping_ratio=1.0)
END_STOPS_II = EndStopParams()


@kernel
def _depths(q: np.ndarray, lower: np.ndarray, upper: np.ndarray, zone: float) -> tuple[np.ndarray, np.ndarray]:
    return np.maximum(0.0, lower + zone - q), np.maximum(0.0, q - (upper - zone))


@kernel
def end_stop_potential(
    q: np.ndarray, lower: np.ndarray, upper: np.ndarray, zone_rad: float, torque_at_limit_nm: float
) -> float:
    """V_q,lim of eq. (17): sum over joints of k s^3 / 3, s the depth into the zone, k = tau_limit / zone^2."""
    s_low, s_up = _depths(q, lower, upper, zone_rad)
    return torque_at_limit_nm / zone_rad**2 / 3.0 * (s_low**3 + s_up**3).sum()


@kernel
def end_stop_torque(
    q: np.ndarray, lower: np.ndarray, upper: np.ndarray, zone_rad: float, torque_at_limit_nm: float
) -> np.ndarray:
    """-dV/dq of eq. (17): zero and flat at the zone's edge, growing quadratically to tau_limit at the stop."""
    s_low, s_up = _depths(q, lower, upper, zone_rad)
    return torque_at_limit_nm / zone_rad**2 * (s_low**2 - s_up**2)


@kernel
def end_stops_torque(
    q_model: np.ndarray,
    qpos: np.ndarray,
    velocity: np.ndarray,
    inertia_inverse: np.ndarray,
    joint_map: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    zone_rad: float,
    torque_at_limit_nm: float,
    damping_ratio: float,
    tau: np.ndarray,
) -> None:
    """tau_q,lim of eq. (17) on the 20 controlled coordinates, written into ``tau``, for the limited joints at
    ``qpos`` of the model's q, mapped from the 17 upper coordinates by joint_map (k x 17); damped (damping_ratio > 0)
    by a 1-D double diagonalization per active joint: m_j = (e_j M^-1 e_j^T)^-1, D = 2 zeta sqrt(m_j V'')."""
    tau[:] = 0.0
    q = q_model[qpos]
    joint_tau = end_stop_torque(q, lower, upper, zone_rad, torque_at_limit_nm)
    if not joint_tau.any():
        return
    if damping_ratio > 0.0:
        s_low, s_up = _depths(q, lower, upper, zone_rad)
        rates = joint_map @ velocity[N_BASE:]
        minv = np.ascontiguousarray(inertia_inverse[N_BASE:, N_BASE:])
        for j in range(q.size):
            if joint_tau[j] != 0.0:
                row = joint_map[j]
                mass = 1.0 / (row @ minv @ row)
                curvature = 2.0 * torque_at_limit_nm / zone_rad**2 * (s_low[j] + s_up[j])
                joint_tau[j] -= 2.0 * damping_ratio * np.sqrt(mass * curvature) * rates[j]
    tau[N_BASE:] = joint_tau @ joint_map


class EndStops(InPlaceSubtask):
    """tau_q,lim on torso 1-3, the coupled torso 4 (through q4 = -(q2 + q3)) and both arms."""

    stores_energy = True

    def __init__(self, robot: Robot, coords: Coordinates, params: EndStopParams, level: Level):
        super().__init__()
        self.params, self.level = params, level
        self.name = f"end_stops_{level.numeral}"
        # Every limited joint the controller moves, as rows of a map from the 17 upper coordinates.
        self.joint_map = coords.upper_fold  # 18 x 17 (torso 1-4, arms)
        self.lower = robot.pin_model.lowerPositionLimit[coords.upper_dofs]
        self.upper = robot.pin_model.upperPositionLimit[coords.upper_dofs]
        self.qpos = coords.upper_dofs

    def potential(self, ctx: CycleContext) -> float:
        """V_q,lim at this cycle's configuration."""
        p = self.params
        return end_stop_potential(ctx.terms.q[self.qpos], self.lower, self.upper, p.zone_rad, p.torque_at_limit_nm)

    def write_torque(self, ctx: CycleContext, out: np.ndarray) -> None:
        p = self.params
        end_stops_torque(
            ctx.terms.q,
            self.qpos,
            ctx.terms.velocity,
            ctx.inertia_inverse,
            self.joint_map,
            self.lower,
            self.upper,
            p.zone_rad,
            p.torque_at_limit_nm,
            p.damping_ratio,
            out,
        )
