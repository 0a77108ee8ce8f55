"""Micro-manipulation, kept apart from the whole-body task (Sec. III-A.3): the hands hold a posture."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..robot import Robot


@dataclass
class HandPostureParams:
    """Joint impedance of every finger joint about its posture, plus gravity compensation."""

    stiffness_nm_per_rad: float = 2.0
    damping_nms: float = 0.05


class HandPosture:
    """tau = g + K (q_d - q) - D qdot on the finger joints (distal joints' share goes to the medial motors), applied
    by whole_body.actuate."""

    def __init__(self, robot: Robot, params: HandPostureParams | None = None):
        self.params = params or HandPostureParams()
        self.dofs = np.concatenate([robot.groups["hands"].dof, robot.groups["finger_distal"].dof])
        self.desired = robot.home[self.dofs].copy()
