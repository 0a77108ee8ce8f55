"""Pinocchio (the controller's model) and MuJoCo (the plant) describe the same robot."""

import mujoco
import numpy as np
import pinocchio as pin
from conftest import random_configuration


def _upper_body_dofs(robot):
    g = robot.groups
    return np.concatenate([g["torso_all"].dof, g["arms"].dof, g["hands"].dof, g["finger_distal"].dof, g["neck"].dof])


def test_poses_mass_matrix_and_gravity_agree(robot, rng):
    m, pm = robot.mj_model, robot.pin_model
    d, pd = mujoco.MjData(m), robot.pin_data()
    upper = _upper_body_dofs(robot)
    body_frames = [
        pm.getFrameId(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b), pin.FrameType.BODY) for b in range(1, m.nbody)
    ]
    for _ in range(25):
        q = random_configuration(robot, rng)
        d.qpos[:] = q
        mujoco.mj_forward(m, d)
        pin.framesForwardKinematics(pm, pd, q)
        for b, f in zip(range(1, m.nbody), body_frames):
            assert np.abs(pd.oMf[f].translation - d.xpos[b]).max() <= 1e-9
            assert np.abs(pd.oMf[f].rotation - d.xmat[b].reshape(3, 3)).max() <= 1e-9
        for side in ("right", "left"):
            site = robot.tcp_sites[side]
            tcp = pd.oMf[robot.tcp_frames[side]]
            assert np.abs(tcp.translation - d.site_xpos[site]).max() <= 1e-9
            assert np.abs(tcp.rotation - d.site_xmat[site].reshape(3, 3)).max() <= 1e-9
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, full)
        mp = pin.crba(pm, pd, q)
        mp = np.triu(mp) + np.triu(mp, 1).T
        block_mj, block_pin = full[np.ix_(upper, upper)], mp[np.ix_(upper, upper)]
        assert np.abs(block_mj - block_pin).max() <= 1e-6 * np.abs(block_mj).max()
        g_pin = pin.computeGeneralizedGravity(pm, pd, q)
        assert np.abs(d.qfrc_bias[upper] - g_pin[upper]).max() <= 1e-6 * np.abs(g_pin[upper]).max()


def test_table_one_actuated_groups(robot):
    """Torso 3, arms 14, hands 24, neck 2, platform 8 (steer + drive): the paper's 51, plus 4 legs."""
    g = robot.groups
    counts = {k: len(g[k].actuators) for k in ("torso", "arms", "hands", "neck", "wheels", "legs")}
    assert counts == {"torso": 3, "arms": 14, "hands": 24, "neck": 2, "wheels": 8, "legs": 4}
    assert sum(counts.values()) - counts["legs"] == 51
    # every actuator belongs to exactly one group (the base's three are the platform's velocity servos)
    all_groups = np.concatenate([g[k].actuators for k in ("torso", "arms", "hands", "neck", "wheels", "legs", "base")])
    assert sorted(all_groups) == list(range(robot.mj_model.nu))
    m = robot.mj_model
    for name in ("torso4_joint", "right_1thumb4_joint", "left_4ring4_joint"):
        assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, name) == -1, f"{name} is passive"


def test_limits_from_the_table(robot):
    from justin_viser.robot import table

    m = robot.mj_model
    for row in table.JOINTS:
        if row.kind != "hinge":
            continue
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, row.name)
        assert np.allclose(m.jnt_range[j], (row.lower_rad, row.upper_rad))
        a = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, row.name)
        if a >= 0 and not row.name.startswith("head"):
            assert np.allclose(m.actuator_ctrlrange[a], (-row.effort_nm, row.effort_nm))


def test_masses(robot):
    m = robot.mj_model
    base = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "base_link")
    torso1 = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "torso1")
    upper = m.body_subtreemass[torso1]
    platform = m.body_subtreemass[base] - upper
    assert abs(platform - 145.0) < 1.0
    assert 44.0 < upper < 55.0
