"""Upper-body self-collision avoidance, eq. (9), after Dietrich et al. (ICRA 2011, the paper's [26]).

Convex hulls of the links (from the robot description) are checked pairwise with coal; for each
pair closer than the activation distance d_0, a repulsive spring V = k/2 (d_0 - d)^2 acts along the
line of the witness points, projected into joint space through the two point Jacobians:
tau = k (d_0 - d) J_d^T with J_d = n^T (J_b(p_b) - J_a(p_a)) (the distance's exact gradient).
Level I adds configuration-dependent damping along that line, by 1-D double diagonalization:
m_d = (J_d M^-1 J_d^T)^-1, D = 2 zeta sqrt(m_d k).

Witness points can jump between hull features (two nearly parallel faces); the potential's
magnitude stays continuous, but its lever arms would not.  The witness points are therefore
low-pass filtered in the frames of their links' joints (``SelfCollisionScene.witness_filter_s``) while a
pair stays active: a jump becomes a few-millisecond glide, and whenever the points are steady the torque is
the exact gradient of V.  Pairs beyond level I's reach are measured every few cycles only and in
between carried along by their witness points (``SelfCollisionScene.track_interval``): their torque
is then the exact gradient of V at the distance of those two points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

from ...compiled import kernel
from ...robot import SIDES, Robot
from ..coordinates import N_CONTROLLED, Coordinates
from ..model_terms import controlled_columns, local_point, world_point
from .base import CycleContext, InPlaceSubtask, Level

# The avoidance bodies: each hand is one hull (wrist flange, palm and fingers at their posture).
_ARM_SEGMENTS = ("arm3", "arm4", "arm5", "hand")
_TORSO = ("torso2", "torso3", "torso4")


def collision_pairs() -> list[tuple[str, str]]:
    """The checked pairs: arm-arm (hands included), arm-torso, arm-head, arm-base.

    Left out: links within two joints of each other (their joint rings always touch), the upper
    arm against the chest it hangs from, and the fingers of one hand among themselves.
    """
    pairs = [(f"right_{a}", f"left_{b}") for a in _ARM_SEGMENTS for b in _ARM_SEGMENTS]
    for side in SIDES:
        pairs += [(f"{side}_{a}", t) for a in ("arm4", "arm5", "hand") for t in _TORSO]
        pairs += [(f"{side}_arm3", t) for t in ("torso2", "torso3")]
        pairs += [(f"{side}_{a}", "head2") for a in ("arm4", "arm5", "hand")]
        pairs += [(f"{side}_{a}", "base_link") for a in ("arm4", "arm5", "hand")]
    return pairs


@dataclass
class SelfCollisionParams:
    """One level of eq. (9): activation distance d_0, stiffness k, damping ratio (0: none)."""

    activation_distance_m: float = 0.06
    stiffness_n_per_m: float = 8000.0
    damping_ratio: float = 1.0


LEVEL_I = SelfCollisionParams()
LEVEL_II = SelfCollisionParams(activation_distance_m=0.15, stiffness_n_per_m=150.0, damping_ratio=0.0)


@dataclass(frozen=True)
class _Body:
    name: str
    joint: int  # Pinocchio joint carrying the hull
    geometry: coal.ConvexBase  # in that joint's frame: the joint's placement is the hull's, with nothing to compose


def _hand_vertices(robot: Robot, side: str) -> tuple[np.ndarray, str]:
    """Vertices of arm7, the palm and the fingers (home posture), in arm7's frame."""
    model, data = robot.pin_model, robot.pin_data()
    pin.framesForwardKinematics(model, data, robot.home)
    ref = data.oMf[model.getFrameId(f"{side}_arm7", pin.FrameType.BODY)]
    points = []
    for hull in robot.hulls:
        if hull.link.startswith(side) and any(
            k in hull.link for k in ("arm7", "palm", "thumb", "tip", "middle", "ring")
        ):
            frame = ref.actInv(data.oMf[hull.pin_frame])
            points.append(hull.vertices @ frame.rotation.T + frame.translation)
    return np.vstack(points), f"{side}_arm7"


def _convex(vertices: np.ndarray) -> coal.ConvexBase:
    points = coal.StdVec_Vec3s()
    points.extend(list(vertices))
    return coal.Convex.convexHull(points, False, None)


def _bodies(robot: Robot, names: set[str]) -> dict[str, _Body]:
    model = robot.pin_model
    hulls = {h.link: h for h in robot.hulls}
    out = {}
    for name in names:
        if name.endswith("_hand"):
            vertices, link = _hand_vertices(robot, name.removesuffix("_hand"))
        else:
            vertices, link = hulls[name].vertices, name
        frame = model.frames[model.getFrameId(link, pin.FrameType.BODY)]
        in_joint = vertices @ frame.placement.rotation.T + frame.placement.translation
        out[name] = _Body(name, frame.parentJoint, _convex(in_joint))
    return out


