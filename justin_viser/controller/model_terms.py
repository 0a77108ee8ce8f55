"""One evaluation of the controller's rigid-body model per cycle: TCP frames, eq. (7)'s Jacobian, M, g.

Pinocchio runs twice per cycle (``crba``, which also fills every joint's placement and world-frame
Jacobian, and ``computeGeneralizedGravity``); one compiled kernel reads its results through views
of Pinocchio's own memory and reduces them to the 20 controlled coordinates.  Joint placements are
read as one (njoints x 12) view of ``data.oMi``: each element access through the bindings has its own
overhead (docs/performance.md), and the cycle needs about twenty joints.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ..compiled import kernel
from ..robot import SIDES, Robot
from .coordinates import N_BASE, N_CONTROLLED, N_UPPER, Coordinates
from .linalg import spd_inverse


def placements_view(data: pin.Data) -> np.ndarray:
    """Every joint's world placement as rows (R column-major, 9; translation, 3): a view of ``data.oMi``.

    Pinocchio keeps ``oMi`` as one contiguous vector of SE3 (rotation, then translation); the view is
    checked against the bindings' element access before it is trusted.
    """
    first = data.oMi[0].rotation
    stride = data.oMi[1].rotation.__array_interface__["data"][0] - first.__array_interface__["data"][0]
    view = np.lib.stride_tricks.as_strided(
        first.reshape(-1, order="F"), shape=(len(data.oMi), 12), strides=(stride, 8), writeable=False
    )
    for i, placement in enumerate(data.oMi):
        if not (
            np.array_equal(view[i, :9], placement.rotation.reshape(-1, order="F"))
            and np.array_equal(view[i, 9:], placement.translation)
        ):
            raise RuntimeError("Pinocchio's joint placements are not laid out as expected (SE3: R, then t)")
    return view


@kernel
def rotation_of(placement: np.ndarray) -> np.ndarray:
    """The rotation (3 x 3) of a placement row."""
    out = np.empty((3, 3))
    for j in range(3):
        for i in range(3):
            out[i, j] = placement[3 * j + i]
    return out


@kernel
def world_point(placement: np.ndarray, local: np.ndarray) -> np.ndarray:
    """A point given in a joint's frame, in the world: R p + t of the joint's placement row."""
    return rotation_of(placement) @ local + placement[9:]


@kernel
def local_point(placement: np.ndarray, world: np.ndarray) -> np.ndarray:
    """A world point in a joint's frame: R^T (p - t) of the joint's placement row."""
    return (world - placement[9:]) @ rotation_of(placement)


@kernel
def point_jacobian(world_jacobian: np.ndarray, support: np.ndarray, point: np.ndarray) -> np.ndarray:
    """The LOCAL_WORLD_ALIGNED Jacobian (6 x k) of a point moving with a joint, from the joint's support (k columns:
    which of the world Jacobian's columns move it) and Pinocchio's WORLD Jacobian (twists at the world origin):
    v_p = v_0 + w x p."""
    out = np.zeros((6, world_jacobian.shape[1]))
    for c in range(world_jacobian.shape[1]):
        if support[c]:
            vx, vy, vz = world_jacobian[0, c], world_jacobian[1, c], world_jacobian[2, c]
            wx, wy, wz = world_jacobian[3, c], world_jacobian[4, c], world_jacobian[5, c]
            out[0, c] = vx + wy * point[2] - wz * point[1]
            out[1, c] = vy + wz * point[0] - wx * point[2]
            out[2, c] = vz + wx * point[1] - wy * point[0]
            out[3, c], out[4, c], out[5, c] = wx, wy, wz
    return out


@kernel
def controlled_columns(jacobian: np.ndarray, fold: np.ndarray, yaw: float) -> np.ndarray:
    """A Jacobian over the controlled model dofs (rows x k) as one over the 20 controlled coordinates: the torso
    coupling folded in, the base's columns turned into its own frame (the columns of eq. 7)."""
    out = jacobian @ fold
    c, s = math.cos(yaw), math.sin(yaw)
    for r in range(out.shape[0]):
        x, y = out[r, 0], out[r, 1]
        out[r, 0], out[r, 1] = c * x + s * y, -s * x + c * y
    return out


