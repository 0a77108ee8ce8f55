"""The position-controlled neck: pan and tilt so the head's cameras look at a point."""

from __future__ import annotations

import math

import numpy as np

from ..compiled import kernel
from ..robot import Robot
from .model_terms import local_point


class LookAt:
    """Pan/tilt set-points that turn the head's forward (x) axis toward a world point.

    The pan and tilt axes meet, so each joint's correction is the angle, about its own axis, between
    the head's forward direction and the direction to the point.
    """

    def __init__(self, robot: Robot, update_every: int = 10):
        self.update_every = update_every  # cycles between two new set-points: a camera servo needs no more than 100 Hz
        self.reset()
        self.model = robot.pin_model
        self.joints = np.array([self.model.getJointId(n) for n in robot.groups["neck"].names])
        self.qpos = robot.groups["neck"].qpos
        self.lower = self.model.lowerPositionLimit[self.qpos]
        self.upper = self.model.upperPositionLimit[self.qpos]

    def reset(self) -> None:
        """Compute fresh set-points at the next call."""
        self._cycle, self._last = 0, None

    def setpoints(self, placements: np.ndarray, q: np.ndarray, point: np.ndarray) -> np.ndarray:
        """Neck angles (pan, tilt) given the joint placements (model_terms.placements_view) at ``q``, renewed every
        ``update_every`` calls."""
        self._cycle += 1
        if self._last is None or self._cycle >= self.update_every:
            self._cycle, self._last = 0, aim(placements, q, point, self.joints, self.qpos, self.lower, self.upper)
        return self._last


@kernel
def aim(
    placements: np.ndarray,
    q: np.ndarray,
    point: np.ndarray,
    joints: np.ndarray,
    qpos: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
) -> np.ndarray:
    """Pan and tilt that turn the head's forward axis toward ``point``: each joint's present angle plus the angle,
    about its own (z) axis, of the point in that joint's frame; within the joints' limits."""
    out = np.empty(joints.size)
    for k in range(joints.size):
        x, y, _ = local_point(placements[joints[k]], point)
        out[k] = q[qpos[k]] + (math.atan2(y, x) if x * x + y * y > 1e-12 else 0.0)
    return np.minimum(np.maximum(out, lower), upper)
