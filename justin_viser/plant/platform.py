"""Rigid-body kinematics of the wheeled platform: what each wheel must do for a base twist."""

from __future__ import annotations

import math

import numpy as np

from ..compiled import kernel


@kernel
def wheel_contact_velocities(twist: np.ndarray, axes_xy: np.ndarray) -> np.ndarray:
    """Velocity (n x 2, base frame) of each wheel's contact point for twist (vx, vy, vtheta):
    (vx - w a_y, vy + w a_x)."""
    out = np.empty((axes_xy.shape[0], 2))
    for i in range(axes_xy.shape[0]):
        out[i, 0] = twist[0] - twist[2] * axes_xy[i, 1]
        out[i, 1] = twist[1] + twist[2] * axes_xy[i, 0]
    return out


@kernel
def steering_commands(
    twist: np.ndarray,
    axes_xy: np.ndarray,
    previous_angles: np.ndarray,
    wheel_radius_m: float,
    min_speed_mps: float = 1e-4,
) -> tuple[np.ndarray, np.ndarray]:
    """Steering angles (rad, from the base's x axis) and spin rates (rad/s) that roll each wheel along its velocity.

    Of the two headings that serve (theta and theta + pi with the wheel spinning backwards), the one
    closer to the present angle is taken, so the fork never turns by more than 90 degrees; a wheel
    that need not move keeps its angle.
    """
    angles, spin = previous_angles.copy(), np.zeros(axes_xy.shape[0])
    contact = wheel_contact_velocities(twist, axes_xy)
    for i in range(axes_xy.shape[0]):
        ux, uy = contact[i, 0], contact[i, 1]
        speed = math.hypot(ux, uy)
        if speed <= min_speed_mps:
            continue
        heading = math.atan2(uy, ux)
        turns = round((angles[i] - heading) / math.pi)
        angles[i] = heading + turns * math.pi
        spin[i] = (speed if turns % 2 == 0 else -speed) / wheel_radius_m
    return angles, spin


@kernel
def rate_limit(
    current: np.ndarray, target: np.ndarray, max_rate: np.ndarray, max_value: np.ndarray, dt: float
) -> np.ndarray:
    """One step of a velocity command toward ``target`` within acceleration and velocity limits."""
    step = np.minimum(np.maximum(target - current, -max_rate * dt), max_rate * dt)
    return np.minimum(np.maximum(current + step, -max_value), max_value)
