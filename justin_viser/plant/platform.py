"""Rigid-body kinematics of the wheeled platform: what each wheel must do for a base twist."""

from __future__ import annotations

import numpy as np


def wheel_contact_velocities(twist: np.ndarray, axes_xy: np.ndarray) -> np.ndarray:
    """Velocity (n x 2, base frame) of each wheel's contact point for twist (vx, vy, vtheta)."""
    vx, vy, w = twist
    return np.column_stack((vx - w * axes_xy[:, 1], vy + w * axes_xy[:, 0]))


def steering_commands(
    twist: np.ndarray, axes_xy: np.ndarray, previous_angles: np.ndarray, wheel_radius_m: float,
    min_speed_mps: float = 1e-4,
) -> tuple[np.ndarray, np.ndarray]:
    """Steering angles (rad, from the base's x axis) and spin rates (rad/s) that roll each wheel along its velocity.

    Of the two headings that serve (theta and theta + pi with the wheel spinning backwards), the one
    closer to the present angle is taken, so the fork never turns by more than 90 degrees; a wheel
    that need not move keeps its angle.
    """
    v = wheel_contact_velocities(twist, axes_xy)
    speed = np.hypot(v[:, 0], v[:, 1])
    heading = np.arctan2(v[:, 1], v[:, 0])
    turns = np.round((previous_angles - heading) / np.pi)
    angles = np.where(speed > min_speed_mps, heading + turns * np.pi, previous_angles)
    direction = np.where(np.mod(turns, 2) == 0, 1.0, -1.0)
    spin = np.where(speed > min_speed_mps, direction * speed / wheel_radius_m, 0.0)
    return angles, spin


def rate_limit(current: np.ndarray, target: np.ndarray, max_rate: np.ndarray, max_value: np.ndarray,
               dt: float) -> np.ndarray:
    """One step of a velocity command toward ``target`` within acceleration and velocity limits."""
    step = np.minimum(np.maximum(target - current, -max_rate * dt), max_rate * dt)
    return np.minimum(np.maximum(current + step, -max_value), max_value)
