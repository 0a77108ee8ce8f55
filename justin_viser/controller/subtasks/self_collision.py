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

import heapq
import math
from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

from ...robot import Robot
from ..coordinates import N_CONTROLLED
from .base import CycleContext, Subtask

# The avoidance bodies: each hand is one hull (wrist flange, palm and fingers at their posture).
_ARM_SEGMENTS = ("arm3", "arm4", "arm5", "hand")
_TORSO = ("torso2", "torso3", "torso4")


def collision_pairs() -> list[tuple[str, str]]:
    """The checked pairs: arm-arm (hands included), arm-torso, arm-head, arm-base.

    Left out: links within two joints of each other (their joint rings always touch), the upper
    arm against the chest it hangs from, and the fingers of one hand among themselves.
    """
    pairs = [(f"right_{a}", f"left_{b}") for a in _ARM_SEGMENTS for b in _ARM_SEGMENTS]
    for side in ("right", "left"):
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
        if hull.link.startswith(side) and any(k in hull.link for k in ("arm7", "palm", "thumb", "tip", "middle", "ring")):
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


class SelfCollisionScene:
    """Distances of every pair, computed once per cycle and shared by both levels."""

    def __init__(self, robot: Robot, range_m: float, witness_filter_s: float = 0.005,
                 max_closing_speed_mps: float = 2.5, max_check_interval: int = 100,
                 exact_within_m: float = 0.08, track_interval: int = 4):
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
        self._transforms = [coal.Transform3s() for _ in self._order]
        self.range_m = range_m
        self.request = coal.DistanceRequest()
        self.request.enable_signed_distance = True
        self.result = coal.DistanceResult()
        self.states: dict[tuple[str, str], PairState] = {}
        self._frames: dict[int, pin.SE3] = {}
        self._jacobians: dict[int, np.ndarray] = {}
        self._gradients: tuple[np.ndarray, np.ndarray] | None = None  # this cycle's, see gradients
        self._due = self._all_due_now()  # heap of (cycle at which a pair is checked next, pair index)
        self._cycle = 0
        self._stamp = -1
        self.evaluated = 0

    def reset(self) -> None:
        """Forget the filtered witness points."""
        self.states.clear()
        self._stamp = -1
        self._cycle = 0
        self._due = self._all_due_now()

    def _all_due_now(self) -> list[tuple[int, int]]:
        return [(0, k) for k in range(len(self.pairs))]  # sorted: a heap already

    def _frame(self, ctx: CycleContext, i: int) -> pin.SE3:
        """World placement of body ``i``'s joint (its hull's frame) this cycle (also set on its coal transform)."""
        frame = self._frames.get(i)
        if frame is None:
            frame = self._frames[i] = ctx.evaluator.data.oMi[self._order[i].joint]
            self._transforms[i].setRotation(frame.rotation)
            self._transforms[i].setTranslation(frame.translation)
        return frame

    def _distance(self, ctx: CycleContext, k: int) -> float:
        """coal's signed distance of pair ``k`` this cycle (its result stays in ``self.result``)."""
        ia, ib = self._pair_index[k]
        self._frame(ctx, ia), self._frame(ctx, ib)
        self.evaluated += 1
        self.result.clear()
        return coal.distance(self._order[ia].geometry, self._transforms[ia], self._order[ib].geometry,
                             self._transforms[ib], self.request, self.result)

    def update(self, ctx: CycleContext) -> dict[tuple[str, str], PairState]:
        """Pair states at this cycle's configuration (computed on the first call of the cycle).

        A pair found at distance d beyond the range cannot come within it for (d - range) / v_max
        (``max_closing_speed_mps``): it is checked again only then; within range, every cycle below
        ``exact_within_m`` and every ``track_interval`` cycles above it, its witness points tracked in between.
        """
        if ctx.terms.stamp == self._stamp:
            return self.states
        self._stamp = ctx.terms.stamp
        self._jacobians.clear()
        self._gradients = None
        self._frames = {}
        self.evaluated = 0
        cycle, self._cycle = self._cycle, self._cycle + 1
        step_m = self.max_closing_speed_mps * ctx.dt  # what a pair can close in one cycle
        alpha = min(1.0, ctx.dt / self.witness_filter_s) if self.witness_filter_s > 0 else 1.0
        previous_states, self.states = self.states, {}
        measured = set()
        while self._due and self._due[0][0] <= cycle:
            k = heapq.heappop(self._due)[1]
            d = self._distance(ctx, k)
            if d <= self.exact_within_m:
                wait = 1
            elif d <= self.range_m:
                wait = self.track_interval
            else:
                wait = min(self.max_check_interval, max(1, int((d - self.range_m) / step_m)))
            heapq.heappush(self._due, (cycle + wait, k))
            pair = self.pairs[k]
            measured.add(pair)
            if d > self.range_m:
                continue
            ia, ib = self._pair_index[k]
            fa, fb = self._frames[ia], self._frames[ib]
            local_a = fa.actInv(self.result.getNearestPoint1())
            local_b = fb.actInv(self.result.getNearestPoint2())
            previous = previous_states.get(pair)
            if previous is not None:
                local_a = previous.local_a + alpha * (local_a - previous.local_a)
                local_b = previous.local_b + alpha * (local_b - previous.local_b)
            self.states[pair] = PairState(float(d), np.array(self.result.normal), local_a, local_b, (ia, ib))
        for pair, previous in previous_states.items():
            if pair not in measured:
                self.states[pair] = self._tracked(ctx, previous)
        return self.states

    def _tracked(self, ctx: CycleContext, previous: PairState) -> PairState:
        """The pair's state from its witness points as they moved with their links since coal last measured it."""
        ia, ib = previous.bodies
        gap = self._frame(ctx, ib).act(previous.local_b) - self._frame(ctx, ia).act(previous.local_a)
        d = math.sqrt(float(gap @ gap))
        return PairState(d, gap / d, previous.local_a, previous.local_b, previous.bodies)

    def _joint_jacobian(self, ctx: CycleContext, joint: int) -> np.ndarray:
        """The joint's Jacobian (6 x nv, LOCAL_WORLD_ALIGNED), once per cycle."""
        if joint not in self._jacobians:
            self._jacobians[joint] = pin.getJointJacobian(ctx.robot.pin_model, ctx.evaluator.data, joint,
                                                          pin.LOCAL_WORLD_ALIGNED)
        return self._jacobians[joint]

    def _levers(self, ctx: CycleContext, state: PairState) -> list[list[float]]:
        """Per body of the pair, the 6-vector s (n, r x n), r from its joint's origin to its witness point, s = -1 for
        a and +1 for b: the distance rate is the sum of s (n, r x n) . (v_o, w) = n^T (J_b(p_b) - J_a(p_a)) qdot."""
        nx, ny, nz = state.normal.tolist()
        out = []
        for i, local, sign in ((state.bodies[0], state.local_a, -1.0), (state.bodies[1], state.local_b, 1.0)):
            rx, ry, rz = (self._frame(ctx, i).rotation @ local).tolist()
            out.append([sign * nx, sign * ny, sign * nz, sign * (ry * nz - rz * ny), sign * (rz * nx - rx * nz),
                        sign * (rx * ny - ry * nx)])
        return out

    def gradients(self, ctx: CycleContext) -> tuple[np.ndarray, np.ndarray]:
        """Distances (k) of the pairs within range and their Jacobians J_d (k x 20), the rate of each distance:
        computed once per cycle, both levels read them."""
        states = self.update(ctx)
        if self._gradients is None:
            distances = np.array([state.distance for state in states.values()])
            if not states:
                self._gradients = distances, np.zeros((0, N_CONTROLLED))
            else:  # both bodies of every pair in one product: (2k x 6) levers on their joints' (2k x 6 x nv) Jacobians
                levers = np.array([lever for state in states.values() for lever in self._levers(ctx, state)])
                jacobians = np.array([self._joint_jacobian(ctx, self._order[i].joint)
                                      for state in states.values() for i in state.bodies])
                rows = np.einsum("bi,bij->bj", levers, jacobians)
                self._gradients = distances, ctx.coords.controlled_jacobian(rows[0::2] + rows[1::2], ctx.terms.q)
        return self._gradients


