"""The paper's three experiments (Sec. IV) as scripted sequences in simulated time, played from home; and one that
shows the subtasks at work."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..simulation import Simulation

Script = list[tuple[float, Callable[[Simulation], None]]]  # (simulated seconds after the start, action)

STEP_M = 0.2
TRAJECTORY_M = 1.0
TRAJECTORY_BACK_S = 5.0  # 1 m at 0.4 m/s and 0.8 m/s^2 takes 3 s; rest before coming back
PUSH_N = 40.0
PUSH_TIMES_S = (1.0, 5.0)
PUSH_DURATION_S = 0.5
PUSH_DIRECTION = np.array([-1.0, 0.0, 0.0])  # against the hand, towards the robot
HANDS_GAP_M = 0.06  # the hands' targets this far apart: closer than the hands' hulls allow
BASE_TURN = (0.3, 0.3, 1.6)  # the base's target relative to home: x, y (m), theta (rad)
HANDS_AFTER_S = 4.0


def step(sim: Simulation) -> Script:
    """Fig. 4: the right TCP's desired frame jumps 0.2 m forward."""
    p, wxyz = sim.tcp_target["right"]
    return [(0.0, lambda s: s.set_tcp_target("right", p + [STEP_M, 0.0, 0.0], wxyz, smooth=False))]


def trajectory(sim: Simulation) -> Script:
    """Figs. 5-6: the right TCP 1 m forward along a smooth trajectory, then back."""
    p, wxyz = sim.tcp_target["right"]
    return [
        (0.0, lambda s: s.set_tcp_target("right", p + [TRAJECTORY_M, 0.0, 0.0], wxyz)),
        (TRAJECTORY_BACK_S, lambda s: s.set_tcp_target("right", p, wxyz)),
    ]


def push(sim: Simulation) -> Script:
    """Fig. 7: 40 N on the right TCP for 0.5 s at t = 1 s and t = 5 s."""
    return [(t, lambda s: s.push("right_tcp", PUSH_N * PUSH_DIRECTION, PUSH_DURATION_S)) for t in PUSH_TIMES_S]


def subtasks(sim: Simulation) -> Script:
    """The base turns toward a target, then the hands are driven toward each other: the ICR of the turning base stays
    off the steering axes (eqs. 14-16), self-collision avoidance keeps the hands apart (eq. 9)."""
    (right, wxyz), left = sim.tcp_target["right"], sim.tcp_target["left"][0]
    middle, gap = 0.5 * (right + left), np.array([0.0, 0.5 * HANDS_GAP_M, 0.0])
    x, y, theta = sim.base_pose + BASE_TURN
    return [
        (0.0, lambda s: s.set_base_target(x, y, theta)),
        (HANDS_AFTER_S, lambda s: s.set_tcp_target("right", middle - gap, wxyz)),
        (HANDS_AFTER_S, lambda s: s.set_tcp_target("left", middle + gap, wxyz)),
    ]


SCENARIOS: dict[str, Callable[[Simulation], Script]] = {
    "step": step,
    "trajectory": trajectory,
    "push": push,
    "subtasks": subtasks,
}


def named(name: str) -> Callable[[Simulation], Script]:
    """The scenario called ``name``."""
    if name not in SCENARIOS:
        raise ValueError(f"unknown scenario {name!r}; have {list(SCENARIOS)}")
    return SCENARIOS[name]


class Player:
    """Plays one scenario's script against simulated time."""

    def __init__(self) -> None:
        self.script: Script = []
        self.start = 0.0

    def play(self, sim: Simulation, scenario: Callable[[Simulation], Script]) -> None:
        """Start a scenario now (the caller resets the simulation first)."""
        self.script, self.start = scenario(sim), sim.time

    def stop(self) -> None:
        """Drop what is left of the script."""
        self.script = []

    def run_due(self, sim: Simulation) -> None:
        """Carry out every action whose time has come."""
        while self.script and self.script[0][0] <= sim.time - self.start:
            self.script.pop(0)[1](sim)
