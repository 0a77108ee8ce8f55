"""The controller's coordinates: base (x, y, theta) + torso (3 actuated) + right arm (7) + left arm (7) = 20.

The controller works on these 20 coordinates (the columns of eq. 7); the model has more (the
passive torso joint, hands, neck, platform wheels).  ``Coordinates`` maps between the two: the
upper-body part through a constant selection matrix that folds in the torso coupling
q4 = -(q2 + q3), the base part through the planar rotation (the admittance lives in the base frame).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..robot import Robot

N_BASE = 3
N_TORSO = 3
N_ARM = 7
N_UPPER = N_TORSO + 2 * N_ARM
N_CONTROLLED = N_BASE + N_UPPER

BASE = slice(0, N_BASE)
UPPER = slice(N_BASE, N_CONTROLLED)
TORSO = slice(N_BASE, N_BASE + N_TORSO)
RIGHT_ARM = slice(N_BASE + N_TORSO, N_BASE + N_TORSO + N_ARM)
LEFT_ARM = slice(N_BASE + N_TORSO + N_ARM, N_CONTROLLED)
ARMS = slice(N_BASE + N_TORSO, N_CONTROLLED)


@dataclass(frozen=True)
class Coordinates:
    """Index maps between the model's velocity vector (nv) and the 20 controlled coordinates."""

    nv: int
    base_dofs: np.ndarray  # world x, y slides and yaw hinge
    upper_dofs: np.ndarray  # the model dofs the upper body's coordinates move (torso 4, arms 14)
    upper_fold: np.ndarray  # 18 x 17: v_model[upper_dofs] = S @ qdot_upper (torso coupling folded in)
    upper_q_index: np.ndarray  # qpos of torso1-3 and arms (the 17 independent angles)
    yaw_index: int
    fold: np.ndarray  # nv x 20: v_model = F @ (world vx, vy, vtheta, qdot_upper)
    velocity_index: np.ndarray  # the model velocities read as the 20 controlled ones (base x, y still in the world)
    controlled_dofs: np.ndarray  # the model dofs that move with a controlled coordinate: base 3, torso 4, arms 14
    controlled_fold: np.ndarray  # 21 x 20: the rows of ``fold`` for those dofs

    @classmethod
    def of(cls, robot: Robot) -> "Coordinates":
        """The coordinate maps of ``robot``."""
        g = robot.groups
        nv = robot.mj_model.nv
        torso4, arms = g["torso_all"].dof, g["arms"].dof
        upper_dofs = np.concatenate([torso4, arms])
        s = np.zeros((len(upper_dofs), N_UPPER))
        s[: len(torso4), :N_TORSO] = robot.torso_coupling
        s[len(torso4) :, N_TORSO:] = np.eye(2 * N_ARM)
        fold = np.zeros((nv, N_CONTROLLED))
        fold[g["base"].dof, BASE] = np.eye(N_BASE)
        fold[upper_dofs, UPPER] = s
        controlled_dofs = np.concatenate([g["base"].dof, upper_dofs])
        return cls(
            nv,
            g["base"].dof.copy(),
            upper_dofs,
            s,
            np.concatenate([g["torso"].qpos, g["arms"].qpos]),
            int(g["base"].qpos[2]),
            fold,
            np.concatenate([g["base"].dof, g["torso"].dof, g["arms"].dof]),
            controlled_dofs,
            np.ascontiguousarray(fold[controlled_dofs]),
        )

    def support(self, model, joint: int) -> np.ndarray:
        """Which of ``controlled_dofs`` move ``joint`` (bool): the dofs of its ancestors, itself included."""
        chain = set()
        for ancestor in model.supports[int(joint)]:
            start = model.joints[ancestor].idx_v
            chain.update(range(start, start + model.joints[ancestor].nv))
        return np.array([int(d) in chain for d in self.controlled_dofs])

    def base_rotation(self, q: np.ndarray) -> np.ndarray:
        """Planar rotation of the base, world-from-base (2 x 2)."""
        yaw = float(q[self.yaw_index])
        c, s = math.cos(yaw), math.sin(yaw)
        return np.array([[c, -s], [s, c]])

    def displace(self, q: np.ndarray, delta: np.ndarray) -> np.ndarray:
        """The configuration reached from ``q`` by a small step ``delta`` of the 20 controlled coordinates
        (base step in the base frame; the coupled torso joint follows)."""
        out = q.copy()
        out[self.base_dofs[:2]] += self.base_rotation(q) @ delta[:2]
        out[self.base_dofs[2]] += delta[2]
        out[self.upper_dofs] += self.upper_fold @ delta[UPPER]
        return out
