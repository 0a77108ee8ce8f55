"""What the browser may ask of the simulation: each command validated like the API, then applied.

Every command runs between two control cycles.  Unusable input raises ``ValueError`` with a
message before anything changes; the loop shows it to the browser that sent it and runs on.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from ..simulation import MAX_PUSH_TORQUE_NM, Simulation

CARTESIAN_LIMITS = {  # accepted range of each impedance parameter the browser may set
    "translational_stiffness_n_per_m": (10.0, 5000.0),
    "rotational_stiffness_nm_per_rad": (1.0, 1000.0),
    "damping_ratio": (0.05, 2.0),
}
SPRING_N_PER_M = 300.0  # the mouse spring of a link drag, like MuJoCo's perturbation
SPRING_MAX_N = 300.0
MAX_POINT_M = 100.0
PUSH_LINKS = {"right TCP": "right_tcp", "left TCP": "left_tcp", "torso": "torso4", "head": "head2",
              "base": "base_link"}


def number(name: str, value, low: float, high: float) -> float:
    """``value`` as a finite float within [low, high], else ValueError."""
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not np.isfinite(out):
        raise ValueError(f"{name} must be finite, got {out}")
    if not low <= out <= high:
        raise ValueError(f"{name} must be within [{low:g}, {high:g}], got {out:g}")
    return out


def point(name: str, value) -> np.ndarray:
    """A finite world point (3,) within reach of the scene, else ValueError."""
    try:
        out = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be 3 numbers, got {value!r}") from None
    if out.shape != (3,) or not np.all(np.isfinite(out)):
        raise ValueError(f"{name} must be 3 finite numbers, got {value!r}")
    if np.linalg.norm(out) > MAX_POINT_M:
        raise ValueError(f"{name} is more than {MAX_POINT_M:.0f} m away")
    return out


def push_force(direction, magnitude) -> np.ndarray:
    """World force from a direction (any length but zero) and a magnitude in N."""
    d = point("direction", direction)
    norm = float(np.linalg.norm(d))
    if norm < 1e-9:
        raise ValueError("direction must not be zero")
    try:
        m = float(magnitude)
    except (TypeError, ValueError):
        raise ValueError(f"magnitude must be a number, got {magnitude!r}") from None
    if not np.isfinite(m) or m < 0.0:
        raise ValueError(f"magnitude must be a finite number of newtons >= 0, got {m}")
    return d / norm * m  # Simulation.push checks the upper limit


def set_cartesian(sim: Simulation, field: str, value) -> None:
    """Change one Cartesian impedance parameter (takes effect next cycle)."""
    if field not in CARTESIAN_LIMITS:
        raise ValueError(f"unknown impedance parameter {field!r}; have {sorted(CARTESIAN_LIMITS)}")
    setattr(sim.controller.cartesian, field, number(field, value, *CARTESIAN_LIMITS[field]))


@dataclass
class Spring:
    """A link dragged with the mouse: grabbed point (body frame) pulled towards the pointer (world)."""

    body: int
    name: str
    local: np.ndarray
    pointer: np.ndarray

    def grabbed(self, sim: Simulation) -> np.ndarray:
        """The grabbed surface point now (world)."""
        d = sim.plant.data
        return d.xpos[self.body] + d.xmat[self.body].reshape(3, 3) @ self.local

    def force(self, sim: Simulation) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Grabbed point, spring force and its moment about the body's centre of mass, within the push limits."""
        at = self.grabbed(sim)
        f = SPRING_N_PER_M * (self.pointer - at)
        lever = at - sim.plant.data.xipos[self.body]
        torque = np.cross(lever, f)
        scale = min(1.0, SPRING_MAX_N / max(float(np.linalg.norm(f)), 1e-12),
                    0.99 * MAX_PUSH_TORQUE_NM / max(float(np.linalg.norm(torque)), 1e-12))
        return at, scale * f, scale * torque


def robot_body(sim: Simulation, name) -> int:
    """MuJoCo id of one of the robot's bodies (not the world, not an obstacle), else ValueError."""
    body = mujoco.mj_name2id(sim.robot.mj_model, mujoco.mjtObj.mjOBJ_BODY, name) if isinstance(name, str) else -1
    if body <= 0 or name.startswith("obstacle"):
        raise ValueError(f"{name!r} is not a link of the robot")
    return body


def start_spring(sim: Simulation, name, grabbed, pointer) -> Spring:
    """A spring from the grabbed point of link ``name`` (world) to the pointer (world)."""
    body = robot_body(sim, name)
    g, p = point("grabbed point", grabbed), point("pointer", pointer)
    d = sim.plant.data
    local = d.xmat[body].reshape(3, 3).T @ (g - d.xpos[body])
    return Spring(body, name, local, p)


def apply_spring(sim: Simulation, spring: Spring) -> tuple[np.ndarray, np.ndarray]:
    """Act with the spring for this one cycle; returns its grabbed point and force (for drawing)."""
    at, f, torque = spring.force(sim)
    sim.push(spring.name, f, 0.5 * sim.dt, torque)  # half a cycle: acts in exactly the next step
    return at, f
