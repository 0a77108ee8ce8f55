"""One evaluation of the controller's rigid-body model per cycle: TCP frames, eq. (7)'s Jacobian, M, g."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
import pinocchio as pin
from scipy.linalg import lapack

from ..robot import SIDES, Robot
from .coordinates import N_BASE, N_CONTROLLED, UPPER, Coordinates


@dataclass
class ModelTerms:
    """Everything the control laws read in one cycle (world frame, controlled coordinates)."""

    q: np.ndarray  # model configuration (nq)
    velocity: np.ndarray  # controlled velocities (20): base twist in base frame, torso 1-3, arms
    tcp_position: dict[str, np.ndarray]
    tcp_rotation: dict[str, np.ndarray]
    jacobian: np.ndarray  # 12 x 20, eq. (7): rows right TCP (v, w), left TCP (v, w)
    inertia_upper: np.ndarray  # M_qq (17 x 17), torso coupling folded in
    inertia_upper_inverse: np.ndarray
    gravity_model: np.ndarray  # g(q) over all model dofs (hands included)
    gravity_upper: np.ndarray  # g_q (17)
    stamp: int = 0  # counts evaluations: what was computed from these terms can be recognized


def _spd_inverse(matrix: np.ndarray) -> np.ndarray:
    """Inverse of a symmetric positive definite matrix by Cholesky (LAPACK potrf, then potrs on the identity)."""
    factor, info = lapack.dpotrf(matrix)
    if info == 0:
        inverse, info = lapack.dpotrs(factor, _identity(len(matrix)))
    if info != 0:
        raise np.linalg.LinAlgError(f"the upper body's inertia is not positive definite (LAPACK info {info})")
    return inverse


@cache
def _identity(n: int) -> np.ndarray:
    return np.eye(n)


class ModelEvaluator:
    """Runs Pinocchio once per cycle on the full model and reduces it to the controlled coordinates."""

    def __init__(self, robot: Robot, coords: Coordinates):
        self.robot, self.coords = robot, coords
        self.model = robot.pin_model
        self.data = robot.pin_data()
        self._tcp = [robot.tcp_frames[s] for s in SIDES]
        self._s = coords.upper_fold
        # Read each (i, j) of the upper-body block from above the diagonal, which crba always fills.
        # Entry (r, c) of M is element c * nv + r of the flat M^T, a view (Pinocchio stores M column-major).
        rows, cols = np.meshgrid(coords.upper_dofs, coords.upper_dofs, indexing="ij")
        self._m_flat = (np.maximum(rows, cols) * coords.nv + np.minimum(rows, cols)).ravel()
        self._m_shape = rows.shape
        self._j6 = np.empty((12, robot.mj_model.nv))
        self._stamp = 0

    def evaluate(self, q: np.ndarray, qvel: np.ndarray) -> ModelTerms:
        """Model terms at configuration ``q`` and model velocity ``qvel``."""
        m, d, c = self.model, self.data, self.coords
        self._stamp += 1
        pin.crba(m, d, q, pin.Convention.WORLD)  # also fills the joint placements and Jacobians (data.oMi, data.J)
        pos, rot = {}, {}
        for k, (side, frame) in enumerate(zip(SIDES, self._tcp)):
            placement = pin.updateFramePlacement(m, d, frame)
            pos[side], rot[side] = placement.translation.copy(), placement.rotation.copy()
            self._j6[6 * k:6 * k + 6] = pin.getFrameJacobian(m, d, frame, pin.LOCAL_WORLD_ALIGNED)
        jac = c.controlled_jacobian(self._j6, q)
        inertia = self._s.T @ d.M.T.ravel().take(self._m_flat).reshape(self._m_shape) @ self._s
        gravity = pin.computeGeneralizedGravity(m, d, q).copy()
        return ModelTerms(
            q=q.copy(),
            velocity=c.controlled_velocity(qvel, q),
            tcp_position=pos,
            tcp_rotation=rot,
            jacobian=jac,
            inertia_upper=inertia,
            inertia_upper_inverse=_spd_inverse(inertia),
            gravity_model=gravity,
            gravity_upper=self._s.T @ gravity[c.upper_dofs],
            stamp=self._stamp,
        )


def inverse_inertia(terms: ModelTerms, base_mass: np.ndarray) -> np.ndarray:
    """M^-1 of Assumption 2: block-diagonal, the virtual platform inertia M_b and the upper body's M_qq."""
    out = np.zeros((N_CONTROLLED, N_CONTROLLED))
    out[_BASE_DIAGONAL] = 1.0 / base_mass
    out[UPPER, UPPER] = terms.inertia_upper_inverse
    return out


_BASE_DIAGONAL = (np.arange(N_BASE), np.arange(N_BASE))
