"""Dynamically consistent null-space projection, eqs. (24)-(25) with A = M^-1."""

from __future__ import annotations

import numpy as np


def null_space_projector(jacobian: np.ndarray, inertia_inverse: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """N(J) = I - J^T (J^+)^T of eq. (24), J^+ = M^-1 J^T (J M^-1 J^T)^-1 the inertia-weighted inverse of eq. (25)."""
    return np.eye(jacobian.shape[1]) - jacobian.T @ lam @ jacobian @ inertia_inverse