class SelfCollisionAvoidance(Subtask):
    """tau_q,ca of eq. (9) at one level: "top" (tight, strong, damped) or "null" (wide, weak, undamped)."""

    def __init__(self, scene: SelfCollisionScene, params: SelfCollisionParams, level: str):
        super().__init__()
        self.scene, self.params, self.level = scene, params, level
        self.name = "self_collision_I" if level == "top" else "self_collision_II"

    def potential(self, ctx: CycleContext) -> float:
        """V_q,ca of eq. (9) at this level."""
        p = self.params
        states = self.scene.update(ctx)
        return sum(0.5 * p.stiffness_n_per_m * (p.activation_distance_m - s.distance) ** 2
                   for s in states.values() if s.distance < p.activation_distance_m)

    def torque(self, ctx: CycleContext) -> np.ndarray:
        p = self.params
        distances, jd = self.scene.gradients(ctx)
        active = distances < p.activation_distance_m
        if not active.any():
            return np.zeros(N_CONTROLLED)
        jd = jd[active]
        force = p.stiffness_n_per_m * (p.activation_distance_m - distances[active])  # tau = force J_d^T
        if p.damping_ratio > 0.0:
            m_d = 1.0 / np.maximum(np.einsum("ij,jk,ik->i", jd, ctx.inertia_inverse, jd), 1e-9)
            force -= 2.0 * p.damping_ratio * np.sqrt(m_d * p.stiffness_n_per_m) * (jd @ ctx.terms.velocity)
        return force @ jd

    def reset(self) -> None:
        self.scene.reset()
