"""Main task: Cartesian impedance on both TCPs, eqs. (4)-(8)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import lapack

from ..robot import SIDES


@dataclass
class CartesianImpedanceParams:
    """Stiffness of the spatial springs of eq. (4) and the damping ratio of eq. (6) (paper's values)."""

    translational_stiffness_n_per_m: float = 500.0
    rotational_stiffness_nm_per_rad: float = 100.0
    damping_ratio: float = 0.7
    max_extension_m: float = 0.25  # beyond this the translational springs pull with constant force
    min_modal_frequency_radps: float = 0.3  # floor of the main task's modal frequencies (near singularities)


def orientation_error(rotation: np.ndarray, desired: np.ndarray) -> np.ndarray:
    """sin(phi) * axis of R R_d^T (world frame): the gradient of V_rot = k (1 - cos phi), used in eq. (5)."""
    e = (rotation @ desired.T).ravel()
    return 0.5 * (e.take(_SKEW_PLUS) - e.take(_SKEW_MINUS))  # (e21 - e12, e02 - e20, e10 - e01)


_SKEW_PLUS, _SKEW_MINUS = np.array([7, 2, 3]), np.array([5, 6, 1])  # flat indices of e21, e02, e10 and e12, e20, e01


def pose_errors(positions, rotations, desired_positions, desired_rotations) -> np.ndarray:
    """x - x_d of eq. (5) for both TCPs (12): right (position, orientation), then left."""
    out = np.empty(12)
    for k, side in enumerate(SIDES):
        out[6 * k:6 * k + 3] = positions[side] - desired_positions[side]
        out[6 * k + 3:6 * k + 6] = orientation_error(rotations[side], desired_rotations[side])
    return out


def stiffness_diagonal(p: CartesianImpedanceParams) -> np.ndarray:
    """Diagonal of K_c (12) of eq. (5)."""
    tcp = [p.translational_stiffness_n_per_m] * 3 + [p.rotational_stiffness_nm_per_rad] * 3
    return np.array(tcp * 2)


def spring_potential(dp: np.ndarray, rotation: np.ndarray, desired: np.ndarray, k_t: float, k_r: float,
                     reach_m: float) -> float:
    """V_s(H_1, H_2, K) of eqs. (4) and (18): 1/2 k_t |dp|^2 (linear beyond ``reach_m``) + k_r (1 - cos phi)."""
    d = float(np.linalg.norm(dp))
    translation = 0.5 * k_t * d * d if d <= reach_m else k_t * reach_m * (d - 0.5 * reach_m)
    cos_phi = 0.5 * (float(np.trace(rotation @ desired.T)) - 1.0)
    return translation + k_r * (1.0 - cos_phi)


def spring_wrench(dp: np.ndarray, e_rot: np.ndarray, k_t: float, k_r: float, reach_m: float,
                  out: np.ndarray | None = None) -> np.ndarray:
    """-dV_s: force -k_t dp (its magnitude capped at k_t reach_m) and torque -k_r sin(phi) axis, eqs. (5) and (19).

    The cap keeps an unreachable or blocked target from pulling without bound: past ``reach_m`` the
    spring pulls with a constant force, so the potential stays C1 and the controller passive.
    """
    d = math.sqrt(float(dp @ dp))
    scale = k_t if d <= reach_m else k_t * reach_m / d
    out = np.empty(6) if out is None else out
    np.multiply(dp, -scale, out=out[:3])
    np.multiply(e_rot, -k_r, out=out[3:])
    return out


def impedance_potential(positions, rotations, desired_positions, desired_rotations,
                        p: CartesianImpedanceParams) -> float:
    """V_imp of eq. (4), both TCPs."""
    return sum(spring_potential(positions[s] - desired_positions[s], rotations[s], desired_rotations[s],
                                p.translational_stiffness_n_per_m, p.rotational_stiffness_nm_per_rad, p.max_extension_m)
               for s in SIDES)


def stiffness_wrenches(errors: np.ndarray, p: CartesianImpedanceParams) -> np.ndarray:
    """F_k of eq. (5) for both TCPs (12)."""
    out = np.empty(12)
    for k in (0, 6):
        spring_wrench(errors[k:k + 3], errors[k + 3:k + 6], p.translational_stiffness_n_per_m,
                      p.rotational_stiffness_nm_per_rad, p.max_extension_m, out[k:k + 6])
    return out


def saturated(errors: np.ndarray, p: CartesianImpedanceParams) -> list[bool]:
    """Per TCP: is its spring stretched past ``max_extension_m`` (the target out of reach or blocked)?"""
    return [float(errors[k:k + 3] @ errors[k:k + 3]) > p.max_extension_m ** 2 for k in (0, 6)]


@dataclass(frozen=True)
class TaskModes:
    """Double diagonalization of Lambda and K_c (footnote 2): K^1/2 Lambda^-1 K^1/2 = U diag(mu) U^T.

    mu are the squared modal frequencies of the main task.  Working from Lambda^-1 = J M^-1 J^T,
    nothing is inverted but mu, floored so that a singular direction (mu -> 0, infinite task inertia)
    gets a bounded inertia and damping instead of infinite ones.
    """

    k_sqrt: np.ndarray
    u: np.ndarray
    mu: np.ndarray


def task_modes(task_inertia_inverse: np.ndarray, stiffness: np.ndarray, min_frequency: float) -> TaskModes:
    """The main task's modes from Lambda^-1 = J M^-1 J^T and the diagonal of K_c."""
    k_sqrt = np.sqrt(stiffness)
    mu, u, info = lapack.dsyevd(k_sqrt[:, None] * task_inertia_inverse * k_sqrt[None, :])
    if info != 0:
        raise np.linalg.LinAlgError(f"eigendecomposition of the task inertia failed (LAPACK info {info})")
    return TaskModes(k_sqrt, u, np.maximum(mu, min_frequency * min_frequency))


def modal_damping(modes: TaskModes, damping_ratio: float) -> np.ndarray:
    """D_c of eq. (6): 2 zeta K^1/2 U diag(mu^-1/2) U^T K^1/2, the ratio zeta in every mode."""
    scaled = modes.u * (modes.k_sqrt[:, None] / np.sqrt(np.sqrt(modes.mu)))  # K^1/2 U diag(mu^-1/4)
    return (2.0 * damping_ratio) * (scaled @ scaled.T)


def modal_task_inertia(modes: TaskModes) -> np.ndarray:
    """Lambda = (J M^-1 J^T)^-1 = K^1/2 U diag(1/mu) U^T K^1/2 (eq. 25's inverse, floored as above)."""
    scaled = modes.u * (modes.k_sqrt[:, None] / np.sqrt(modes.mu))  # K^1/2 U diag(mu^-1/2)
    return scaled @ scaled.T


def damping_wrenches(tcp_velocity: np.ndarray, damping: np.ndarray) -> np.ndarray:
    """F_d of eq. (6): -D_c xdot."""
    return -damping @ tcp_velocity
