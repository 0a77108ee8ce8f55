"""Trajectory generation for the desired TCP frames (the paper's "after suitable trajectory generation").

A new target is not jumped to: the desired frame moves toward it along the straight line
(position) and the shortest rotation (orientation), within speed and acceleration limits, and
comes to rest on it.  ``jump`` skips this, for the step experiment.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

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
def approach(
    position: np.ndarray,
    velocity: np.ndarray,
    target: np.ndarray,
    rotation_error: np.ndarray,
    angular_velocity: np.ndarray,
    max_speed: float,
    max_acceleration: float,
    max_angular_speed: float,
    max_angular_acceleration: float,
    dt: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """One step of the desired frame toward its target: the new position, velocity and angular velocity (each
    by approach_velocity), and whether the frame has arrived (at rest on the target)."""
    velocity = approach_velocity(target - position, velocity, max_speed, max_acceleration, dt)
    position = position + velocity * dt
    angular_velocity = approach_velocity(
        rotation_error, angular_velocity, max_angular_speed, max_angular_acceleration, dt
    )
    arrived = (
        _length(target - position) < 1e-9
        and _length(velocity) < 1e-9
        and _length(rotation_error) < 1e-9
        and _length(angular_velocity) < 1e-9
    )
    return position, velocity, angular_velocity, arrived


class PoseTrajectory:
    """The desired frame of one TCP, moving toward its target."""

    def __init__(self, position: np.ndarray, rotation: np.ndarray, limits: TrajectoryLimits):
        self.limits = limits
        self.jump(position, rotation)

    def jump(self, position: np.ndarray, rotation: np.ndarray) -> None:
        """Set target and desired frame at once, at rest."""
        self.position, self.rotation = position.copy(), rotation.copy()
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
        self.position, self.velocity, self.angular_velocity, arrived = approach(
            self.position,
            self.velocity,
            self.target_position,
            pin.log3(self.target_rotation @ self.rotation.T),
            self.angular_velocity,
            lim.max_speed_mps,
            lim.max_acceleration_mps2,
            lim.max_angular_speed_radps,
            lim.max_angular_acceleration_radps2,
            dt,
        )
        self.rotation = pin.exp3(self.angular_velocity * dt) @ self.rotation
        if arrived:  # snap, and stop integrating until the next target
            self.jump(self.target_position, self.target_rotation)
