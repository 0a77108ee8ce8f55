"""The mobile base: chassis, four extendable legs, four steerable and driven wheels (our design).

The public model of Justin has a rigid base.  This project designs the platform after the real
one (Borst et al. 2009, Giordano et al. 2009): a chassis that carries the torso, and at each
corner a leg that slides outward along the diagonal (the footprint, the paper's lambda), ending
in a steering fork whose vertical axis passes through the wheel's contact point, so a wheel's
contact point moves exactly along its heading.

Frames: ``base_link`` (the chassis) is the frame in which ``torso1_joint`` sits, ``BASE_HEIGHT_M``
above the floor; x forward, y left, z up.  The platform moves in the plane through three
velocity-servoed coordinates (x, y, yaw of ``base_link``), the paper's Assumption 1.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..compiled import kernel

BASE_HEIGHT_M = 0.1616  # base_link above the floor, as in the public model

CORNERS = ("front_left", "front_right", "rear_left", "rear_right")


@dataclass(frozen=True)
class BaseDesign:
    """Geometry, masses and drive limits of the platform (SI units)."""

    total_mass_kg: float = 145.0  # chassis + legs + wheels, as the public model's base_link
    chassis_length_m: float = 0.60
    chassis_width_m: float = 0.56
    chassis_bottom_m: float = -0.10  # in base_link, below its origin
    chassis_top_m: float = 0.60  # torso1 sits at 0.6939 on the column above
    leg_root_xy_m: tuple[float, float] = (0.26, 0.18)  # |x|, |y| of each wheel axis at zero extension
    leg_travel_m: tuple[float, float] = (0.0, 0.14)  # extension range along the diagonal
    leg_home_m: float = 0.10
    leg_height_m: float = 0.02  # leg slide axis in base_link
    leg_mass_kg: float = 3.0
    steer_mass_kg: float = 1.0
    wheel_mass_kg: float = 2.0
    wheel_radius_m: float = 0.08
    wheel_width_m: float = 0.05
    max_velocity: tuple[float, float, float] = (1.0, 1.0, 1.2)  # vx, vy (m/s), vtheta (rad/s)
    max_acceleration: tuple[float, float, float] = (1.5, 1.5, 2.5)  # m/s^2, m/s^2, rad/s^2

    @property
    def chassis_mass_kg(self) -> float:
        """What the chassis carries once legs, forks and wheels are counted."""
        return self.total_mass_kg - 4 * (self.leg_mass_kg + self.steer_mass_kg + self.wheel_mass_kg)

    def leg_root(self, corner: str) -> np.ndarray:
        """Steering axis of ``corner``'s wheel at zero extension, (x, y) in base_link."""
        sx = 1.0 if corner.startswith("front") else -1.0
        sy = 1.0 if corner.endswith("left") else -1.0
        return np.array([sx * self.leg_root_xy_m[0], sy * self.leg_root_xy_m[1]])

    def leg_direction(self, corner: str) -> np.ndarray:
        """Unit vector, in base_link's plane, along which ``corner``'s leg extends (the diagonal)."""
        root = self.leg_root(corner)
        return root / np.linalg.norm(root)

    @cached_property
    def leg_roots(self) -> np.ndarray:
        """``leg_root`` of every corner (4 x 2), CORNERS order."""
        return np.array([self.leg_root(c) for c in CORNERS])

    @cached_property
    def leg_directions(self) -> np.ndarray:
        """``leg_direction`` of every corner (4 x 2), CORNERS order."""
        return np.array([self.leg_direction(c) for c in CORNERS])

    def wheel_axes_xy(self, leg_lengths_m: np.ndarray) -> np.ndarray:
        """Steering-axis positions (4 x 2, base_link) for the four leg extensions, in CORNERS order."""
        return wheel_axes(self.leg_roots, self.leg_directions, np.asarray(leg_lengths_m, dtype=float))


@kernel
def wheel_axes(leg_roots: np.ndarray, leg_directions: np.ndarray, leg_lengths_m: np.ndarray) -> np.ndarray:
    """Steering-axis positions (n x 2): each leg's root moved along its diagonal by its extension."""
    return leg_roots + np.expand_dims(leg_lengths_m, 1) * leg_directions
