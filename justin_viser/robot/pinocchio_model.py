"""The controller's rigid-body model: a Pinocchio model built from the compiled MuJoCo model.

Building it from ``MjModel`` (not from a second file) keeps one source of truth: every placement,
axis, mass, inertia and armature is the number MuJoCo simulates with, so the plant and the
controller's model agree to rounding.  Joint order is MuJoCo's, so ``q`` and ``v`` indices are the
same in both (every joint here has one degree of freedom).
"""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin

_AXES = {(1.0, 0.0, 0.0): "X", (0.0, 1.0, 0.0): "Y", (0.0, 0.0, 1.0): "Z"}


def _se3(pos: np.ndarray, wxyz: np.ndarray) -> pin.SE3:
    quat = pin.Quaternion(float(wxyz[0]), float(wxyz[1]), float(wxyz[2]), float(wxyz[3]))
    return pin.SE3(quat.normalized().matrix(), np.asarray(pos, dtype=float).copy())


def _joint_model(kind: int, axis: np.ndarray):
    """Pinocchio joint for a MuJoCo hinge or slide about ``axis`` (body frame)."""
    key = tuple(float(a) for a in np.round(axis, 15))
    aligned = _AXES.get(key)
    if kind == mujoco.mjtJoint.mjJNT_HINGE:
        return getattr(pin, f"JointModelR{aligned}")() if aligned else pin.JointModelRevoluteUnaligned(axis)
    if kind == mujoco.mjtJoint.mjJNT_SLIDE:
        return getattr(pin, f"JointModelP{aligned}")() if aligned else pin.JointModelPrismaticUnaligned(axis)
    raise ValueError(f"joint type {kind} has no counterpart here (only hinges and slides)")


def _inertia(m: mujoco.MjModel, body: int) -> pin.Inertia:
    rot = _se3(np.zeros(3), m.body_iquat[body]).rotation
    return pin.Inertia(float(m.body_mass[body]), m.body_ipos[body].copy(), rot @ np.diag(m.body_inertia[body]) @ rot.T)


def build_pinocchio_model(m: mujoco.MjModel) -> pin.Model:
    """Pinocchio model of every MuJoCo body (BODY frames) and site (OP frames), in MuJoCo's joint order."""
    model = pin.Model()
    model.name = "rollin_justin"
    # body -> (parent joint id, body placement in that joint's frame, frame id)
    where: dict[int, tuple[int, pin.SE3, int]] = {0: (0, pin.SE3.Identity(), 0)}
    for body in range(1, m.nbody):
        jid, placement, parent_frame = where[int(m.body_parentid[body])]
        placement = placement * _se3(m.body_pos[body], m.body_quat[body])
        for j in range(m.body_jntadr[body], m.body_jntadr[body] + m.body_jntnum[body]):
            if np.any(m.jnt_pos[j] != 0.0):
                raise ValueError(f"joint {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j)} is off its body origin")
            name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j)
            jid = model.addJoint(jid, _joint_model(m.jnt_type[j], m.jnt_axis[j].copy()), placement, name)
            dof = m.jnt_dofadr[j]
            model.armature[model.joints[jid].idx_v] = m.dof_armature[dof]
            if m.jnt_limited[j]:
                model.lowerPositionLimit[model.joints[jid].idx_q] = m.jnt_range[j, 0]
                model.upperPositionLimit[model.joints[jid].idx_q] = m.jnt_range[j, 1]
            parent_frame = model.addJointFrame(jid, parent_frame)
            placement = pin.SE3.Identity()
        model.appendBodyToJoint(jid, _inertia(m, body), placement)
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, body)
        frame = model.addFrame(pin.Frame(name, jid, parent_frame, placement, pin.FrameType.BODY))
        where[body] = (jid, placement, frame)
    for site in range(m.nsite):
        jid, placement, frame = where[int(m.site_bodyid[site])]
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_SITE, site)
        model.addFrame(
            pin.Frame(name, jid, frame, placement * _se3(m.site_pos[site], m.site_quat[site]), pin.FrameType.OP_FRAME)
        )
    for a in range(m.nu):
        if (
            m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT
            and m.actuator_gaintype[a] == mujoco.mjtGain.mjGAIN_FIXED
            and m.actuator_biastype[a] == mujoco.mjtBias.mjBIAS_NONE
        ):
            dof = m.jnt_dofadr[m.actuator_trnid[a, 0]]
            model.effortLimit[dof] = float(np.max(np.abs(m.actuator_ctrlrange[a])))
    model.gravity.linear = m.opt.gravity.copy()
    return model
