"""Obstacles placed at run time: boxes and cylinders on the floor, in pre-allocated MuJoCo slots.

A compiled MuJoCo model cannot grow, so the description carries ``OBSTACLE_SLOTS`` parked mocap
bodies; adding an obstacle shapes, places, shows and enables one of them.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from .. import validation as check
from ..robot.mjcf import OBSTACLE_COLLISION, OBSTACLE_SLOTS

SHAPES = ("box", "cylinder")
MAX_SIZE_M = 5.0
_VISIBLE_RGBA = np.array([0.85, 0.45, 0.15, 1.0])


@dataclass
class Obstacle:
    """A placed obstacle: shape, size (box: lengths x, y, z; cylinder: radius, height) and centre (world, m)."""

    name: str
    shape: str
    size: np.ndarray
    position: np.ndarray
    slot: int


class Obstacles:
    """Add, move and remove obstacles in a plant's model and data."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData):
        self.model, self.data = model, data
        self._body = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"obstacle{k}") for k in range(OBSTACLE_SLOTS)]
        self._geom = [
            {s: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"obstacle{k}_{s}") for s in SHAPES}
            for k in range(OBSTACLE_SLOTS)
        ]
        self.placed: dict[str, Obstacle] = {}

    def geom(self, obstacle: Obstacle) -> int:
        """The MuJoCo geom that realizes an obstacle."""
        return self._geom[obstacle.slot][obstacle.shape]

    def _centre(self, shape: str, size: np.ndarray, position) -> np.ndarray:
        p = check.numbers("position", position, (2, 3))
        if p.shape[0] == 2:  # on the floor
            p = np.array([p[0], p[1], 0.5 * (size[2] if shape == "box" else size[1])])
        if np.linalg.norm(p) > check.MAX_POINT_M:
            raise ValueError(f"position {p} is more than {check.MAX_POINT_M:.0f} m away")
        return p

    def add(self, name: str, shape: str, size, position) -> Obstacle:
        """Place a new obstacle; ``position`` is its centre, or (x, y) to stand it on the floor."""
        if not isinstance(name, str) or not name:
            raise ValueError("an obstacle needs a non-empty name")
        if name in self.placed:
            raise ValueError(f"an obstacle named {name!r} exists already")
        if shape not in SHAPES:
            raise ValueError(f"shape must be one of {SHAPES}, got {shape!r}")
        size = check.numbers("size", size, (3,) if shape == "box" else (2,))
        if np.any(size <= 0.0) or np.any(size > MAX_SIZE_M):
            raise ValueError(f"sizes must be within (0, {MAX_SIZE_M:.0f}] m, got {size}")
        centre = self._centre(shape, size, position)
        free = sorted(set(range(OBSTACLE_SLOTS)) - {o.slot for o in self.placed.values()})
        if not free:
            raise ValueError(f"at most {OBSTACLE_SLOTS} obstacles at a time")
        obstacle = Obstacle(name, shape, size, centre, free[0])
        m, g = self.model, self.geom(obstacle)
        half = 0.5 * size if shape == "box" else np.array([size[0], 0.5 * size[1], 0.0])
        m.geom_size[g] = half
        extent = half if shape == "box" else np.array([half[0], half[0], half[1]])
        m.geom_aabb[g] = np.concatenate([np.zeros(3), extent])
        m.geom_rbound[g] = float(np.linalg.norm(extent))
        m.geom_contype[g] = int(OBSTACLE_COLLISION["contype"])
        m.geom_conaffinity[g] = int(OBSTACLE_COLLISION["conaffinity"])
        m.geom_rgba[g] = _VISIBLE_RGBA
        # The compiler summarized the (then disabled, small) geoms per body; the collision filter and
        # the body's bounding-volume tree read those summaries, so they follow the new shape too.
        body = self._body[obstacle.slot]
        m.body_contype[body] = m.geom_contype[g]
        m.body_conaffinity[body] = m.geom_conaffinity[g]
        nodes = slice(m.body_bvhadr[body], m.body_bvhadr[body] + m.body_bvhnum[body])
        m.bvh_aabb[nodes] = np.concatenate([np.zeros(3), extent])
        self.placed[name] = obstacle
        self._place(obstacle)
        return obstacle

    def contacts(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Where the robot touches a placed obstacle now: each contact's point and the force on the robot (world, N),
        from MuJoCo's last step."""
        geoms = {self.geom(o) for o in self.placed.values()}
        out = []
        wrench = np.zeros(6)
        for i in range(self.data.ncon):
            contact = self.data.contact[i]
            if contact.geom1 in geoms or contact.geom2 in geoms:
                mujoco.mj_contactForce(self.model, self.data, i, wrench)  # in the contact frame, on geom2
                force = contact.frame.reshape(3, 3).T @ wrench[:3]
                out.append((contact.pos.copy(), force if contact.geom1 in geoms else -force))
        return out

    def move(self, name: str, position) -> Obstacle:
        """Move an obstacle's centre (or stand it on the floor at (x, y))."""
        obstacle = self._get(name)
        obstacle.position = self._centre(obstacle.shape, obstacle.size, position)
        self._place(obstacle)
        return obstacle

    def remove(self, name: str) -> None:
        """Take an obstacle away (its slot is parked and disabled again)."""
        obstacle = self._get(name)
        g = self.geom(obstacle)
        self.model.geom_contype[g] = self.model.geom_conaffinity[g] = 0
        body = self._body[obstacle.slot]
        self.model.body_contype[body] = self.model.body_conaffinity[body] = 0
        self.model.geom_rgba[g, 3] = 0.0
        self.data.mocap_pos[self.model.body_mocapid[self._body[obstacle.slot]]] = (obstacle.slot, 0.0, -10.0)
        del self.placed[name]

    def clear(self) -> None:
        """Remove every obstacle."""
        for name in list(self.placed):
            self.remove(name)

    def _get(self, name: str) -> Obstacle:
        if name not in self.placed:
            raise ValueError(f"no obstacle named {name!r}; have {sorted(self.placed)}")
        return self.placed[name]

    def _place(self, obstacle: Obstacle) -> None:
        self.data.mocap_pos[self.model.body_mocapid[self._body[obstacle.slot]]] = obstacle.position
