"""What the overlays draw (justin_viser.controller.views through Simulation): collision pairs, the ICR, joint ranges."""

import coal
import numpy as np
import pinocchio as pin
import pytest

from justin_viser import Simulation
from justin_viser.controller.subtasks.base import Level


@pytest.fixture(scope="module")
def sim(robot):
    return Simulation(robot)


def test_hands_driven_toward_each_other_show_their_pair_with_witness_points_on_the_hulls(sim, robot):
    sim.reset()
    assert sim.collision_pairs == []
    right, wxyz = sim.tcp_pose["right"]
    left = sim.tcp_pose["left"][0]
    middle = 0.5 * (right + left)
    sim.set_tcp_target("right", middle + [0.0, -0.03, 0.0], wxyz)
    sim.set_tcp_target("left", middle + [0.0, 0.03, 0.0], wxyz)
    sim.step(2.0)
    pairs = {pair.links: pair for pair in sim.collision_pairs}
    assert ("right_hand", "left_hand") in pairs, list(pairs)
    hands = pairs["right_hand", "left_hand"]
    assert hands.level is Level.TOP and hands.force_n > 0.0
    assert np.linalg.norm(hands.points[1] - hands.points[0]) == pytest.approx(hands.distance_m, abs=1e-3)
    # Each end lies on its hull: coal's distance from a point (a sphere of no radius) to the hull, placed by an
    # independent forward kinematics of the plant's configuration, is zero within 1 mm.
    data = robot.pin_model.createData()
    pin.forwardKinematics(robot.pin_model, data, sim.plant.data.qpos.copy())
    scene = sim.subtask("self_collision_I").scene
    request, point = coal.DistanceRequest(), coal.Sphere(0.0)
    for name, end in zip(hands.links, hands.points):
        body = scene.bodies[name]
        placement = data.oMi[body.joint]
        result = coal.DistanceResult()
        gap = coal.distance(
            body.geometry,
            coal.Transform3s(placement.rotation, placement.translation),
            point,
            coal.Transform3s(np.eye(3), end),
            request,
            result,
        )
        assert abs(gap) < 1e-3, f"the witness point on {name} is {gap * 1e3:.2f} mm off its hull"


def test_the_icr_is_where_the_commanded_twist_leaves_the_floor_at_rest(sim):
    sim.reset()
    assert sim.icr is None  # at rest: no rotation, no centre
    x, y, theta = sim.base_pose
    sim.set_base_target(x + 0.3, y + 0.2, theta + 0.6)
    sim.step(0.5)
    vx, vy, w = sim.base_velocity
    assert abs(w) > 0.01
    icr = sim.icr
    x, y, theta = sim.base_pose
    c, s = np.cos(theta), np.sin(theta)
    z = np.array([[c, s], [-s, c]]) @ (icr - [x, y])  # in the base frame
    np.testing.assert_allclose(z, [-vy / w, vx / w], atol=1e-9)
    np.testing.assert_allclose([vx - w * z[1], vy + w * z[0]], 0.0, atol=1e-9)  # the twist's point at rest


def test_joint_ranges_hold_every_limited_upper_body_joint_and_the_zones(sim):
    sim.reset()
    ranges = sim.joint_ranges
    assert [j.name for j in ranges][:3] == ["torso1_joint", "torso2_joint", "torso3_joint"]
    assert len(ranges) == 18  # torso 1-4, both arms
    for j in ranges:
        assert j.lower <= j.position <= j.upper
        assert set(j.zones) == {Level.TOP, Level.NULL}
    sim.set_subtask_enabled("end_stops_I", False)
    try:
        assert set(sim.joint_ranges[0].zones) == {Level.NULL}
    finally:
        sim.set_subtask_enabled("end_stops_I", True)


def test_manipulability_per_arm_at_home(sim):
    sim.reset()
    sim.step(0.01)
    m = sim.manipulability
    assert m["right"] == pytest.approx(m["left"], rel=1e-3)  # home is symmetric
    assert m["right"] * m["left"] == pytest.approx(0.0128, rel=0.02)  # m_kin at home (ArmSingularityParams)
