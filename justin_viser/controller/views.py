"""What the subtasks are doing, for the app's overlays and for scripts: the pairs eq. (9) pushes apart, the ICR of
eq. (15), each joint within the end-stop zones of eq. (17), each arm's manipulability of eq. (11)."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .subtasks.arm_singularity import arm_blocks, arm_manipulability
from .subtasks.base import Level, Subtask
from .subtasks.end_stops import EndStops
from .subtasks.self_collision import SelfCollisionAvoidance


class CollisionPair(NamedTuple):
    """A pair of links within the activation distance of a self-collision level (eq. 9)."""

    links: tuple[str, str]
    points: np.ndarray  # the witness points on the two hulls (2 x 3, world): the line the springs push along
    distance_m: float
    level: Level  # TOP within level I's activation distance, else NULL (level II only)
    force_n: float  # the springs' repulsive force, both levels: sum of k (d_0 - d)


def collision_pairs(subtasks: list[Subtask]) -> list[CollisionPair]:
    """Every pair an enabled self-collision level pushes apart now."""
    levels = [t for t in subtasks if isinstance(t, SelfCollisionAvoidance) and t.enabled]
    if not levels:
        return []
    scene = levels[0].scene
    indices, points = scene.witnesses()
    out = []
    for k, ends in zip(indices.tolist(), points):
        d = float(scene.distance[k])
        force, level = 0.0, Level.NULL
        for task in levels:
            d0 = task.params.activation_distance_m
            if d < d0:
                force += task.params.stiffness_n_per_m * (d0 - d)
                level = Level.TOP if task.level is Level.TOP else level
        if force > 0.0:
            out.append(CollisionPair(scene.pairs[k], ends, d, level, force))
    return out


def instantaneous_centre(twist: np.ndarray, min_rate_radps: float = 1e-3) -> np.ndarray | None:
    """z = G(v) = (-v_y / w, v_x / w) of eq. (15) in the base frame; None for a (near) pure translation, whose
    ICR is at infinity."""
    vx, vy, w = (float(x) for x in twist)
    if abs(w) < min_rate_radps:
        return None
    return np.array([-vy / w, vx / w])


def to_world(points_xy: np.ndarray, base_pose: np.ndarray) -> np.ndarray:
    """Base-frame floor points (n x 2) in the world, at base pose (x, y, theta)."""
    c, s = math.cos(base_pose[2]), math.sin(base_pose[2])
    rotation = np.array([[c, -s], [s, c]])
    return np.atleast_2d(points_xy) @ rotation.T + base_pose[:2]


class JointRange(NamedTuple):
    """A limited joint of the upper body: where it is within its range, and the end-stop zones (eq. 17)."""

    name: str
    position: float
    lower: float
    upper: float
    zones: dict[Level, float]  # the zone width before each limit of each enabled level (rad)


def joint_ranges(subtasks: list[Subtask], names: list[str], q: np.ndarray) -> list[JointRange]:
    """The upper body's limited joints (``names``, the end stops' order) at model configuration ``q``."""
    stops = [t for t in subtasks if isinstance(t, EndStops)]
    if not stops:
        return []
    zones = {t.level: t.params.zone_rad for t in stops if t.enabled}
    first = stops[0]
    return [
        JointRange(name, float(q[i]), float(lo), float(hi), zones)
        for name, i, lo, hi in zip(names, first.qpos, first.lower, first.upper)
    ]


def manipulabilities(jacobian: np.ndarray) -> tuple[float, float]:
    """m = sqrt(det(J J^T)) of eq. (11) of the right and the left arm, from eq. (7)'s Jacobian (12 x 20)."""
    right, left = arm_blocks(jacobian)
    return arm_manipulability(right)[0], arm_manipulability(left)[0]