@dataclass
class PairState:
    """A pair within range this cycle: distance, and its (filtered) witness points in the two hull frames."""

    distance: float
    normal: np.ndarray  # world, from a toward b
    local_a: np.ndarray  # in the joint frame of body a
    local_b: np.ndarray
    bodies: tuple[int, int]


@kernel
def pair_states(
    cycle: int,
    due: np.ndarray,
    measured_distance: np.ndarray,
    measured_a: np.ndarray,
    measured_b: np.ndarray,
    measured_normal: np.ndarray,
    placements: np.ndarray,
    pair_joints: np.ndarray,
    pair_supports: np.ndarray,
    world_jacobian: np.ndarray,
    fold: np.ndarray,
    yaw: float,
    range_m: float,
    exact_within_m: float,
    track_interval: int,
    step_m: float,
    max_check_interval: int,
    dt: float,
    filter_s: float,
    next_due: np.ndarray,
    in_range: np.ndarray,
    distance: np.ndarray,
    normal: np.ndarray,
    local_a: np.ndarray,
    local_b: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every pair's state this cycle, in place (the last six arguments), from coal's results for the measured pairs;
    returns the distances of the pairs within range, their distance_jacobians, and the pairs due at the next cycle
    (in one call: the cycle's).

    A measured pair within range takes coal's witness points, low-pass filtered (time constant ``filter_s``, none
    at 0) in its joints' frames if it was within range before; it is measured again next cycle below
    ``exact_within_m``, every ``track_interval`` cycles above, and beyond range only when it could have closed the
    gap at ``step_m`` per cycle.  A pair within range but not measured (not in ``due``) is carried by its witness
    points: its distance is theirs.
    """
    alpha = min(1.0, dt / filter_s) if filter_s > 0.0 else 1.0
    measured = np.zeros(next_due.size, np.bool_)
    measured[due] = True
    for k in range(measured.size):
        ja, jb = pair_joints[k, 0], pair_joints[k, 1]
        if measured[k]:
            d = measured_distance[k]
            if d <= exact_within_m:
                wait = 1
            elif d <= range_m:
                wait = track_interval
            else:
                wait = min(max_check_interval, max(1, int((d - range_m) / step_m)))
            next_due[k] = cycle + wait
            if d > range_m:
                in_range[k] = False
                continue
            a = local_point(placements[ja], measured_a[k])
            b = local_point(placements[jb], measured_b[k])
            if in_range[k]:
                a = local_a[k] + alpha * (a - local_a[k])
                b = local_b[k] + alpha * (b - local_b[k])
            local_a[k], local_b[k] = a, b
            distance[k] = d
            normal[k] = measured_normal[k]
            in_range[k] = True
        elif in_range[k]:
            gap = world_point(placements[jb], local_b[k]) - world_point(placements[ja], local_a[k])
            d = math.sqrt(gap @ gap)
            distance[k] = d
            normal[k] = gap / d
    jacobians = distance_jacobians(
        in_range, normal, local_a, local_b, pair_joints, pair_supports, placements, world_jacobian, fold, yaw
    )
    return distance[in_range], jacobians, np.flatnonzero(next_due <= cycle + 1)


@kernel
def distance_jacobians(
    in_range: np.ndarray,
    normal: np.ndarray,
    local_a: np.ndarray,
    local_b: np.ndarray,
    pair_joints: np.ndarray,
    pair_supports: np.ndarray,
    placements: np.ndarray,
    world_jacobian: np.ndarray,
    fold: np.ndarray,
    yaw: float,
) -> np.ndarray:
    """J_d = n^T (J_b(p_b) - J_a(p_a)) (k x 20) of the pairs within range: the rate of each distance, from
    Pinocchio's WORLD Jacobian (twists at the origin), n . v_p = n . v_0 + (p x n) . w at each witness point p."""
    pairs = np.flatnonzero(in_range)
    rows = np.zeros((pairs.size, world_jacobian.shape[1]))
    for r in range(pairs.size):
        k = pairs[r]
        n = normal[k]
        for side in range(2):
            sign = -1.0 if side == 0 else 1.0
            joint = pair_joints[k, side]
            p = world_point(placements[joint], local_a[k] if side == 0 else local_b[k])
            lever = np.concatenate((n, np.cross(p, n))) * sign
            for c in range(world_jacobian.shape[1]):
                if pair_supports[k, side, c]:
                    for i in range(6):
                        rows[r, c] += lever[i] * world_jacobian[i, c]
    return controlled_columns(rows, fold, yaw)


@kernel
def collision_torque(
    distances: np.ndarray,
    jd: np.ndarray,
    inertia_inverse: np.ndarray,
    velocity: np.ndarray,
    d0: float,
    stiffness: float,
    damping_ratio: float,
    tau: np.ndarray,
) -> None:
    """tau_q,ca of eq. (9), written into ``tau``: sum over pairs closer than d0 of k (d0 - d) J_d^T, damped
    (damping_ratio > 0) along each line by 1-D double diagonalization, m_d = (J_d M^-1 J_d^T)^-1,
    D = 2 zeta sqrt(m_d k)."""
    tau[:] = 0.0
    for r in range(distances.size):
        if distances[r] >= d0:
            continue
        row = jd[r]
        force = stiffness * (d0 - distances[r])
        if damping_ratio > 0.0:
            m_d = 1.0 / max(row @ inertia_inverse @ row, 1e-9)
            force -= 2.0 * damping_ratio * math.sqrt(m_d * stiffness) * (row @ velocity)
        tau += force * row


class SelfCollisionScene:
    """Distances of every pair, computed once per cycle and shared by both levels."""

    def __init__(
        self,
        robot: Robot,
        range_m: float,
        witness_filter_s: float = 0.005,
        max_closing_speed_mps: float = 2.5,
        max_check_interval: int = 100,
        exact_within_m: float = 0.08,
        track_interval: int = 4,
    ):
        self.robot = robot
        # Pairs within range but beyond exact_within_m (only level II's weak spring acts there) are measured by
        # coal every track_interval cycles; in between, their distance is that of their witness points carried
        # along with the links.  Such a pair cannot close more than track_interval * v_max dt (1 cm) in between,
        # so it cannot reach level I's 0.06 m unmeasured.
        self.exact_within_m = exact_within_m
        self.track_interval = track_interval
        self.witness_filter_s = witness_filter_s
        # Faster than two links of the upper body approach each other (the hands' targets move at 0.4 m/s at most).
        self.max_closing_speed_mps = max_closing_speed_mps
        self.max_check_interval = max_check_interval  # cycles, so that even far pairs are looked at now and then
        self.pairs = collision_pairs()
        names = sorted({n for pair in self.pairs for n in pair})
        self.bodies = _bodies(robot, set(names))
        self._order = [self.bodies[n] for n in names]
        index = {n: k for k, n in enumerate(names)}
        self._pair_index = [(index[a], index[b]) for a, b in self.pairs]
        coords = Coordinates.of(robot)
        self._pair_joints = np.array([[self._order[i].joint for i in pair] for pair in self._pair_index])
        self._pair_supports = np.array(
            [[coords.support(robot.pin_model, j) for j in joints] for joints in self._pair_joints]
        )
        self._fold = coords.controlled_fold
        self._transforms = [coal.Transform3s() for _ in self._order]  # set in place: cheaper than a new one
        self.range_m = range_m
        self.request = coal.DistanceRequest()
        self.request.enable_signed_distance = True
        self.result = coal.DistanceResult()
        n = len(self.pairs)
        self.next_due = np.zeros(n, dtype=np.int64)
        self.in_range = np.zeros(n, dtype=np.bool_)
        self.distance = np.zeros(n)
        self.normal = np.zeros((n, 3))
        self.local_a = np.zeros((n, 3))
        self.local_b = np.zeros((n, 3))
        self._measured_distance = np.zeros(n)
        self._measured_a = np.zeros((n, 3))
        self._measured_b = np.zeros((n, 3))
        self._measured_normal = np.zeros((n, 3))
        self._body_cycle = [-1] * len(self._order)  # the cycle each body's coal transform was set for
        self._due = np.arange(n)  # the pairs coal measures at the next refresh
        self._gradients = np.zeros(0), np.zeros((0, N_CONTROLLED))  # this cycle's, see gradients
        self._placements = np.zeros((0, 12))  # the joint placements of the last refresh
        self._cycle = 0
        self._stamp = -1
        self.evaluated = 0

    def reset(self) -> None:
        """Forget the filtered witness points; every pair is measured at the next cycle."""
        self.in_range[:] = False
        self.next_due[:] = 0
        self._stamp = -1
        self._cycle = 0
        self._body_cycle = [-1] * len(self._order)
        self._due = np.arange(len(self.pairs))

    def refresh(self, ctx: CycleContext) -> None:
        """Pair states and their distance Jacobians at this cycle's configuration (on the first call of the cycle):
        coal measures the pairs that are due, pair_states does the rest."""
        terms = ctx.terms
        if terms.stamp == self._stamp:
            return
        self._stamp = terms.stamp
        cycle, self._cycle = self._cycle, self._cycle + 1
        due = self._due
        placements, result, order, transforms, body_cycle = (
            terms.placements,
            self.result,
            self._order,
            self._transforms,
            self._body_cycle,
        )
        for k in due.tolist():  # coal's signed distance and witness points (world) of each pair due
            ia, ib = self._pair_index[k]
            for i in (ia, ib):
                if body_cycle[i] != cycle:
                    body_cycle[i] = cycle
                    placement = placements[order[i].joint]
                    transforms[i].setTransform(placement[:9].reshape(3, 3).T, placement[9:])
            result.clear()
            self._measured_distance[k] = coal.distance(
                order[ia].geometry, transforms[ia], order[ib].geometry, transforms[ib], self.request, result
            )
            self._measured_a[k] = result.getNearestPoint1()
            self._measured_b[k] = result.getNearestPoint2()
            self._measured_normal[k] = result.normal
        self.evaluated = len(due)
        distances, jacobians, self._due = pair_states(
            cycle,
            due,
            self._measured_distance,
            self._measured_a,
            self._measured_b,
            self._measured_normal,
            placements,
            self._pair_joints,
            self._pair_supports,
            terms.jacobian_world,
            self._fold,
            terms.q[ctx.coords.yaw_index],
            self.range_m,
            self.exact_within_m,
            self.track_interval,
            self.max_closing_speed_mps * ctx.dt,
            self.max_check_interval,
            ctx.dt,
            self.witness_filter_s,
            self.next_due,
            self.in_range,
            self.distance,
            self.normal,
            self.local_a,
            self.local_b,
        )
        self._gradients = distances, jacobians
        self._placements = placements

    def update(self, ctx: CycleContext) -> dict[tuple[str, str], PairState]:
        """The pairs within range at this cycle's configuration, by name (see states)."""
        self.refresh(ctx)
        return self.states

    @property
    def states(self) -> dict[tuple[str, str], PairState]:
        """The pairs within range at the last refresh, by name (for inspection; the cycle reads the arrays)."""
        return {
            self.pairs[k]: PairState(
                float(self.distance[k]),
                self.normal[k].copy(),
                self.local_a[k].copy(),
                self.local_b[k].copy(),
                self._pair_index[k],
            )
            for k in np.flatnonzero(self.in_range)
        }

    def witnesses(self) -> tuple[np.ndarray, np.ndarray]:
        """The indices (into ``pairs``) of the pairs within range at the last refresh and their witness points
        (k x 2 x 3, world): the ends of the line along which eq. (9)'s spring pushes."""
        pairs = np.flatnonzero(self.in_range)
        points = np.empty((pairs.size, 2, 3))
        for r, k in enumerate(pairs):
            ja, jb = self._pair_joints[k]
            points[r, 0] = world_point(self._placements[ja], self.local_a[k])
            points[r, 1] = world_point(self._placements[jb], self.local_b[k])
        return pairs, points

    def gradients(self, ctx: CycleContext) -> tuple[np.ndarray, np.ndarray]:
        """Distances (k) of the pairs within range and their Jacobians J_d (k x 20), the rate of each distance:
        computed once per cycle, both levels read them."""
        self.refresh(ctx)
        return self._gradients


class SelfCollisionAvoidance(InPlaceSubtask):
    """tau_q,ca of eq. (9) at one level: Level.TOP (tight, strong, damped) or Level.NULL (wide, weak, undamped)."""

    stores_energy = True

    def __init__(self, scene: SelfCollisionScene, params: SelfCollisionParams, level: Level):
        super().__init__()
        self.scene, self.params, self.level = scene, params, level
        self.name = f"self_collision_{level.numeral}"

    def potential(self, ctx: CycleContext) -> float:
        """V_q,ca of eq. (9) at this level."""
        p = self.params
        self.scene.refresh(ctx)
        gap = np.maximum(p.activation_distance_m - self.scene.distance[self.scene.in_range], 0.0)
        return float(0.5 * p.stiffness_n_per_m * gap @ gap)

    def write_torque(self, ctx: CycleContext, out: np.ndarray) -> None:
        p = self.params
        distances, jd = self.scene.gradients(ctx)
        collision_torque(
            distances,
            jd,
            ctx.inertia_inverse,
            ctx.terms.velocity,
            p.activation_distance_m,
            p.stiffness_n_per_m,
            p.damping_ratio,
            out,
        )

    def reset(self) -> None:
        self.scene.reset()
