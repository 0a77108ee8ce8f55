"""Mechanical end stops, eq. (17): progressive unilateral springs near every controlled joint's limits."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...robot import Robot
from ..coordinates import N_BASE, N_CONTROLLED, Coordinates
from .base import CycleContext, Subtask


@dataclass
class EndStopParams:
    """Zone width before each limit and the spring's torque at the limit itself."""

    zone_rad: float = 0.25  # the spring starts this far inside the limit
    torque_at_limit_nm: float = 60.0


def end_stop_potential(q: np.ndarray, lower: np.ndarray, upper: np.ndarray, p: EndStopParams) -> float:
    """V_q,lim of eq. (17): sum over joints of k s^3 / 3, s the depth into the zone, k = tau_limit / zone^2."""
    k = p.torque_at_limit_nm / p.zone_rad ** 2
    s_low = np.maximum(0.0, lower + p.zone_rad - q)
    s_up = np.maximum(0.0, q - (upper - p.zone_rad))
    return float(k / 3.0 * (s_low ** 3 + s_up ** 3).sum())


def end_stop_torque(q: np.ndarray, lower: np.ndarray, upper: np.ndarray, p: EndStopParams) -> np.ndarray:
    """-dV/dq of eq. (17): zero and flat at the zone's edge, growing quadratically to tau_limit at the stop."""
    k = p.torque_at_limit_nm / p.zone_rad ** 2
    s_low = np.maximum(0.0, lower + p.zone_rad - q)
    s_up = np.maximum(0.0, q - (upper - p.zone_rad))
    return k * (s_low ** 2 - s_up ** 2)


class EndStops(Subtask):
    """tau_q,lim on torso 1-3, the coupled torso 4 (through q4 = -(q2 + q3)) and both arms."""

    name = "end_stops"

    def __init__(self, robot: Robot, coords: Coordinates, params: EndStopParams | None = None):
        super().__init__()
        self.params = params or EndStopParams()
        model = robot.pin_model
        # Every limited joint the controller moves, as rows of a map from the 17 upper coordinates.
        rows = [coords.upper_selection[d] for d in coords.upper_dofs]
        self.joint_map = np.array(rows)  # 18 x 17 (torso 1-4, arms)
        self.lower = model.lowerPositionLimit[coords.upper_dofs]
        self.upper = model.upperPositionLimit[coords.upper_dofs]
        self.qpos = coords.upper_dofs

    def potential(self, ctx: CycleContext) -> float:
        """V_q,lim at this cycle's configuration."""
        return end_stop_potential(ctx.terms.q[self.qpos], self.lower, self.upper, self.params)

    def torque(self, ctx: CycleContext) -> np.ndarray:
        tau = np.zeros(N_CONTROLLED)
        joint_tau = end_stop_torque(ctx.terms.q[self.qpos], self.lower, self.upper, self.params)
        tau[N_BASE:] = self.joint_map.T @ joint_tau
        return tau
