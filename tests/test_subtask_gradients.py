"""Every potential's torque is its negative gradient: compared with central finite differences
(relative <= 1e-5) at random states where the potential is active."""

import numpy as np
import pytest

from justin_viser import Simulation
from justin_viser.controller.cartesian import impedance_potential, pose_errors, stiffness_wrenches
from justin_viser.controller.coordinates import N_CONTROLLED, UPPER
from justin_viser.controller.subtasks.base import CycleContext
from justin_viser.controller.subtasks.platform_singularity import icr_potential_and_gradient

STEP = 1e-6
TOLERANCE = 1e-5


@pytest.fixture(scope="module")
def sim(robot):
    sim = Simulation(robot)
    sim.controller.subtask("self_collision_I").scene.witness_filter_s = 0.0  # exact witness points every call
    sim.controller.subtask("self_collision_I").scene.request.gjk_tolerance = 1e-12
    return sim


def context(sim, q, obstacle_points=None, base_velocity=None):
    c = sim.controller
    terms = c.evaluator.evaluate(q, np.zeros_like(q), c.admittance.mass)
    return CycleContext(
        sim.robot,
        c.coords,
        terms,
        c.evaluator,
        terms.inertia_inverse.copy(),
        base_pose=q[c.coords.base_dofs],
        base_mass=c.admittance.mass,
        dt=sim.dt,
        base_velocity=np.zeros(3) if base_velocity is None else base_velocity,
        leg_lengths=q[sim.robot.groups["legs"].qpos],
        obstacle_points=np.zeros((0, 3)) if obstacle_points is None else obstacle_points,
    )


def finite_difference(sim, q, potential, **kwargs):
    grad = np.zeros(N_CONTROLLED)
    for k in range(N_CONTROLLED):
        step = np.zeros(N_CONTROLLED)
        step[k] = STEP
        up = potential(context(sim, sim.controller.coords.displace(q, step), **kwargs))
        down = potential(context(sim, sim.controller.coords.displace(q, -step), **kwargs))
        grad[k] = (up - down) / (2 * STEP)
    return grad


def assert_gradient(sim, q, task, **kwargs):
    tau = task.torque(context(sim, q, **kwargs))
    assert np.linalg.norm(tau) > 1e-3, f"{task.name} is not active here"
    grad = finite_difference(sim, q, task.potential, **kwargs)
    assert np.linalg.norm(tau + grad) <= TOLERANCE * np.linalg.norm(tau), (task.name, tau, -grad)


def random_upper(sim, rng, spread=1.0):
    """Home with the torso and arm angles spread randomly inside their limits."""
    robot, c = sim.robot, sim.controller.coords
    q = robot.home.copy()
    lo = robot.pin_model.lowerPositionLimit[c.upper_q_index]
    hi = robot.pin_model.upperPositionLimit[c.upper_q_index]
    q[c.upper_q_index] = np.clip(
        q[c.upper_q_index] + spread * rng.uniform(-1, 1, len(lo)) * (hi - lo) / 2, lo + 0.05, hi - 0.05
    )
    q[robot.qpos_of("torso4_joint")] = -(q[robot.qpos_of("torso2_joint")] + q[robot.qpos_of("torso3_joint")])
    return q


def test_main_task_spring_is_the_gradient_of_eq4(sim, rng):
    c = sim.controller
    for _ in range(3):
        q = random_upper(sim, rng, 0.3)
        desired = {
            s: (p + rng.normal(0, 0.1, 3), np.eye(3))
            for s, p in zip(("right", "left"), (sim.tcp_pose["right"][0], sim.tcp_pose["left"][0]))
        }

        def potential(ctx):
            t = ctx.terms
            return impedance_potential(
                t.tcp_position,
                t.tcp_rotation,
                {s: d[0] for s, d in desired.items()},
                {s: d[1] for s, d in desired.items()},
                c.cartesian,
            )

        ctx = context(sim, q)
        t = ctx.terms
        errors = pose_errors(
            t.tcp_position, t.tcp_rotation, {s: d[0] for s, d in desired.items()}, {s: d[1] for s, d in desired.items()}
        )
        tau = t.jacobian.T @ stiffness_wrenches(errors, c.cartesian)
        grad = finite_difference(sim, q, potential)
        assert np.linalg.norm(tau + grad) <= TOLERANCE * np.linalg.norm(tau)


