"""Trajectory generation for the desired TCP frames (the paper's "after suitable trajectory generation").

A new target is not jumped to: the desired frame moves toward it along the straight line
(position) and the shortest rotation (orientation), within speed and acceleration limits, and
comes to rest on it.  ``jump`` skips this, for the step experiment.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..compiled import kernel


@dataclass
class TrajectoryLimits:
    """Speed and acceleration limits of the desired TCP frames."""

    max_speed_mps: float = 0.4
    max_acceleration_mps2: float = 0.8
    max_angular_speed_radps: float = 1.0
    max_angular_acceleration_radps2: float = 2.0


@kernel
def approach_velocity(
    error: np.ndarray, velocity: np.ndarray, max_speed: float, max_acceleration: float, dt: float
) -> np.ndarray:
    """Next velocity toward closing ``error`` (target - current): as fast as allowed while still able to stop on it."""
    distance = _length(error)
    speed = min(max_speed, math.sqrt(2.0 * max_acceleration * distance), distance / dt)
    desired = error * (speed / distance) if distance > 0.0 else np.zeros_like(error)
    change = desired - velocity
    norm = _length(change)
    limit = max_acceleration * dt
    return velocity + (change * (limit / norm) if norm > limit else change)


@kernel
def _length(v: np.ndarray) -> float:
    return math.sqrt(v @ v)


@kernel
def rotation_log(rotation: np.ndarray) -> np.ndarray:
    """The rotation vector (angle times unit axis, |.| <= pi) of a rotation matrix: SO(3)'s log, as Pinocchio's log3
    computes it (the axis from the diagonal within 0.01 rad of pi, where the antisymmetric part vanishes)."""
    r = rotation
    cosine = min(1.0, max(-1.0, 0.5 * (r[0, 0] + r[1, 1] + r[2, 2] - 1.0)))
    theta = math.acos(cosine)
    out = np.empty(3)
    if theta >= math.pi - 1e-2:
        beta = theta * theta / (1.0 - cosine)
        signs = (r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1])
        for i in range(3):
            root = math.sqrt(max(0.0, (r[i, i] - cosine) * beta))
            out[i] = root if signs[i] >= 0.0 else -root
        return out
    half = 0.5 * theta / math.sin(theta) if theta > 1e-4 else 0.5 + theta * theta / 12.0
    out[0], out[1], out[2] = half * (r[2, 1] - r[1, 2]), half * (r[0, 2] - r[2, 0]), half * (r[1, 0] - r[0, 1])
    return out


@kernel
def rotation_exp(vector: np.ndarray) -> np.ndarray:
    """The rotation matrix of a rotation vector: SO(3)'s exp (Rodrigues' formula, its series below 1e-4 rad)."""
    theta = _length(vector)
    if theta > 1e-4:
        a, b = math.sin(theta) / theta, (1.0 - math.cos(theta)) / (theta * theta)
    else:
        a, b = 1.0 - theta * theta / 6.0, 0.5 - theta * theta / 24.0
    x, y, z = vector[0], vector[1], vector[2]
    skew = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + a * skew + b * (skew @ skew)


@kernel
def approach(
    position: np.ndarray,
    rotation: np.ndarray,
    velocity: np.ndarray,
    angular_velocity: np.ndarray,
    target_position: np.ndarray,
    target_rotation: np.ndarray,
    max_speed: float,
    max_acceleration: float,
    max_angular_speed: float,
    max_angular_acceleration: float,
    dt: float,
) -> bool:
    """One step of the desired frame toward its target, in place: the velocity and angular velocity each by
    approach_velocity (the rotation error as a rotation vector, world frame), then the frame moved by them; and
    whether the frame has arrived (at rest on the target)."""
    rotation_error = rotation_log(target_rotation @ rotation.T)
    velocity[:] = approach_velocity(target_position - position, velocity, max_speed, max_acceleration, dt)
    position += velocity * dt
    angular_velocity[:] = approach_velocity(
        rotation_error, angular_velocity, max_angular_speed, max_angular_acceleration, dt
    )
    rotation[:] = rotation_exp(angular_velocity * dt) @ rotation
    return (
        _length(target_position - position) < 1e-9
        and _length(velocity) < 1e-9
        and _length(rotation_error) < 1e-9
        and _length(angular_velocity) < 1e-9
    )


class PoseTrajectory:
    """The desired frame of one TCP, moving toward its target; ``out`` (a position and a rotation array) holds the
    desired frame, stepped in place, where the controller reads it."""

    def __init__(
        self,
        position: np.ndarray,
        rotation: np.ndarray,
        limits: TrajectoryLimits,
        out: tuple[np.ndarray, np.ndarray] | None = None,
    ):
        self.limits = limits
        self.position, self.rotation = out if out is not None else (np.zeros(3), np.zeros((3, 3)))
        self.jump(position, rotation)

    def jump(self, position: np.ndarray, rotation: np.ndarray) -> None:
        """Set target and desired frame at once, at rest."""
        self.position[:], self.rotation[:] = position, rotation
        self.target_position, self.target_rotation = position.copy(), rotation.copy()
        self.velocity, self.angular_velocity = np.zeros(3), np.zeros(3)
        self.moving = False

    def set_target(self, position: np.ndarray, rotation: np.ndarray) -> None:
        """A new target; the desired frame travels there."""
        self.target_position, self.target_rotation = position.copy(), rotation.copy()
        self.moving = True

    def step(self, dt: float) -> None:
        """Advance the desired frame by ``dt``."""
        if not self.moving:
            return
        lim = self.limits
        arrived = approach(
            self.position,
            self.rotation,
            self.velocity,
            self.angular_velocity,
            self.target_position,
            self.target_rotation,
            lim.max_speed_mps,
            lim.max_acceleration_mps2,
            lim.max_angular_speed_radps,
            lim.max_angular_acceleration_radps2,
            dt,
        )
        if arrived:  # snap, and stop integrating until the next target
            self.jump(self.target_position, self.target_rotation)
