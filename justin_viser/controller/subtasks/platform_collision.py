"""Platform collision avoidance, eq. (10): a repulsive field on the base pose from sensed obstacle points.

The base is the rectangle around its chassis and wheels (at the present leg extension).  Each
obstacle point X_obs closer than d_0 to it pulls a spring V = k/2 (d_0 - d)^2 (k shared among the
rays of one camera, so a wall is as stiff as a post).  The force and torque on X_odo follow
analytically; no damping is added, the admittance's D_b dissipates (as the paper says).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...compiled import kernel
from ...robot import Robot
from .base import CycleContext, InPlaceSubtask, Level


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
    return footprint(
        d.wheel_axes_xy(leg_lengths), d.chassis_length_m, d.chassis_width_m, d.wheel_radius_m, d.wheel_width_m
    )


@kernel
def footprint(
    axes_xy: np.ndarray, chassis_length_m: float, chassis_width_m: float, wheel_radius_m: float, wheel_width_m: float
) -> np.ndarray:
    """Half extents of the rectangle around the chassis and the wheels on their steering axes."""
    axes = np.abs(axes_xy)
    return np.array(
        [
            max(chassis_length_m / 2, axes[:, 0].max() + wheel_radius_m),
            max(chassis_width_m / 2, axes[:, 1].max() + wheel_width_m),
        ]
    )


@kernel
def rectangle_distances(points_base: np.ndarray, half: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance of each point (k x 2, base frame) to the rectangle, and its gradient w.r.t. the point."""
    outside = np.maximum(np.abs(points_base) - half, 0.0)
    d = np.sqrt((outside * outside).sum(axis=1))
    grad = np.sign(points_base) * outside / np.expand_dims(np.maximum(d, 1e-12), 1)
    return d, grad


@kernel
def base_frame_points(points_world: np.ndarray, pose: np.ndarray) -> np.ndarray:
    """Obstacle points (k x 3, world) in the base frame's plane (k x 2)."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    out = np.empty((points_world.shape[0], 2))
    for i in range(points_world.shape[0]):
        x, y = points_world[i, 0] - pose[0], points_world[i, 1] - pose[1]
        out[i, 0], out[i, 1] = c * x + s * y, -s * x + c * y
    return out


@kernel
def platform_collision_torque(
    points_world: np.ndarray, pose: np.ndarray, half: np.ndarray, d0: float, k_per_ray: float, tau: np.ndarray
) -> float:
    """tau_b,ca of eq. (10) on the 20 coordinates, written into ``tau``; returns the closest point's distance (inf
    with none seen)."""
    tau[:] = 0.0
    if points_world.shape[0] == 0:
        return np.inf
    points = base_frame_points(points_world, pose)
    d, grad = rectangle_distances(points, half)
    magnitude = k_per_ray * np.maximum(d0 - d, 0.0)
    # d rises as the base moves away from a point: dd/d(base xy, base frame) = -grad; dd/dtheta = grad . (y, -x).
    tau[0] = -(magnitude * grad[:, 0]).sum()
    tau[1] = -(magnitude * grad[:, 1]).sum()
    tau[2] = magnitude @ (grad[:, 0] * points[:, 1] - grad[:, 1] * points[:, 0])
    return d.min()


class PlatformCollisionAvoidance(InPlaceSubtask):
    """tau_b,ca of eq. (10) at one level (Level.TOP: tight and strong; Level.NULL: wide and weak)."""

    stores_energy = True

    def __init__(self, robot: Robot, params: PlatformCollisionParams, level: Level, rays_per_camera: int):
        super().__init__()
        self.robot, self.params, self.level = robot, params, level
        self.rays_per_camera = rays_per_camera
        self.name = f"platform_collision_{level.numeral}"
        self.closest_m = np.inf

    def potential(self, ctx: CycleContext) -> float:
        """V_b,ca(X_odo, X_obs) of eq. (10)."""
        p = self.params
        if not len(ctx.obstacle_points):
            return 0.0
        points = base_frame_points(ctx.obstacle_points, ctx.base_pose)
        d, _ = rectangle_distances(points, footprint_half_extents(self.robot, ctx.leg_lengths))
        gap = np.maximum(p.activation_distance_m - d, 0.0)
        return float(0.5 * p.stiffness_n_per_m / self.rays_per_camera * gap @ gap)

    def write_torque(self, ctx: CycleContext, out: np.ndarray) -> None:
        p = self.params
        if not len(ctx.obstacle_points):  # nothing seen: no field (and no kernel call, the common case)
            self.closest_m = np.inf
            out[:] = 0.0
            return
        self.closest_m = platform_collision_torque(
            ctx.obstacle_points,
            ctx.base_pose,
            footprint_half_extents(self.robot, ctx.leg_lengths),
            p.activation_distance_m,
            p.stiffness_n_per_m / self.rays_per_camera,
            out,
        )
