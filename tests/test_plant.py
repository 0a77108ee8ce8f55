"""The MuJoCo plant: couplings, gravity balance at home, the platform's kinematic drive."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from justin_viser.plant import Plant
from justin_viser.plant.platform import wheel_contact_velocities


@pytest.fixture
def plant(robot):
    return Plant(robot)


def test_couplings_hold_under_random_torques(robot, plant, rng):
    m = robot.mj_model
    motors = [a for a in range(m.nu) if m.actuator_biastype[a] == mujoco.mjtBias.mjBIAS_NONE]
    limits = np.abs(m.actuator_ctrlrange[motors, 1])
    q = robot.qpos_of
    fingers = [
        (q(f"{s}_{f}4_joint"), q(f"{s}_{f}3_joint"))
        for s in ("right", "left")
        for f in ("1thumb", "2tip", "3middle", "4ring")
    ]
    worst_torso = worst_finger = 0.0
    for k in range(2000):
        if k % 50 == 0:  # new random torques every 50 ms
            plant.set_actuators(np.array(motors), rng.uniform(-0.2, 0.2, len(motors)) * limits)
        plant.step()
        qp = plant.data.qpos
        worst_torso = max(worst_torso, abs(qp[q("torso4_joint")] + qp[q("torso2_joint")] + qp[q("torso3_joint")]))
        worst_finger = max(worst_finger, max(abs(qp[a] - qp[b]) for a, b in fingers))
    assert worst_torso <= 1e-3
    assert worst_finger <= 1e-3


def test_home_is_within_limits_and_collision_free(robot, plant):
    m, d = robot.mj_model, plant.data
    limited = m.jnt_limited.astype(bool)
    q = robot.home[m.jnt_qposadr[limited]]
    assert np.all(q >= m.jnt_range[limited, 0]) and np.all(q <= m.jnt_range[limited, 1])
    mujoco.mj_forward(m, d)
    contacts = [
        (
            mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, c.geom1),
            mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, c.geom2),
        )
        for c in d.contact[: d.ncon]
    ]
    assert contacts == []


def test_gravity_compensation_holds_home(robot, plant):
    pm, pd = robot.pin_model, robot.pin_data()
    start = {s: plant.data.site_xpos[robot.tcp_sites[s]].copy() for s in ("right", "left")}
    drift = 0.0
    for _ in range(2000):
        g = pin.computeGeneralizedGravity(pm, pd, plant.data.qpos)
        plant.apply_joint_torques(g)
        plant.step()
        drift = max(drift, *(np.linalg.norm(plant.data.site_xpos[robot.tcp_sites[s]] - start[s]) for s in start))
    assert drift < 1e-3


def _steer_headings_world(robot, plant):
    m, d = robot.mj_model, plant.data
    out = []
    for name in robot.groups["steering"].names:
        body = m.jnt_bodyid[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)]
        x_axis = d.xmat[body].reshape(3, 3)[:, 0]
        vel = np.zeros(6)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, body, vel, 0)
        out.append((x_axis[:2], vel[3:5]))
    return out


def test_base_tracks_twist_and_wheels_roll_along_their_heading(robot, plant):
    twist = np.array([0.3, 0.2, 0.5])
    plant.command_base_velocity(twist)
    for _ in range(500):
        plant.step()
    measured = plant.base_twist()
    assert np.all(np.abs(measured - twist) <= 0.02 * np.abs(twist))
    for heading, velocity in _steer_headings_world(robot, plant):
        cos = abs(heading @ velocity) / (np.linalg.norm(heading) * np.linalg.norm(velocity))
        assert np.degrees(np.arccos(min(cos, 1.0))) < 0.5
    axes = robot.design.wheel_axes_xy(plant.data.qpos[robot.groups["legs"].qpos])
    speeds = np.linalg.norm(wheel_contact_velocities(measured, axes), axis=1)
    spin = np.abs(plant.data.qvel[robot.groups["drive"].dof]) * robot.design.wheel_radius_m
    assert np.allclose(spin, speeds, rtol=0.02)


def test_leg_extension_moves_the_wheel_not_the_base(robot, plant):
    legs = robot.groups["legs"]
    wheel = mujoco.mj_name2id(robot.mj_model, mujoco.mjtObj.mjOBJ_BODY, "front_left_wheel")
    before_wheel = plant.data.xpos[wheel].copy()
    before_base = plant.base_pose()
    lengths = plant.data.qpos[legs.qpos].copy()
    lengths[0] = robot.design.leg_travel_m[1]
    plant.command_leg_lengths(lengths)
    for _ in range(1000):
        plant.step()
    moved = plant.data.xpos[wheel] - before_wheel
    extension = robot.design.leg_travel_m[1] - robot.design.leg_home_m
    assert np.allclose(moved[:2], extension * robot.design.leg_direction("front_left"), atol=2e-3)
    assert np.linalg.norm(plant.base_pose() - before_base) < 1e-3


def test_plant_model_is_the_description_without_its_visual_geoms(robot):
    full, plant = mujoco.MjModel.from_xml_string(robot.mjcf), robot.mj_model
    assert (full.geom_group == 2).sum() > 100 and not (plant.geom_group == 2).any()
    for field in (
        "body_mass",
        "body_inertia",
        "body_ipos",
        "body_pos",
        "jnt_axis",
        "jnt_range",
        "dof_damping",
        "dof_armature",
        "actuator_gear",
        "actuator_ctrlrange",
        "eq_data",
    ):
        np.testing.assert_array_equal(getattr(plant, field), getattr(full, field), err_msg=field)
    hulls = full.geom_group == 3
    assert (plant.geom_group == 3).sum() == hulls.sum()
    np.testing.assert_array_equal(plant.geom_size[plant.geom_group == 3], full.geom_size[hulls])
