"""Main task: Cartesian impedance on both TCPs, eqs. (4)-(8)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..compiled import kernel
from ..robot import SIDES
from .linalg import symmetric_eigen


@dataclass
class CartesianImpedanceParams:
    """Stiffness of the spatial springs of eq. (4) and the damping ratio of eq. (6) (paper's values)."""

    translational_stiffness_n_per_m: float = 500.0
    rotational_stiffness_nm_per_rad: float = 100.0
    damping_ratio: float = 0.7
    max_extension_m: float = 0.25  # beyond this the translational springs pull with constant force
    min_modal_frequency_radps: float = 0.3  # floor of the main task's modal frequencies (near singularities)


@kernel
def orientation_error(rotation: np.ndarray, desired: np.ndarray) -> np.ndarray:
    """sin(phi) * axis of R R_d^T (world frame): the gradient of V_rot = k (1 - cos phi), used in eq. (5)."""
    e = rotation @ desired.T
    return 0.5 * np.array([e[2, 1] - e[1, 2], e[0, 2] - e[2, 0], e[1, 0] - e[0, 1]])


@kernel
def tcp_errors(
    positions: np.ndarray, rotations: np.ndarray, desired_positions: np.ndarray, desired_rotations: np.ndarray
) -> np.ndarray:
    """x - x_d of eq. (5) for both TCPs (12): right (position, orientation), then left; one row (or 3 x 3) per TCP."""
    out = np.empty(12)
    for k in range(2):
        out[6 * k : 6 * k + 3] = positions[k] - desired_positions[k]
        out[6 * k + 3 : 6 * k + 6] = orientation_error(rotations[k], desired_rotations[k])
    return out


def by_side(*mappings) -> tuple[np.ndarray, ...]:
    """Per-side mappings (side -> position, side -> rotation) as arrays with a row per side, in SIDES order."""
    return tuple(np.array([m[s] for s in SIDES], dtype=float) for m in mappings)


def pose_errors(positions, rotations, desired_positions, desired_rotations) -> np.ndarray:
    """tcp_errors from per-side mappings."""
    return tcp_errors(*by_side(positions, rotations, desired_positions, desired_rotations))


def stiffness_diagonal(p: CartesianImpedanceParams) -> np.ndarray:
    """Diagonal of K_c (12) of eq. (5)."""
    tcp = [p.translational_stiffness_n_per_m] * 3 + [p.rotational_stiffness_nm_per_rad] * 3
    return np.array(tcp * 2)


@kernel
def spring_potential(
    dp: np.ndarray, rotation: np.ndarray, desired: np.ndarray, k_t: float, k_r: float, reach_m: float
) -> float:
    """V_s(H_1, H_2, K) of eqs. (4) and (18): 1/2 k_t |dp|^2 (linear beyond ``reach_m``) + k_r (1 - cos phi)."""
    d = math.sqrt(dp @ dp)
    translation = 0.5 * k_t * d * d if d <= reach_m else k_t * reach_m * (d - 0.5 * reach_m)
    # 1 - cos(phi) = |R - R_d|_F^2 / 4, as trace(R R_d^T) = 1 + 2 cos(phi): a sum of squares, exact near phi = 0
    # where 1 - cos(phi) from the trace would be all rounding
    difference = rotation - desired
    return translation + 0.25 * k_r * np.sum(difference * difference)


@kernel
def spring_wrench(dp: np.ndarray, e_rot: np.ndarray, k_t: float, k_r: float, reach_m: float) -> np.ndarray:
    """-dV_s: force -k_t dp (its magnitude capped at k_t reach_m) and torque -k_r sin(phi) axis, eqs. (5) and (19).

    The cap keeps an unreachable or blocked target from pulling without bound: past ``reach_m`` the
    spring pulls with a constant force, so the potential stays C1 and the controller passive.
    """
    d = math.sqrt(dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2])
    scale = k_t if d <= reach_m else k_t * reach_m / d
    out = np.empty(6)
    out[:3] = -scale * dp
    out[3:] = -k_r * e_rot
    return out


@kernel
def spring_potentials(
    positions: np.ndarray,
    rotations: np.ndarray,
    desired_positions: np.ndarray,
    desired_rotations: np.ndarray,
    k_t: float,
    k_r: float,
    reach_m: float,
) -> float:
    """V_imp of eq. (4): the springs of both TCPs (rows right, left; as tcp_errors takes them)."""
    total = 0.0
    for k in range(positions.shape[0]):
        dp = positions[k] - desired_positions[k]
        total += spring_potential(dp, rotations[k], desired_rotations[k], k_t, k_r, reach_m)
    return total


def impedance_potential(
    positions, rotations, desired_positions, desired_rotations, p: CartesianImpedanceParams
) -> float:
    """V_imp of eq. (4) from per-side mappings (side -> position, side -> rotation), with the parameters ``p``."""
    return spring_potentials(
        *by_side(positions, rotations, desired_positions, desired_rotations),
        p.translational_stiffness_n_per_m,
        p.rotational_stiffness_nm_per_rad,
        p.max_extension_m,
    )