@kernel
def reduce_model(
    q: np.ndarray,
    qvel: np.ndarray,
    world_jacobian: np.ndarray,
    mass_matrix: np.ndarray,
    gravity: np.ndarray,
    placements: np.ndarray,
    dofs: np.ndarray,
    fold: np.ndarray,
    upper_fold: np.ndarray,
    velocity_index: np.ndarray,
    yaw_index: int,
    base_index: np.ndarray,
    leg_index: np.ndarray,
    base_mass: np.ndarray,
    tcp_joints: np.ndarray,
    tcp_offsets: np.ndarray,
    tcp_supports: np.ndarray,
    tcp_position: np.ndarray,
    tcp_rotation: np.ndarray,
    jacobian: np.ndarray,
    jacobian_world: np.ndarray,
    inertia_upper: np.ndarray,
    inertia_upper_inverse: np.ndarray,
    inertia_inverse: np.ndarray,
    gravity_model: np.ndarray,
    gravity_upper: np.ndarray,
    velocity: np.ndarray,
    configuration: np.ndarray,
    base_pose: np.ndarray,
    leg_lengths: np.ndarray,
) -> None:
    """Pinocchio's terms on the controlled coordinates, written into the outputs (the last thirteen arguments).

    TCP frames (placement of their joint times a fixed offset), eq. (7)'s Jacobian (12 x 20, rows right TCP
    (v, w), then left), the upper body's M_qq = S^T M S with its inverse, M^-1 of Assumption 2 (with the platform's
    virtual inertia ``base_mass``), g over the model's dofs and g_q = S^T g, the controlled velocities, a copy of
    q, the base pose and the leg lengths.
    """
    for c in range(dofs.size):
        for r in range(6):
            jacobian_world[r, c] = world_jacobian[r, dofs[c]]
    yaw = q[yaw_index]
    for k in range(tcp_joints.size):
        joint = rotation_of(placements[tcp_joints[k]])
        offset = rotation_of(tcp_offsets[k])
        tcp_rotation[k] = joint @ offset
        tcp_position[k] = joint @ tcp_offsets[k, 9:] + placements[tcp_joints[k], 9:]
        point = point_jacobian(jacobian_world, tcp_supports[k], tcp_position[k])
        jacobian[6 * k : 6 * k + 6] = controlled_columns(point, fold, yaw)
    n = dofs.size
    block = np.empty((n, n))
    for i in range(n):
        for j in range(n):  # crba fills the upper triangle (row <= column) of Pinocchio's column-major M
            a, b = dofs[i], dofs[j]
            block[i, j] = mass_matrix[min(a, b), max(a, b)]
    inertia_upper[:] = upper_fold.T.copy() @ block @ upper_fold
    inertia_upper_inverse[:] = spd_inverse(inertia_upper)
    inertia_inverse[:] = block_inverse_inertia(inertia_upper_inverse, base_mass)
    gravity_model[:] = gravity
    gravity_upper[:] = gravity[dofs] @ upper_fold
    for i in range(velocity_index.size):
        velocity[i] = qvel[velocity_index[i]]
    c, s = math.cos(yaw), math.sin(yaw)
    vx, vy = velocity[0], velocity[1]
    velocity[0], velocity[1] = c * vx + s * vy, -s * vx + c * vy  # R^T (vx, vy)
    configuration[:] = q
    for i in range(base_index.size):
        base_pose[i] = q[base_index[i]]
    for i in range(leg_index.size):
        leg_lengths[i] = q[leg_index[i]]


