"""Feedback for a planner, which the paper names as future work: per TCP, what the hand is doing and why.

A TCP is ``tracking`` when it holds its target (the desired frame arrived, the position error within
``error_m``), ``moving`` while it is on its way, ``out of reach`` while its spring of eq. (5) pulls
at its cap, and ``blocked by <what>`` when its error has stayed above ``error_m`` for
``blocked_after_s`` while the hand stood still.  What blocks it is the subtask whose torque works
most against the TCP's spring, as a wrench at the TCPs through eq. (25)'s inertia-weighted inverse
(WholeBodyController.opposition), or, if none does, what remains: a contact with an obstacle, a push,
the joint torque limits, or the kinematics.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

TRACKING, MOVING, OUT_OF_REACH = "tracking", "moving", "out of reach"
BLOCKED = "blocked by "
CONTACT, PUSH, TORQUE_LIMITS, KINEMATICS = "contact", "a push", "torque limits", "kinematics"  # if no subtask blocks


def state_names(subtask_names: list[str]) -> list[str]:
    """Every state a TCP can be in, in a fixed order (the app's snapshot sends a state as its index)."""
    causes = (*subtask_names, CONTACT, PUSH, TORQUE_LIMITS, KINEMATICS)
    return [TRACKING, MOVING, OUT_OF_REACH] + [BLOCKED + cause for cause in causes]


@dataclass
class FeedbackParams:
    """When a TCP counts as off its frame, as standing still, and as blocked; how often the states are updated."""

    error_m: float = 0.02
    stopped_speed_mps: float = 0.01
    moving_again_mps: float = 0.05  # a blocked TCP is moving again above this speed (below it, jitter)
    blocked_after_s: float = 1.0
    period_s: float = 0.01
    opposing_share: float = 0.05  # a subtask blocks if its F_s . F_k is below -5 % of the spring's own F_k . F_k


def blocker(scores: dict[str, float], own: float, share: float, fallback: str) -> str:
    """The subtask that works most against the main task (the most negative score, if below -share x ``own``, the
    spring's own score), else ``fallback``."""
    name = min(scores, key=scores.get, default=None)
    if name is not None and scores[name] < -share * own:
        return name
    return fallback


def classify(
    capped: bool, error_m: float, arrived: bool, stopped_s: float, p: FeedbackParams, blocked: bool = False
) -> str | None:
    """The state of one TCP, or None for blocked (whose reason the caller names); a TCP ``blocked`` before stays so
    until its error is within bounds or it moves again (the hand jitters against what blocks it)."""
    if capped:
        return OUT_OF_REACH
    if error_m > p.error_m and (stopped_s >= p.blocked_after_s or blocked):
        return None
    if error_m > p.error_m or not arrived:
        return MOVING
    return TRACKING


class TcpFeedback:
    """The states of the TCPs, updated every ``period_s``; ``update`` returns the changes."""

    def __init__(self, sides: tuple[str, ...], params: FeedbackParams | None = None):
        self.sides = sides
        self.params = params or FeedbackParams()
        self.reset()

    def reset(self) -> None:
        """At rest on the targets."""
        self.states = {side: TRACKING for side in self.sides}
        self._stopped_since = {side: None for side in self.sides}
        self._last: tuple[float, np.ndarray] | None = None

    def due(self, time: float) -> bool:
        """Whether an update is due at ``time``."""
        return self._last is None or time - self._last[0] >= self.params.period_s - 1e-9

    def update(
        self,
        time: float,
        positions: np.ndarray,
        errors: np.ndarray,
        arrived: list[bool],
        capped: list[bool],
        reason: Callable[[int], str],
    ) -> list[tuple[str, str]]:
        """New states from the TCP positions (sides x 3), their errors of eq. (5) (6 per side), whether each desired
        frame has arrived and each spring is at its cap; ``reason(k)`` names what blocks TCP k.  Returns (side, state)
        of each change."""
        p = self.params
        if self._last is None:
            speeds = np.zeros(len(self.sides))
        else:
            speeds = np.linalg.norm(positions - self._last[1], axis=1) / max(time - self._last[0], 1e-9)
        self._last = (time, positions.copy())
        changes = []
        for k, side in enumerate(self.sides):
            error = float(np.linalg.norm(errors[6 * k : 6 * k + 3]))
            blocked = self.states[side].startswith(BLOCKED) and speeds[k] < p.moving_again_mps
            still = error > p.error_m and speeds[k] < p.stopped_speed_mps
            if not still:
                self._stopped_since[side] = None
            elif self._stopped_since[side] is None:
                self._stopped_since[side] = time
            since = self._stopped_since[side]
            state = classify(capped[k], error, arrived[k], 0.0 if since is None else time - since, p, blocked)
            if state is None:
                state = self.states[side] if blocked else BLOCKED + reason(k)
            if state != self.states[side]:
                changes.append((side, state))
            self.states[side] = state
        return changes
