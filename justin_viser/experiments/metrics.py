"""Response metrics over sampled signals: rise to a fraction, overshoot, settling into a band."""

from __future__ import annotations

import numpy as np


def time_to_fraction(t: np.ndarray, progress: np.ndarray, fraction: float) -> float:
    """First time ``progress`` (0 at the start, 1 at the goal) reaches ``fraction``; nan if never."""
    reached = np.flatnonzero(progress >= fraction)
    return float(t[reached[0]]) if reached.size else float("nan")


def overshoot_percent(progress: np.ndarray) -> float:
    """How far ``progress`` went past 1, in percent of the step (0 if it never did)."""
    return max(float(np.max(progress)) - 1.0, 0.0) * 100.0


def settling_time(t: np.ndarray, deviation: np.ndarray, band: float) -> float:
    """Time from ``t[0]`` after which ``deviation`` stays within ``band`` to the end; nan if it leaves it last."""
    outside = np.flatnonzero(np.abs(deviation) > band)
    if not outside.size:
        return 0.0
    if outside[-1] == len(t) - 1:
        return float("nan")
    return float(t[outside[-1] + 1] - t[0])
