"""Simulated time-of-flight cameras on the four sides of the base (the paper's Sec. III-B.2).

Each camera is a horizontal fan of rays from the middle of one side of the chassis, cast with
MuJoCo against the obstacle geoms only, within a limited range; a hit is an obstacle point X_obs.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from ..compiled import kernel
from ..robot import Robot
from ..robot.mjcf import OBSTACLE_GROUP


@dataclass
class TimeOfFlightParams:
    """Fan geometry, range and rate of the four cameras."""

    rays_per_camera: int = 15
    field_of_view_rad: float = 1.6
    range_m: float = 2.0
    height_m: float = 0.25  # above the floor
    period_s: float = 0.01  # a scan every 10 ms


class TimeOfFlight:
    """Four ray fans fixed to base_link: front, left, rear, right."""

    def __init__(self, robot: Robot, params: TimeOfFlightParams | None = None):
        self.params = p = params or TimeOfFlightParams()
        d = robot.design
        self.base = mujoco.mj_name2id(robot.mj_model, mujoco.mjtObj.mjOBJ_BODY, "base_link")
        z = p.height_m - robot.mj_model.body_pos[self.base][2]
        hx, hy = d.chassis_length_m / 2, d.chassis_width_m / 2
        self.origins = np.array([[hx, 0, z], [0, hy, z], [-hx, 0, z], [0, -hy, z]])  # in base_link
        headings = np.array([0.0, np.pi / 2, np.pi, -np.pi / 2])
        offsets = np.linspace(-p.field_of_view_rad / 2, p.field_of_view_rad / 2, p.rays_per_camera)
        angles = headings[:, None] + offsets[None, :]
        self.directions = np.stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)], axis=-1)  # 4 x n x 3
        self.groups = np.zeros(6, dtype=np.uint8)
        self.groups[OBSTACLE_GROUP] = 1
        n = p.rays_per_camera
        self._geom = np.zeros(n, dtype=np.int32)
        self._dist = np.zeros((len(self.origins), n))  # per camera and ray; -1 for a miss, as mj_multiRay says
        self.points = np.zeros((0, 3))
        self.rays_world = np.zeros((0, 2, 3))  # start and end of every ray (for drawing)

    def scan(self, model: mujoco.MjModel, data: mujoco.MjData, anything_placed: bool = True) -> np.ndarray:
        """Obstacle points (k x 3, world) seen now; also keeps every ray for display.  With nothing placed no ray
        can hit, and none is cast."""
        starts, world = camera_fans(self.origins, self.directions, data.xmat[self.base], data.xpos[self.base])
        self._dist[:] = -1.0
        if anything_placed:
            for start, fan, dist in zip(starts, world, self._dist):
                mujoco.mj_multiRay(
                    model,
                    data,
                    start,
                    fan.reshape(-1),
                    self.groups,
                    1,
                    self.base,
                    self._geom,
                    dist,
                    None,
                    len(fan),
                    self.params.range_m,
                )
        self.points, self.rays_world = ray_ends(starts, world, self._dist, self.params.range_m)
        return self.points


@kernel
def camera_fans(
    origins: np.ndarray, directions: np.ndarray, rotation: np.ndarray, position: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Each camera's origin (cameras x 3) and its rays' unit directions (cameras x rays x 3) in the world, from
    their fixed values in base_link and base_link's pose (rotation as MuJoCo's row-major 9, position)."""
    starts = np.empty(origins.shape)
    world = np.empty(directions.shape)
    for c in range(directions.shape[0]):
        for j in range(3):  # R x, written out: numpy's 3 x 3 products go through BLAS, dearer than the sums
            starts[c, j] = position[j] + sum_row(rotation, j, origins[c])
            for i in range(directions.shape[1]):
                world[c, i, j] = sum_row(rotation, j, directions[c, i])
    return starts, world


@kernel
def sum_row(rotation: np.ndarray, row: int, vector: np.ndarray) -> float:
    """Row ``row`` of a row-major 3 x 3 rotation (MuJoCo's xmat, 9) times ``vector``."""
    return rotation[3 * row] * vector[0] + rotation[3 * row + 1] * vector[1] + rotation[3 * row + 2] * vector[2]


@kernel
def ray_ends(
    starts: np.ndarray, world: np.ndarray, distances: np.ndarray, range_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """The points hit within range (k x 3) and every ray as (start, end) (cameras * rays x 2 x 3), a missed ray
    drawn at full range; ``distances`` as mj_multiRay gives them (-1 for a miss)."""
    cameras, rays = distances.shape
    seen = (distances >= 0.0) & (distances <= range_m)
    points = np.empty((int(seen.sum()), 3))
    segments = np.empty((cameras * rays, 2, 3))
    k = 0
    for c in range(cameras):
        for i in range(rays):
            length = distances[c, i] if seen[c, i] else range_m
            for j in range(3):
                segments[c * rays + i, 0, j] = starts[c, j]
                segments[c * rays + i, 1, j] = starts[c, j] + world[c, i, j] * length
            if seen[c, i]:
                points[k] = segments[c * rays + i, 1]
                k += 1
    return points, segments