@pytest.mark.parametrize("name", ["self_collision_I", "self_collision_II"])
def test_self_collision(sim, rng, name):
    task = sim.controller.subtask(name)
    d0 = task.params.activation_distance_m
    found = 0
    for _ in range(400):
        q = random_upper(sim, rng)
        ctx = context(sim, q)
        task.scene.reset()
        states = task.scene.update(ctx)
        close = [s.distance for s in states.values() if s.distance < d0]
        if not close or min(close) < 0.005 or any(abs(d - d0) < 1e-3 for d in close):
            continue
        task.scene.reset()
        assert_gradient(sim, q, task)
        found += 1
        if found == 3:
            return
    pytest.fail(f"found only {found} active states")


@pytest.mark.parametrize("name", ["platform_collision_I", "platform_collision_II"])
def test_platform_collision(sim, rng, name):
    task = sim.controller.subtask(name)
    for _ in range(3):
        q = sim.robot.home.copy()
        q[sim.robot.groups["base"].qpos] = rng.uniform([-1, -1, -np.pi], [1, 1, np.pi])
        ctx = context(sim, q)
        x, y, theta = ctx.base_pose
        angles = rng.uniform(-np.pi, np.pi, 12)
        radii = rng.uniform(0.55, 0.45 + task.params.activation_distance_m, 12)
        points = np.column_stack([x + radii * np.cos(angles), y + radii * np.sin(angles), np.full(12, 0.25)])
        assert_gradient(sim, q, task, obstacle_points=points)


def test_arm_singularity(sim, rng):
    task = sim.controller.subtask("arm_singularity")
    checked = 0
    for _ in range(200):
        q = random_upper(sim, rng)
        m, _ = task.manipulability(context(sim, q), gradient=False)
        if 0.1 * task.params.m0 < m < 0.98 * task.params.m0:
            assert_gradient(sim, q, task)
            checked += 1
            if checked == 3:
                return
    pytest.fail("no active state found")


@pytest.mark.parametrize("name", ["end_stops_II", "end_stops_I"])
def test_end_stops(sim, rng, name):
    task = sim.controller.subtask(name)
    lo, hi = task.lower, task.upper
    for _ in range(3):
        q = random_upper(sim, rng)
        c = sim.controller.coords
        near = rng.uniform(0.02, task.params.zone_rad - 0.02, len(c.upper_q_index))
        upper_side = rng.random(len(c.upper_q_index)) < 0.5
        lo17 = sim.robot.pin_model.lowerPositionLimit[c.upper_q_index]
        hi17 = sim.robot.pin_model.upperPositionLimit[c.upper_q_index]
        q[c.upper_q_index] = np.where(upper_side, hi17 - near, lo17 + near)
        q[sim.robot.qpos_of("torso4_joint")] = -(
            q[sim.robot.qpos_of("torso2_joint")] + q[sim.robot.qpos_of("torso3_joint")]
        )
        if not (np.all(q[task.qpos] > lo) and np.all(q[task.qpos] < hi)):
            continue
        assert_gradient(sim, q, task)


def test_torso_impedance(sim, rng):
    task = sim.controller.subtask("torso")
    task.reset()
    context(sim, sim.robot.home)  # the desired chest frame is home's
    task.torque(context(sim, sim.robot.home))
    for _ in range(3):
        assert_gradient(sim, random_upper(sim, rng, 0.3), task)


def test_base_impedance(sim, rng):
    task = sim.controller.subtask("base")
    task.target = np.array([0.3, -0.2, 0.4])
    try:
        for _ in range(3):
            q = sim.robot.home.copy()
            q[sim.robot.groups["base"].qpos] = rng.uniform([-1, -1, -2], [1, 1, 2])
            assert_gradient(sim, q, task)
    finally:
        task.target = None


def test_platform_singularity_acceleration_is_the_gradient_in_velocity(sim, rng):
    task = sim.controller.subtask("platform_singularity")
    axes = sim.robot.design.wheel_axes_xy(np.full(4, sim.robot.design.leg_home_m))
    for k in range(4):
        w = rng.uniform(0.2, 1.0) * rng.choice([-1, 1])
        a = axes[k] + rng.normal(0, 0.1, 2)
        v = np.array([-w * a[1], w * a[0], w])  # ICR near wheel k
        ctx = context(sim, sim.robot.home, base_velocity=v)
        tau = task.torque(ctx)
        grad = np.array(
            [
                (
                    icr_potential_and_gradient(v + e, axes, task.params)[0]
                    - icr_potential_and_gradient(v - e, axes, task.params)[0]
                )
                / (2 * STEP)
                for e in np.eye(3) * STEP
            ]
        )
        assert np.linalg.norm(tau[:3]) > 1e-3
        expected = -ctx.base_mass * grad  # eqs. (14) and (16)
        assert np.linalg.norm(tau[:3] - expected) <= TOLERANCE * np.linalg.norm(expected)
        assert np.all(tau[UPPER] == 0.0)
