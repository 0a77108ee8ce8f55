"""Dynamically consistent null-space projection, eqs. (24)-(25) with A = M^-1."""

from __future__ import annotations

import numpy as np

from ..compiled import kernel


@kernel
def null_space_torque(
    tau0: np.ndarray, jacobian: np.ndarray, inertia_inverse: np.ndarray, lam: np.ndarray
) -> np.ndarray:
    """N(J) tau0 with N(J) = I - J^T (J^+)^T of eq. (24), J^+ = M^-1 J^T Lambda the inertia-weighted inverse of
    eq. (25).

    Applied as tau0 - J^T (Lambda (J (M^-1 tau0))): four matrix-vector products, N itself is never formed.
    """
    return tau0 - (lam @ (jacobian @ (inertia_inverse @ tau0))) @ jacobian
