"""Checks for everything a user or a browser hands the simulation: each raises ``ValueError`` with a message."""

from __future__ import annotations

import numpy as np

from .robot import SIDES

MAX_POINT_M = 100.0  # a world point further away than this is a typo, not a place in the scene


def vector(name: str, value, size: int) -> np.ndarray:
    """``value`` as ``size`` finite floats."""
    try:
        out = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {size} numbers, got {value!r}") from None
    if out.shape != (size,):
        raise ValueError(f"{name} must have shape ({size},), got {out.shape}")
    if not np.all(np.isfinite(out)):
        raise ValueError(f"{name} must be finite, got {out}")
    return out


def numbers(name: str, value, sizes: tuple[int, ...]) -> np.ndarray:
    """``value`` as one of ``sizes`` finite floats."""
    try:
        out = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be numbers, got {value!r}") from None
    if out.ndim != 1 or out.shape[0] not in sizes:
        raise ValueError(f"{name} must have {' or '.join(map(str, sizes))} numbers, got shape {out.shape}")
    if not np.all(np.isfinite(out)):
        raise ValueError(f"{name} must be finite, got {out}")
    return out


def number(name: str, value, low: float, high: float) -> float:
    """``value`` as a finite float within [low, high]."""
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not np.isfinite(out):
        raise ValueError(f"{name} must be finite, got {out}")
    if not low <= out <= high:
        raise ValueError(f"{name} must be within [{low:g}, {high:g}], got {out:g}")
    return out


def seconds(name: str, value, maximum: float) -> float:
    """``value`` as a duration within [0, maximum] s."""
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number of seconds, got {value!r}") from None
    if not (np.isfinite(out) and 0.0 <= out <= maximum):
        raise ValueError(f"{name} must be within [0, {maximum:.0f}] s, got {out}")
    return out


def unit_quaternion(wxyz) -> np.ndarray:
    """``wxyz`` (scalar first) normalized, if its norm is within 1 % of one."""
    q = vector("wxyz", wxyz, 4)
    norm = float(np.linalg.norm(q))
    if abs(norm - 1.0) > 0.01:
        raise ValueError(f"wxyz must be a unit quaternion (norm within 1 %), got norm {norm:.4g}")
    return q / norm


def side(value) -> str:
    """One of the robot's two TCP sides."""
    if value not in SIDES:
        raise ValueError(f"side must be one of {SIDES}, got {value!r}")
    return value


def point(name: str, value) -> np.ndarray:
    """A finite world point (3,) within MAX_POINT_M of the origin."""
    try:
        out = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be 3 numbers, got {value!r}") from None
    if out.shape != (3,) or not np.all(np.isfinite(out)):
        raise ValueError(f"{name} must be 3 finite numbers, got {value!r}")
    if np.linalg.norm(out) > MAX_POINT_M:
        raise ValueError(f"{name} is more than {MAX_POINT_M:.0f} m away")
    return out


def force(direction, magnitude) -> np.ndarray:
    """A world force from a direction (any length but zero) and a magnitude in N (>= 0)."""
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
    return d / norm * m
