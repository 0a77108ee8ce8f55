"""Justin's robot description: one MJCF, loaded by MuJoCo (plant), Pinocchio (controller), coal and viser.

``load()`` is the entry point::

    robot = load()
    robot.mj_model, robot.pin_model, robot.pin_data(), robot.groups["arms"].qpos, robot.home
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache, cached_property
from pathlib import Path

import coal
import mujoco
import numpy as np
import pinocchio as pin
import trimesh

from . import table
from .base_design import CORNERS, BaseDesign
from .home import HOME_JOINTS
from .mjcf import PlantParams, build_mjcf, without_visuals
from .pinocchio_model import build_pinocchio_model

MESH_DIR = Path(__file__).resolve().parents[1] / "meshes"  # package data, made by justin_viser.robot.meshes
SIDES = table.SIDES
_FINGERS = ("1thumb", "2tip", "3middle", "4ring")


@dataclass(frozen=True)
class JointGroup:
    """Joints of one subsystem and where they live: MuJoCo qpos/dof (= Pinocchio q/v) and actuators."""

    names: tuple[str, ...]
    qpos: np.ndarray
    dof: np.ndarray
    actuators: np.ndarray

    def __len__(self) -> int:
        return len(self.names)


@dataclass(frozen=True)
class Hull:
    """One link's convex collision hull: coal geometry in the link frame, and that frame's ids."""

    link: str
    geometry: coal.ConvexBase
    vertices: np.ndarray
    pin_frame: int
    mj_body: int


@dataclass(frozen=True)
class Robot:
    """Everything loaded from the one description."""

    mjcf: str  # the whole description, visual geoms included (for MuJoCo's viewer and renderer)
    mj_model: mujoco.MjModel  # the plant: the same without visual-only geoms (mjcf.without_visuals)
    pin_model: pin.Model
    groups: dict[str, JointGroup]
    tcp_frames: dict[str, int]
    tcp_sites: dict[str, int]
    hulls: tuple[Hull, ...]
    home: np.ndarray
    torso_coupling: np.ndarray
    design: BaseDesign
    params: PlantParams
    mesh_dir: Path
    joint_names: tuple[str, ...] = field(default=())

    def pin_data(self) -> pin.Data:
        """Fresh Pinocchio data for this model."""
        return self.pin_model.createData()

    @cached_property
    def coupling_fold(self) -> np.ndarray:
        """T^T (nv x nv): maps joint torques to those the actuated joints see (a passive joint's share goes to its
        drivers)."""
        fold = np.eye(self.mj_model.nv)
        for passive, terms in table.COUPLINGS.items():
            p = self.dof_of(passive)
            fold[p, p] = 0.0
            for joint, factor in terms:
                fold[self.dof_of(joint), p] = factor
        return fold

    def dof_of(self, name: str) -> int:
        """Dof (qvel and Pinocchio v) index of a joint."""
        return int(self.mj_model.jnt_dofadr[self._joint_id(name)])

    def qpos_of(self, name: str) -> int:
        """qpos (and Pinocchio q) index of a joint."""
        return int(self.mj_model.jnt_qposadr[self._joint_id(name)])

    def _joint_id(self, name: str) -> int:
        return mujoco.mj_name2id(self.mj_model, mujoco.mjtObj.mjOBJ_JOINT, name)


def motor_dofs(m: mujoco.MjModel) -> tuple[np.ndarray, np.ndarray]:
    """Torque motors (actuator ids) and the dofs they drive."""
    ids = [
        a
        for a in range(m.nu)
        if m.actuator_biastype[a] == mujoco.mjtBias.mjBIAS_NONE and m.actuator_gainprm[a, 0] == 1.0
    ]
    return np.array(ids, dtype=int), m.jnt_dofadr[m.actuator_trnid[ids, 0]].copy()


def _group(m: mujoco.MjModel, names: list[str]) -> JointGroup:
    jids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in names]
    if min(jids) < 0:
        raise KeyError(f"unknown joint among {names}")
    acts = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in names]
    return JointGroup(
        tuple(names),
        m.jnt_qposadr[jids].copy(),
        m.jnt_dofadr[jids].copy(),
        np.array([a for a in acts if a >= 0], dtype=int),
    )


def _groups(m: mujoco.MjModel) -> dict[str, JointGroup]:
    """Table I's subsystems (actuated joints), the passive coupled joints, and the platform's parts."""
    arm = {s: [f"{s}_arm{i}_joint" for i in range(1, 8)] for s in SIDES}
    hand = {s: [f"{s}_{f}{i}_joint" for f in _FINGERS for i in (1, 2, 3)] for s in SIDES}
    names = {
        "base": ["base_x", "base_y", "base_yaw"],
        "torso": ["torso1_joint", "torso2_joint", "torso3_joint"],
        "torso_all": ["torso1_joint", "torso2_joint", "torso3_joint", "torso4_joint"],
        "right_arm": arm["right"],
        "left_arm": arm["left"],
        "arms": arm["right"] + arm["left"],
        "right_hand": hand["right"],
        "left_hand": hand["left"],
        "hands": hand["right"] + hand["left"],
        "finger_distal": [f"{s}_{f}4_joint" for s in SIDES for f in _FINGERS],
        "neck": ["head1_joint", "head2_joint"],
        "legs": [f"{c}_leg_joint" for c in CORNERS],
        "steering": [f"{c}_steer_joint" for c in CORNERS],
        "drive": [f"{c}_wheel_joint" for c in CORNERS],
        "wheels": [f"{c}_steer_joint" for c in CORNERS] + [f"{c}_wheel_joint" for c in CORNERS],
        "coupled": list(table.COUPLINGS),
    }
    return {k: _group(m, v) for k, v in names.items()}


def torso_coupling_matrix() -> np.ndarray:
    """T (4 x 3): the four torso joint angles from the three actuated ones, q_torso = T theta."""
    actuated = ("torso1_joint", "torso2_joint", "torso3_joint")
    t = np.zeros((4, 3))
    t[:3] = np.eye(3)
    for joint, factor in table.COUPLINGS["torso4_joint"]:
        t[3, actuated.index(joint)] = factor
    return t


def _hulls(m: mujoco.MjModel, pm: pin.Model, mesh_dir: Path) -> tuple[Hull, ...]:
    out = []
    for path in sorted((mesh_dir / "collision").glob("*.stl")):
        mesh = trimesh.load_mesh(path, process=True)
        verts = np.asarray(mesh.vertices, dtype=float)
        points = coal.StdVec_Vec3s()
        points.extend(list(verts))
        geometry = coal.Convex.convexHull(points, False, None)
        out.append(
            Hull(
                path.stem,
                geometry,
                verts,
                pm.getFrameId(path.stem, pin.FrameType.BODY),
                mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, path.stem),
            )
        )
    return tuple(out)


def home_qpos(m: mujoco.MjModel, design: BaseDesign) -> np.ndarray:
    """Fig. 5 (left): elbows bent, hands in front of the chest, couplings satisfied."""
    q = m.qpos0.copy()
    joints = dict(HOME_JOINTS)
    for passive, terms in table.COUPLINGS.items():
        joints[passive] = sum(f * joints.get(j, 0.0) for j, f in terms)
    for c in CORNERS:
        joints[f"{c}_leg_joint"] = design.leg_home_m
    for name, value in joints.items():
        q[m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)]] = value
    return q


@cache
def load(mesh_dir: Path = MESH_DIR, design: BaseDesign = BaseDesign(), params: PlantParams = PlantParams()) -> Robot:
    """Load Justin: the MuJoCo plant model, its Pinocchio twin, hulls, joint groups and home pose."""
    if not (mesh_dir / "collision").is_dir():
        raise FileNotFoundError(f"no meshes in {mesh_dir}: run `python -m justin_viser.robot.meshes`")
    xml = build_mjcf(mesh_dir, design, params)
    m = mujoco.MjModel.from_xml_string(without_visuals(xml))
    if m.nq != m.nv:
        raise ValueError("every joint must have one degree of freedom: q and v indices are shared")
    pm = build_pinocchio_model(m)
    return Robot(
        mjcf=xml,
        mj_model=m,
        pin_model=pm,
        groups=_groups(m),
        tcp_frames={s: pm.getFrameId(f"{s}_tcp") for s in SIDES},
        tcp_sites={s: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"{s}_tcp") for s in SIDES},
        hulls=_hulls(m, pm, mesh_dir),
        home=home_qpos(m, design),
        torso_coupling=torso_coupling_matrix(),
        design=design,
        params=params,
        mesh_dir=mesh_dir,
        joint_names=tuple(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(m.njnt)),
    )
