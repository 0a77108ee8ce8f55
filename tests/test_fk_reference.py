"""The project's description reproduces the public model's TCP kinematics (recorded numbers)."""

from pathlib import Path

import numpy as np
import pinocchio as pin

DATA = Path(__file__).parent / "data" / "public_model_tcp_fk.npz"


def test_tcp_kinematics_match_the_public_model(robot):
    ref = np.load(DATA)
    pm, pd = robot.pin_model, robot.pin_data()
    base = pm.getFrameId("base_link", pin.FrameType.BODY)
    index = [robot.qpos_of(str(n)) for n in ref["joint_names"]]
    worst_pos = worst_rot = 0.0
    for k, q_ref in enumerate(ref["q"]):
        q = robot.home.copy()
        q[index] = q_ref
        pin.framesForwardKinematics(pm, pd, q)
        for side in ("right", "left"):
            pose = (pd.oMf[base].inverse() * pd.oMf[robot.tcp_frames[side]]).homogeneous
            worst_pos = max(worst_pos, np.linalg.norm(pose[:3, 3] - ref[side][k][:3, 3]))
            worst_rot = max(worst_rot, np.abs(pose[:3, :3] - ref[side][k][:3, :3]).max())
    assert len(ref["q"]) >= 100
    assert worst_pos <= 1e-3
    assert worst_rot <= 1e-3