class ModelTerms:
    """Everything the control laws read in one cycle (world frame, controlled coordinates), refilled in place by
    every evaluation."""

    def __init__(self, robot: Robot, coords: Coordinates, placements: np.ndarray):
        self.q = robot.home.copy()  # model configuration (nq)
        self.velocity = np.zeros(N_CONTROLLED)  # base twist in base frame, torso 1-3, arms
        self.tcp_positions = np.zeros((len(SIDES), 3))
        self.tcp_rotations = np.zeros((len(SIDES), 3, 3))
        self.tcp_position = {s: self.tcp_positions[k] for k, s in enumerate(SIDES)}  # views of the rows
        self.tcp_rotation = {s: self.tcp_rotations[k] for k, s in enumerate(SIDES)}
        self.jacobian = np.zeros((12, N_CONTROLLED))  # eq. (7): rows right TCP (v, w), left TCP (v, w)
        self.jacobian_world = np.zeros((6, len(coords.controlled_dofs)))  # Pinocchio's WORLD Jacobian, those dofs
        self.inertia_upper = np.zeros((N_UPPER, N_UPPER))  # M_qq (17 x 17), torso coupling folded in
        self.inertia_upper_inverse = np.zeros((N_UPPER, N_UPPER))
        self.inertia_inverse = np.zeros((N_CONTROLLED, N_CONTROLLED))  # M^-1 of Assumption 2 (20 x 20)
        self.gravity_model = np.zeros(coords.nv)  # g(q) over all model dofs (hands included)
        self.gravity_upper = np.zeros(N_UPPER)  # g_q (17)
        self.placements = placements  # every joint's world placement (see placements_view), this cycle's
        self.base_pose = np.zeros(N_BASE)  # X_odo: (x, y, theta) in the world
        self.leg_lengths = np.zeros(len(robot.groups["legs"].qpos))  # lambda (m)
        self.stamp = 0  # counts evaluations: what was computed from these terms can be recognized


class ModelEvaluator:
    """Runs Pinocchio once per cycle on the full model and reduces it to the controlled coordinates."""

    def __init__(self, robot: Robot, coords: Coordinates):
        self.robot, self.coords = robot, coords
        self.model = robot.pin_model
        self.data = robot.pin_data()
        self._world_jacobian, self._mass, self._gravity = self.data.J, self.data.M, self.data.g  # views
        self.placements = placements_view(self.data)
        frames = [self.model.frames[robot.tcp_frames[s]] for s in SIDES]
        self._tcp_joints = np.array([f.parentJoint for f in frames])
        self._tcp_offsets = np.array(
            [np.concatenate([f.placement.rotation.reshape(-1, order="F"), f.placement.translation]) for f in frames]
        )
        self._tcp_supports = np.array([coords.support(self.model, j) for j in self._tcp_joints])
        self._upper_fold = np.ascontiguousarray(coords.controlled_fold[:, N_BASE:])
        self._legs = robot.groups["legs"].qpos
        self.terms = ModelTerms(robot, coords, self.placements)

    def evaluate(self, q: np.ndarray, qvel: np.ndarray, base_mass: np.ndarray) -> ModelTerms:
        """Model terms at configuration ``q`` and model velocity ``qvel``, M^-1 with the platform's virtual inertia
        ``base_mass`` (M_b of eq. 2): the one ModelTerms, refilled."""
        m, d, c, t = self.model, self.data, self.coords, self.terms
        pin.crba(m, d, q, pin.Convention.WORLD)  # also fills the joint placements and Jacobians (data.oMi, data.J)
        pin.computeGeneralizedGravity(m, d, q)
        reduce_model(
            q,
            qvel,
            self._world_jacobian,
            self._mass,
            self._gravity,
            self.placements,
            c.controlled_dofs,
            c.controlled_fold,
            self._upper_fold,
            c.velocity_index,
            c.yaw_index,
            c.base_dofs,
            self._legs,
            base_mass,
            self._tcp_joints,
            self._tcp_offsets,
            self._tcp_supports,
            t.tcp_positions,
            t.tcp_rotations,
            t.jacobian,
            t.jacobian_world,
            t.inertia_upper,
            t.inertia_upper_inverse,
            t.inertia_inverse,
            t.gravity_model,
            t.gravity_upper,
            t.velocity,
            t.q,
            t.base_pose,
            t.leg_lengths,
        )
        t.stamp += 1
        return t


@kernel
def block_inverse_inertia(inertia_upper_inverse: np.ndarray, base_mass: np.ndarray) -> np.ndarray:
    """M^-1 of Assumption 2: block-diagonal, the virtual platform inertia M_b and the upper body's M_qq."""
    out = np.zeros((N_CONTROLLED, N_CONTROLLED))
    for i in range(N_BASE):
        out[i, i] = 1.0 / base_mass[i]
    out[N_BASE:, N_BASE:] = inertia_upper_inverse
    return out
