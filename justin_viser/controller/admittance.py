"""The platform's admittance interface, eq. (2): M_b dv/dt + D_b v = tau_b."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..compiled import kernel
from ..plant.platform import rate_limit


@dataclass
class AdmittanceParams:
    """Virtual platform inertia M_b and damping D_b of eq. (2) (the paper gives no numbers; ours)."""

    mass: np.ndarray = field(default_factory=lambda: np.array([60.0, 60.0, 15.0]))  # kg, kg, kg m^2
    damping: np.ndarray = field(default_factory=lambda: np.array([250.0, 250.0, 50.0]))  # N s/m, N s/m, N m s


@kernel
def admittance_step(
    velocity: np.ndarray,
    tau_b: np.ndarray,
    mass: np.ndarray,
    damping: np.ndarray,
    dt: float,
    max_velocity: np.ndarray,
    max_acceleration: np.ndarray,
) -> np.ndarray:
    """One step of eq. (2), implicit in D_b, within the platform's velocity and acceleration limits."""
    unlimited = (mass * velocity + dt * tau_b) / (mass + dt * damping)
    return rate_limit(velocity, unlimited, max_acceleration, max_velocity, dt)
