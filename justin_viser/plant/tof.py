"""Simulated time-of-flight cameras on the four sides of the base (the paper's Sec. III-B.2).

Each camera is a horizontal fan of rays from the middle of one side of the chassis, cast with
MuJoCo against the obstacle geoms only, within a limited range; a hit is an obstacle point X_obs.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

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
        rot, pos = data.xmat[self.base].reshape(3, 3), data.xpos[self.base]
        starts = self.origins @ rot.T + pos  # 4 x 3
        world = self.directions @ rot.T  # 4 x n x 3, unit directions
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
        seen = (self._dist >= 0.0) & (self._dist <= self.params.range_m)
        length = np.where(seen, self._dist, self.params.range_m)
        ends = starts[:, None, :] + world * length[..., None]
        self.points = ends[seen]
        self.rays_world = np.stack((np.broadcast_to(starts[:, None, :], ends.shape), ends), axis=2).reshape(-1, 2, 3)
        return self.points
