"""Platform collision avoidance, eq. (10): a repulsive field on the base pose from sensed obstacle points.

The base is the rectangle around its chassis and wheels (at the present leg extension).  Each
obstacle point X_obs closer than d_0 to it pulls a spring V = k/2 (d_0 - d)^2 (k shared among the
rays of one camera, so a wall is as stiff as a post).  The force and torque on X_odo follow
analytically; no damping is added, the admittance's D_b dissipates (as the paper says).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...robot import Robot
from ..coordinates import N_CONTROLLED
from .base import CycleContext, Subtask


@dataclass
class PlatformCollisionParams:
    """One level of eq. (10): activation distance d_0 (m) and stiffness k (N/m per camera)."""

    activation_distance_m: float = 0.30
    stiffness_n_per_m: float = 6000.0


PLATFORM_LEVEL_I = PlatformCollisionParams()
PLATFORM_LEVEL_II = PlatformCollisionParams(activation_distance_m=0.9, stiffness_n_per_m=300.0)


def footprint_half_extents(robot: Robot, leg_lengths: np.ndarray) -> np.ndarray:
    """Half length and half width (m) of the rectangle around chassis and wheels."""
    d = robot.design
    axes = np.abs(d.wheel_axes_xy(leg_lengths))
    return np.array([max(d.chassis_length_m / 2, axes[:, 0].max() + d.wheel_radius_m),
                     max(d.chassis_width_m / 2, axes[:, 1].max() + d.wheel_width_m)])


def rectangle_distances(points_base: np.ndarray, half: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance of each point (k x 2, base frame) to the rectangle, and its gradient w.r.t. the point."""
    outside = np.maximum(np.abs(points_base) - half, 0.0)
    d = np.linalg.norm(outside, axis=1)
    grad = np.sign(points_base) * outside / np.maximum(d, 1e-12)[:, None]
    return d, grad


class PlatformCollisionAvoidance(Subtask):
    """tau_b,ca of eq. (10) at one level ("top": tight and strong; "null": wide and weak)."""

    def __init__(self, robot: Robot, params: PlatformCollisionParams, level: str, rays_per_camera: int):
        super().__init__()
        self.robot, self.params, self.level = robot, params, level
        self.rays_per_camera = rays_per_camera
        self.name = "platform_collision_I" if level == "top" else "platform_collision_II"
        self.closest_m = np.inf

    def _geometry(self, ctx: CycleContext):
        x, y, theta = ctx.base_pose
        c, s = np.cos(theta), np.sin(theta)
        rel = ctx.obstacle_points[:, :2] - np.array([x, y])
        points = np.column_stack([c * rel[:, 0] + s * rel[:, 1], -s * rel[:, 0] + c * rel[:, 1]])
        d, grad = rectangle_distances(points, footprint_half_extents(self.robot, ctx.leg_lengths))
        return points, d, grad

    def potential(self, ctx: CycleContext) -> float:
        """V_b,ca(X_odo, X_obs) of eq. (10)."""
        p = self.params
        if not len(ctx.obstacle_points):
            return 0.0
        _, d, _ = self._geometry(ctx)
        gap = np.maximum(p.activation_distance_m - d, 0.0)
        return float(0.5 * p.stiffness_n_per_m / self.rays_per_camera * gap @ gap)

    def torque(self, ctx: CycleContext) -> np.ndarray:
        p = self.params
        tau = np.zeros(N_CONTROLLED)
        if not len(ctx.obstacle_points):
            self.closest_m = np.inf
            return tau
        points, d, grad = self._geometry(ctx)
        self.closest_m = float(d.min())
        magnitude = p.stiffness_n_per_m / self.rays_per_camera * np.maximum(p.activation_distance_m - d, 0.0)
        # d rises as the base moves away from a point: dd/d(base xy, base frame) = -grad; dd/dtheta = grad . (y, -x).
        tau[:2] = -(magnitude[:, None] * grad).sum(axis=0)
        tau[2] = float(magnitude @ (grad[:, 0] * points[:, 1] - grad[:, 1] * points[:, 0]))
        return tau
