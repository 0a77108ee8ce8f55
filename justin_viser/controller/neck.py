"""The position-controlled neck: pan and tilt so the head's cameras look at a point."""

from __future__ import annotations

import math

import numpy as np

from ..robot import Robot


class LookAt:
    """Pan/tilt set-points that turn the head's forward (x) axis toward a world point.

    The pan and tilt axes meet, so each joint's correction is the angle, about its own axis, between
    the head's forward direction and the direction to the point.
    """

    def __init__(self, robot: Robot, update_every: int = 10):
        self.update_every = update_every  # cycles between two new set-points: a camera servo needs no more than 100 Hz
        self.reset()
        self.model = robot.pin_model
        self.joints = [self.model.getJointId(n) for n in robot.groups["neck"].names]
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
            self._cycle, self._last = 0, self._aim(placements, q, point)
        return self._last

    def _aim(self, placements: np.ndarray, q: np.ndarray, point: np.ndarray) -> np.ndarray:
        out = q[self.qpos].copy()
        for k, joint in enumerate(self.joints):
            x, y, _ = (point - placements[joint, 9:]) @ placements[joint, :9].reshape(3, 3).T  # R^T (p - t)
            if x * x + y * y > 1e-12:
                out[k] += math.atan2(y, x)
        return np.minimum(np.maximum(out, self.lower), self.upper)
