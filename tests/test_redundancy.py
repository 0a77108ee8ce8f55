"""Redundancy resolution (Sec. III-B): each subtask family does its job in closed loop, and they do not
disturb the main task when far from their limits."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from justin_viser import Simulation
from justin_viser.simulation import matrix_to_wxyz, wxyz_to_matrix

NULL_SPACE = [
    "self_collision_II",
    "platform_collision_II",
    "platform_singularity",
    "arm_singularity",
    "end_stops_II",
    "torso",
    "base",
    "damping",
]  # every subtask of eqs. (22)-(23)


@pytest.fixture
def sim(robot):
    return Simulation(robot)


def _robot_contacts(sim):
    m, d = sim.robot.mj_model, sim.plant.data
    return [
        (c.geom1, c.geom2) for c in d.contact[: d.ncon] if m.geom_contype[c.geom1] == 1 and m.geom_contype[c.geom2] == 1
    ]


def _self_collision_sweep(sim):
    """Right TCP target into the chest, then into the left forearm, then home; min hull distance and contacts."""
    scene = sim.controller.subtask("self_collision_I").scene
    home, wxyz = sim.tcp_pose["right"]
    closest, touched = np.inf, False
    for target in (np.array([0.05, 0.0, 1.30]), np.array([0.30, 0.34, 1.19]), home):
        sim.set_tcp_target("right", target, wxyz)
        for _ in range(300):
            sim.step(0.01)
            if scene.states:
                closest = min(closest, min(s.distance for s in scene.states.values()))
            touched = touched or bool(_robot_contacts(sim))
    return closest, touched


def test_self_collision_avoidance_keeps_the_arms_apart(robot):
    on = Simulation(robot)
    closest, touched = _self_collision_sweep(on)
    assert closest >= 0.01 and not touched
    off = Simulation(robot)
    off.set_subtask_enabled("self_collision_I", False)
    off.set_subtask_enabled("self_collision_II", False)
    assert _self_collision_sweep(off)[1], "without the avoidance the sweep must make contact"


def _drive_at_box(sim, seconds=12.0):
    sim.add_obstacle("box", "box", [0.5, 0.5, 0.5], [1.25, 0.0])  # its near face 1 m ahead of the base's centre
    for side in ("right", "left"):
        p, wxyz = sim.tcp_pose[side]
        sim.set_tcp_target(side, p + [2.5, 0.0, 0.0], wxyz)
    box = mujoco.mj_name2id(sim.robot.mj_model, mujoco.mjtObj.mjOBJ_GEOM, "obstacle0_box")
    hit, speeds = False, []
    for _ in range(int(seconds / 0.01)):
        sim.step(0.01)
        d = sim.plant.data
        hit = hit or any(box in (c.geom1, c.geom2) for c in d.contact[: d.ncon])
        speeds.append(np.linalg.norm(sim.plant.base_twist()[:2]))
    return hit, np.array(speeds)


def test_platform_collision_avoidance_stops_before_a_box(robot):
    on = Simulation(robot)
    hit, speeds = _drive_at_box(on)
    assert not hit
    assert on.controller.subtask("platform_collision_I").closest_m >= 0.05
    assert speeds[-300:].max() < 0.01  # settled, no oscillation in the last 3 s
    off = Simulation(robot)
    off.set_subtask_enabled("platform_collision_I", False)
    off.set_subtask_enabled("platform_collision_II", False)
    assert _drive_at_box(off)[0], "without the avoidance the base must hit the box"


def _reach_out(sim, seconds=8.0):
    pm, data = sim.robot.pin_model, sim.robot.pin_data()
    pin.framesForwardKinematics(pm, data, sim.plant.data.qpos)
    shoulder = data.oMf[pm.getFrameId("right_arm2", pin.FrameType.BODY)].translation.copy()
    _, wxyz = sim.tcp_pose["right"]
    sim.set_tcp_target("right", shoulder + [1.2, 0.0, 0.0], wxyz)
    task = sim.controller.subtask("arm_singularity")
    lowest = np.inf
    for _ in range(int(seconds / 0.01)):
        sim.step(0.01)
        ctx = type(
            "Ctx",
            (),
            {
                "terms": sim.controller.evaluator.evaluate(
                    sim.plant.data.qpos, sim.plant.data.qvel, sim.controller.admittance.mass
                ),
                "evaluator": sim.controller.evaluator,
            },
        )
        lowest = min(lowest, task.manipulability(ctx, gradient=False)[0])
    return lowest, np.linalg.norm(sim.base_pose[:2])


def test_arm_singularity_avoidance_moves_the_base_instead(robot):
    on = Simulation(robot)
    lowest, base_on = _reach_out(on)
    m0 = on.controller.subtask("arm_singularity").params.m0
    assert lowest >= 0.5 * m0
    off = Simulation(robot)
    off.set_subtask_enabled("arm_singularity", False)
    lowest_off, base_off = _reach_out(off)
    assert lowest_off < 0.5 * m0, "without the avoidance the arm stretches"
    assert base_on > base_off + 0.02


def _rotate_about_wheel(sim, rate=0.4):
    """Base and both TCP targets turned rigidly about the front-left steering axis; peak steering rate."""
    axis = sim.robot.design.wheel_axes_xy(sim.plant.leg_lengths())[0]
    tcp = {s: sim.tcp_pose[s] for s in ("right", "left")}
    peak = 0.0
    for k in range(400):
        theta = rate * min(0.01 * k, 3.0)
        c, s = np.cos(theta), np.sin(theta)
        rot = np.array([[c, -s], [s, c]])
        x, y = axis - rot @ axis
        sim.set_base_target(x, y, theta)
        turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        for side, (p, wxyz) in tcp.items():
            moved = p.copy()
            moved[:2] = axis + rot @ (p[:2] - axis)
            sim.set_tcp_target(side, moved, matrix_to_wxyz(turn @ wxyz_to_matrix(wxyz)), smooth=False)
        for _ in range(10):
            sim.step(0.001)
            if sim.time > 0.5:  # after the wheels' first alignment from rest
                peak = max(peak, float(np.abs(sim.plant.steering_rates).max()))
    return peak


def test_platform_singularity_avoidance_bounds_the_steering_rates(robot):
    on = _rotate_about_wheel(Simulation(robot))
    off_sim = Simulation(robot)
    off_sim.set_subtask_enabled("platform_singularity", False)
    off = _rotate_about_wheel(off_sim)
    assert off >= 5.0 * on


def test_end_stops_keep_the_joints_inside_their_limits(robot, rng):
    sim = Simulation(robot)
    c = sim.controller.coords
    joints = c.upper_dofs  # torso 1-4 (the coupled one included) and both arms
    lower = robot.pin_model.lowerPositionLimit[joints]
    upper = robot.pin_model.upperPositionLimit[joints]
    worst = np.inf
    for _ in range(50):
        sim.reset()
        home = {s: sim.tcp_pose[s] for s in ("right", "left")}
        for _ in range(2):
            for side, (p, wxyz) in home.items():
                axis = rng.normal(size=3)
                turn = pin.exp3(rng.uniform(0.0, 0.8) * axis / np.linalg.norm(axis))
                sim.set_tcp_target(side, p + rng.uniform(-0.35, 0.35, 3), matrix_to_wxyz(turn @ wxyz_to_matrix(wxyz)))
            for _ in range(6):
                sim.step(0.1)
                q = sim.plant.data.qpos[joints]
                worst = min(worst, float(np.min(np.minimum(q - lower, upper - q))))
    assert worst >= np.radians(1.0)


def _steady_error(sim, enabled):
    for name in NULL_SPACE:
        sim.set_subtask_enabled(name, enabled)
    p, wxyz = sim.tcp_pose["right"]
    target = p + [0.08, -0.05, 0.05]
    sim.set_tcp_target("right", target, wxyz)
    sim.step(4.0)
    return sim.tcp_pose["right"][0] - target


def test_null_space_subtasks_do_not_disturb_the_main_task(robot):
    with_tasks = _steady_error(Simulation(robot), True)
    without = _steady_error(Simulation(robot), False)
    assert np.linalg.norm(with_tasks - without) < 1e-3


def test_paper_trajectory_returns_with_a_different_configuration(sim):
    p0, wxyz = sim.tcp_pose["right"]
    q0 = sim.plant.data.qpos.copy()
    sim.set_tcp_target("right", p0 + [1.0, 0.0, 0.0], wxyz)
    sim.step(6.0)
    assert np.linalg.norm(sim.tcp_pose["right"][0] - (p0 + [1.0, 0.0, 0.0])) < 0.01
    sim.set_tcp_target("right", p0, wxyz)
    sim.step(8.0)
    p, w = sim.tcp_pose["right"]
    assert np.linalg.norm(p - p0) < 5e-3
    assert min(np.linalg.norm(w - wxyz), np.linalg.norm(w + wxyz)) < 0.01
    upper = sim.controller.coords.upper_q_index
    assert np.linalg.norm(sim.plant.data.qpos[upper] - q0[upper]) > 0.2
    for name in sim.subtask_names:
        assert f"subtask_{name}" in sim.log
        assert np.all(np.isfinite(sim.log[f"subtask_{name}"]))
    for addend in ("cart", "ca_I", "null"):
        assert np.all(np.isfinite(sim.log[f"addend_{addend}"]))