@kernel
def spring_wrenches(errors: np.ndarray, k_t: float, k_r: float, reach_m: float) -> np.ndarray:
    """F_k of eq. (5) for both TCPs (12)."""
    out = np.empty(12)
    for k in (0, 6):
        out[k : k + 6] = spring_wrench(errors[k : k + 3], errors[k + 3 : k + 6], k_t, k_r, reach_m)
    return out


def stiffness_wrenches(errors: np.ndarray, p: CartesianImpedanceParams) -> np.ndarray:
    """spring_wrenches with the stiffnesses and reach of ``p``."""
    return spring_wrenches(
        errors, p.translational_stiffness_n_per_m, p.rotational_stiffness_nm_per_rad, p.max_extension_m
    )


class TaskModes(NamedTuple):
    """Double diagonalization of Lambda and K_c (footnote 2): K^1/2 Lambda^-1 K^1/2 = U diag(mu) U^T.

    mu are the squared modal frequencies of the main task.  Working from Lambda^-1 = J M^-1 J^T,
    nothing is inverted but mu, floored so that a singular direction (mu -> 0, infinite task inertia)
    gets a bounded inertia and damping instead of infinite ones.
    """

    k_sqrt: np.ndarray
    u: np.ndarray
    mu: np.ndarray


@kernel
def task_modes(
    task_inertia_inverse: np.ndarray, stiffness: np.ndarray, min_frequency: float, guess: np.ndarray | None = None
) -> TaskModes:
    """The main task's modes from Lambda^-1 = J M^-1 J^T and the diagonal of K_c (``guess``: the last cycle's U,
    from which the eigendecomposition starts)."""
    k_sqrt = np.sqrt(stiffness)
    start = np.eye(k_sqrt.size) if guess is None else guess
    mu, u = symmetric_eigen(np.expand_dims(k_sqrt, 1) * task_inertia_inverse * np.expand_dims(k_sqrt, 0), start)
    return TaskModes(k_sqrt, u, np.maximum(mu, min_frequency * min_frequency))


@kernel
def modal_damping(modes: TaskModes, damping_ratio: float) -> np.ndarray:
    """D_c of eq. (6): 2 zeta K^1/2 U diag(mu^-1/2) U^T K^1/2, the ratio zeta in every mode."""
    scaled = modes.u * (np.expand_dims(modes.k_sqrt, 1) / np.sqrt(np.sqrt(modes.mu)))  # K^1/2 U diag(mu^-1/4)
    return (2.0 * damping_ratio) * (scaled @ scaled.T)


@kernel
def modal_task_inertia(modes: TaskModes) -> np.ndarray:
    """Lambda = (J M^-1 J^T)^-1 = K^1/2 U diag(1/mu) U^T K^1/2 (eq. 25's inverse, floored as above)."""
    scaled = modes.u * (np.expand_dims(modes.k_sqrt, 1) / np.sqrt(modes.mu))  # K^1/2 U diag(mu^-1/2)
    return scaled @ scaled.T


@kernel
def damping_wrenches(tcp_velocity: np.ndarray, damping: np.ndarray) -> np.ndarray:
    """F_d of eq. (6): -D_c xdot."""
    return -(damping @ tcp_velocity)


@kernel
def main_task(
    jacobian: np.ndarray,
    inertia_inverse: np.ndarray,
    positions: np.ndarray,
    rotations: np.ndarray,
    desired_positions: np.ndarray,
    desired_rotations: np.ndarray,
    velocity: np.ndarray,
    gravity_upper: np.ndarray,
    stiffness: np.ndarray,
    k_t: float,
    k_r: float,
    reach_m: float,
    damping_ratio: float,
    min_frequency: float,
    modes: np.ndarray,
    tau: np.ndarray,
    lam: np.ndarray,
    errors: np.ndarray,
    capped: np.ndarray,
    damping: np.ndarray,
) -> None:
    """tau_cart of eq. (8): J^T (F_k + F_d) + (0, g_q), with the task inertia Lambda that eq. (25) projects with, the
    pose errors x - x_d (eq. 5), per TCP whether its spring pulls at its cap (the target out of reach or blocked) and
    the damping wrench F_d (eq. 6), written into the last five arguments; ``modes``, the last cycle's U where the
    eigendecomposition starts, becomes this cycle's."""
    errors[:] = tcp_errors(positions, rotations, desired_positions, desired_rotations)
    found = task_modes(jacobian @ inertia_inverse @ jacobian.T, stiffness, min_frequency, modes)
    damping[:] = damping_wrenches(jacobian @ velocity, modal_damping(found, damping_ratio))
    tau[:] = (spring_wrenches(errors, k_t, k_r, reach_m) + damping) @ jacobian
    tau[3:] += gravity_upper
    for k in range(2):
        capped[k] = errors[6 * k : 6 * k + 3] @ errors[6 * k : 6 * k + 3] > reach_m * reach_m
    lam[:] = modal_task_inertia(found)
    modes[:] = found.u
