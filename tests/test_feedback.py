"""Feedback for a planner: each TCP's state (justin_viser.feedback) and what blocks it."""

import numpy as np
import pytest

from justin_viser import Simulation
from justin_viser.controller.admittance import AdmittanceParams
from justin_viser.feedback import MOVING, OUT_OF_REACH, TRACKING, FeedbackParams, blocker, classify

BRAKED = AdmittanceParams(damping=np.array([1e5, 1e5, 1e5]))  # the base barely moves: N s/m, N s/m, N m s


@pytest.fixture(scope="module")
def sim(robot):
    return Simulation(robot)


def states(sim: Simulation, side: str) -> list[str]:
    """The states TCP ``side`` went through since the last reset, in order."""
    return [state for _, s, state in sim.tcp_state_changes if s == side]


def test_classify_orders_cap_stall_motion_and_rest():
    p = FeedbackParams()
    assert classify(True, 0.5, False, 5.0, p) == OUT_OF_REACH
    assert classify(False, 0.05, True, 1.0, p) is None  # blocked: the caller names by what
    assert classify(False, 0.05, True, 0.9, p) == MOVING
    assert classify(False, 0.01, False, 0.0, p) == MOVING  # the desired frame still on its way
    assert classify(False, 0.01, True, 0.0, p) == TRACKING
    assert classify(False, 0.05, True, 0.0, p, blocked=True) is None  # a blocked TCP that jitters stays blocked
    assert classify(False, 0.01, True, 0.0, p, blocked=True) == TRACKING


def test_blocker_names_the_strongest_opponent_or_the_fallback():
    scores = {"a": 5.0, "b": -3.0, "c": -8.0}
    assert blocker(scores, own=10.0, share=0.05, fallback="contact") == "c"
    assert blocker({"a": 5.0, "b": -0.4}, own=10.0, share=0.05, fallback="contact") == "contact"
    assert blocker({}, own=10.0, share=0.05, fallback="kinematics") == "kinematics"


def test_a_reachable_target_is_moving_then_tracking(sim):
    sim.reset()
    assert sim.tcp_state("right") == TRACKING
    p, wxyz = sim.tcp_pose["right"]
    sim.set_tcp_target("right", p + [0.1, 0.0, 0.0], wxyz)
    sim.step(0.1)
    assert sim.tcp_state("right") == MOVING
    sim.step(2.0)
    assert sim.tcp_state("right") == TRACKING
    assert states(sim, "right") == [MOVING, TRACKING]
    assert sim.tcp_state("left") == TRACKING and states(sim, "left") == []


def test_a_target_5_m_up_is_out_of_reach(sim):
    sim.reset()
    p, wxyz = sim.tcp_pose["right"]
    sim.set_tcp_target("right", p + [0.0, 0.0, 5.0], wxyz)
    sim.step(6.0)
    assert sim.tcp_state("right") == OUT_OF_REACH
    assert states(sim, "right")[-1] == OUT_OF_REACH
    assert any("right TCP target out of reach" in m for m in sim.messages)


def test_a_hand_driven_into_the_chest_is_blocked_by_self_collision(robot):
    sim = Simulation(robot, admittance=BRAKED)  # braked, the base cannot back away from the hand
    _, wxyz = sim.tcp_pose["right"]
    sim.set_tcp_target("right", [0.1, -0.1, 1.0], wxyz)  # inside the chest, in front of the torso's axis
    sim.step(4.0)
    assert np.linalg.norm(sim.base_pose[:2]) < 0.01
    assert np.linalg.norm(sim.tcp_error["right"][:3]) > 0.02
    assert sim.tcp_state("right") == "blocked by self_collision_I"
    assert any("right TCP blocked by self_collision_I" in m for m in sim.messages)
    scores, own = sim.controller.opposition(0)
    assert scores["self_collision_I"] < -0.05 * own


def test_a_box_across_the_base_path_blocks_the_hands_with_platform_collision_against_them(robot):
    sim = Simulation(robot)
    try:
        sim.add_obstacle("box", "box", [0.3, 1.2, 0.6], [1.0, 0.0])  # lower than the hands, across the base's way
        for side in ("right", "left"):
            p, wxyz = sim.tcp_pose[side]
            sim.set_tcp_target(side, p + [1.0, 0.0, 0.0], wxyz)  # beyond the box, within the spring's cap
        sim.step(8.0)
        assert sim.base_pose[0] < 0.3  # the box held the base back
        assert sim.tcp_state("right").startswith("blocked by ")
        scores, own = sim.controller.opposition(0)
        # What the state names is measured, not asserted: by the time the base stops, the stretched arm is in its
        # end stops, whose opposing wrench is the larger (docs/subtasks.md); platform collision works against the
        # spring too.
        assert scores["platform_collision_I"] < -0.05 * own
    finally:
        sim.remove_obstacle("box")
