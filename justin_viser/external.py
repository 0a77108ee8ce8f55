"""External forces on the robot: timed pushes, and springs that pull a grabbed point toward a pointer.

Both act on a body of the MuJoCo model through ``xfrc_applied`` (a wrench at the body's centre of
mass, world frame), so a force at any other point carries the moment of its lever.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

MAX_PUSH_FORCE_N = 1000.0
MAX_PUSH_TORQUE_NM = 200.0
MAX_PUSH_DURATION_S = 60.0
SPRING_N_PER_M = 300.0  # a link dragged with the mouse, like MuJoCo's perturbation
SPRING_MAX_N = 300.0


@dataclass
class Push:
    """A wrench (world frame) on a body, at a site (-1: at its centre of mass), until ``until`` (simulated s)."""

    body: int
    site: int
    force: np.ndarray
    torque: np.ndarray
    until: float

    def point(self, data: mujoco.MjData) -> np.ndarray:
        """Where it acts now (world)."""
        return (data.site_xpos[self.site] if self.site >= 0 else data.xipos[self.body]).copy()


@dataclass
class Spring:
    """A point of a body (``local``, in the body's frame) pulled toward ``pointer`` (world)."""

    body: int
    local: np.ndarray
    pointer: np.ndarray

    def point(self, data: mujoco.MjData) -> np.ndarray:
        """The grabbed point now (world)."""
        return data.xpos[self.body] + data.xmat[self.body].reshape(3, 3) @ self.local

    def point_and_force(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """The grabbed point (world) and the spring's force there, scaled down with its moment about the centre of
        mass to the push limits."""
        at = self.point(data)
        f = SPRING_N_PER_M * (self.pointer - at)
        torque = np.cross(at - data.xipos[self.body], f)
        scale = min(
            1.0,
            SPRING_MAX_N / max(float(np.linalg.norm(f)), 1e-12),
            0.99 * MAX_PUSH_TORQUE_NM / max(float(np.linalg.norm(torque)), 1e-12),
        )
        return at, scale * f


def apply(data: mujoco.MjData, pushes: list[Push], springs: list[Spring]) -> None:
    """Write this step's external wrenches (a push or spring that has ended leaves nothing behind)."""
    data.xfrc_applied[:] = 0.0
    for p in pushes:
        lever = p.point(data) - data.xipos[p.body]
        data.xfrc_applied[p.body, :3] += p.force
        data.xfrc_applied[p.body, 3:] += p.torque + np.cross(lever, p.force)
    for s in springs:
        at, f = s.point_and_force(data)
        data.xfrc_applied[s.body, :3] += f
        data.xfrc_applied[s.body, 3:] += np.cross(at - data.xipos[s.body], f)


def work(model: mujoco.MjModel, data: mujoco.MjData, qvel_before: np.ndarray, dt: float) -> np.ndarray:
    """The work (J) the wrenches of ``xfrc_applied`` did over the step just taken, per model dof: per body, its
    wrench through the body's centre-of-mass Jacobian (at the configuration the step started from, which MuJoCo's
    kinematics still hold) times the mean of the velocities before and after the step.  Their sum is F . v at the
    points of application."""
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    force = np.zeros(model.nv)
    for body in np.flatnonzero(np.any(data.xfrc_applied != 0.0, axis=1)):
        mujoco.mj_jacBodyCom(model, data, jacp, jacr, body)
        force += data.xfrc_applied[body, :3] @ jacp + data.xfrc_applied[body, 3:] @ jacr
    return force * (qvel_before + data.qvel) * (0.5 * dt)
