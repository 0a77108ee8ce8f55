"""The whole-body impedance controller, closed loop against the plant (issue: eqs. 1-8, 20-21, 24-25)."""

import numpy as np
import pytest
import scipy.linalg
from conftest import random_configuration

from justin_viser import Simulation
from justin_viser.controller.cartesian import (
    modal_damping,
    modal_task_inertia,
    stiffness_diagonal,
    stiffness_wrenches,
    task_modes,
)
from justin_viser.controller.coordinates import N_CONTROLLED
from justin_viser.controller.projection import null_space_torque
from justin_viser.controller.subtasks import Level, Subtask


@pytest.fixture(scope="module")
def sim(robot):
    return Simulation(robot)


@pytest.fixture
def fresh(sim):
    sim.reset()
    return sim


def _main_task(controller, q):
    terms = controller.evaluator.evaluate(q, np.zeros(len(q)), controller.admittance.mass)
    minv = terms.inertia_inverse.copy()
    jac = terms.jacobian
    lam_inv = jac @ minv @ jac.T
    stiffness = stiffness_diagonal(controller.cartesian)
    modes = task_modes(lam_inv, stiffness, controller.cartesian.min_modal_frequency_radps)
    return jac, minv, lam_inv, stiffness, modes


def test_projection_is_dynamically_consistent(robot, sim, rng):
    checked = 0
    for _ in range(40):
        q = random_configuration(robot, rng)
        jac, minv, lam_inv, _, modes = _main_task(sim.controller, q)
        if np.linalg.cond(lam_inv) > 1e6:  # near a singularity the floored modes are meant to differ
            continue
        tau0 = rng.normal(size=N_CONTROLLED) * 50.0
        residual = jac @ minv @ null_space_torque(tau0, jac, minv, modal_task_inertia(modes))
        assert np.linalg.norm(residual) <= 1e-9 * np.linalg.norm(jac @ minv) * np.linalg.norm(tau0)
        checked += 1
    assert checked >= 20


def test_cartesian_modes_have_the_damping_ratio(robot, sim):
    jac, minv, lam_inv, stiffness, modes = _main_task(sim.controller, robot.home)
    damping = modal_damping(modes, 0.7)
    lam = np.linalg.inv(lam_inv)
    _, vectors = scipy.linalg.eigh(np.diag(stiffness), lam)
    for v in vectors.T:
        zeta = (v @ damping @ v) / (2.0 * np.sqrt((v @ np.diag(stiffness) @ v) * (v @ lam @ v)))
        assert abs(zeta - 0.70) <= 0.01


class _ConstantTorque(Subtask):
    name = "test_torque"

    def __init__(self, tau, level):
        super().__init__()
        self.tau, self.level = tau, level

    def torque(self, ctx):
        return self.tau


def _tcp_excursion(robot, tau, level, seconds=0.5):
    sim = Simulation(robot)
    sim.add_subtask(_ConstantTorque(tau, level))
    start = {s: sim.tcp_pose[s][0] for s in ("right", "left")}
    moved = 0.0
    for _ in range(int(seconds / sim.dt)):
        sim.step(sim.dt)
        moved = max(moved, *(np.linalg.norm(sim.tcp_pose[s][0] - start[s]) for s in start))
    arms = robot.groups["arms"].qpos
    return moved, np.linalg.norm(sim.plant.data.qpos[arms] - robot.home[arms])


def test_null_space_torques_leave_the_tcps_in_place(robot, rng):
    """From rest, a torque projected by N(J) moves the arms but (nearly) not the TCPs; unprojected it moves them."""
    tau = np.concatenate([rng.uniform(-0.5, 0.5, 3), rng.uniform(-0.5, 0.5, N_CONTROLLED - 3)])
    moved, joints = _tcp_excursion(robot, tau, Level.NULL)
    moved_raw, _ = _tcp_excursion(robot, tau, Level.TOP)
    assert joints > 0.05, "the null-space torque must actually move the robot"
    assert moved < 1e-3
    assert moved_raw > 5 * moved


def test_step_response(robot, fresh):
    sim = fresh
    p0, wxyz = sim.tcp_pose["right"]
    left0 = sim.tcp_pose["left"][0]
    base0 = sim.base_pose
    sim.set_tcp_target("right", p0 + [0.2, 0.0, 0.0], wxyz, smooth=False)
    sim.step(3.0)
    x = sim.log["tcp_position_right"][:, 0] - p0[0]
    t = sim.log["time"] - sim.log["time"][0]
    t63 = t[np.argmax(x >= 0.63 * 0.2)]
    assert 0.1 <= t63 <= 0.5
    assert x.max() < 1.25 * 0.2
    assert np.linalg.norm(sim.tcp_pose["right"][0] - (p0 + [0.2, 0.0, 0.0])) < 5e-3
    left_path = sim.log["tcp_position_left"] - left0
    assert np.linalg.norm(left_path, axis=1).max() < 1e-2
    assert sim.base_pose[0] - base0[0] > 0.01


def test_reach_beyond_the_arms_drives_the_base(robot, fresh):
    sim = fresh
    targets = {}
    for side in ("right", "left"):
        p, wxyz = sim.tcp_pose[side]
        targets[side] = p + [2.0, 0.0, 0.0]
        sim.set_tcp_target(side, targets[side], wxyz)
    effort = sim.controller.effort
    upper = sim.controller.coords.upper_q_index
    for _ in range(100):
        sim.step(0.1)
        tau = sim.last_command.joint_torques
        assert np.all(np.isfinite(tau))
        assert np.all(np.abs(tau[upper]) <= effort + 1e-9)
    for side in ("right", "left"):
        assert np.linalg.norm(sim.tcp_pose[side][0] - targets[side]) < 0.02
    assert sim.base_pose[0] > 1.0


def test_a_far_jump_is_reported_and_pulls_with_a_bounded_force(fresh):
    sim = fresh
    p, wxyz = sim.tcp_pose["right"]
    sim.set_tcp_target("right", p + [3.0, 0.0, 0.0], wxyz, smooth=False)
    sim.step(0.05)
    assert any("right TCP target out of reach" in m for m in sim.messages)
    params = sim.controller.cartesian
    errors = sim.last_command.tcp_errors
    assert np.linalg.norm(errors[:3]) > 2.5
    force = stiffness_wrenches(errors, params)[:3]
    assert np.linalg.norm(force) <= params.max_extension_m * params.translational_stiffness_n_per_m + 1e-9
    assert np.all(np.isfinite(sim.last_command.joint_torques))


def test_push_deflects_and_recovers(robot, fresh):
    sim = fresh
    target = sim.tcp_target["right"][0]
    sim.step(0.5)
    sim.push("right_tcp", [0.0, 40.0, 0.0], 0.5)
    sim.step(0.5)
    deflection = np.linalg.norm(sim.log["tcp_position_right"][-500:] - target, axis=1).max()
    assert deflection > 0.02
    sim.step(3.0)
    assert np.linalg.norm(sim.tcp_pose["right"][0] - target) < 5e-3


BAD_CALLS = [
    ("set_tcp_target", ("right", [np.nan, 0, 1], [1, 0, 0, 0])),
    ("set_tcp_target", ("right", [0, 0, 1], [0, 0, 0, 0])),
    ("set_tcp_target", ("right", [0, 0, 1], [1.1, 0, 0, 0])),
    ("set_tcp_target", ("right", [0, 0], [1, 0, 0, 0])),
    ("set_tcp_target", ("middle", [0, 0, 1], [1, 0, 0, 0])),
    ("set_tcp_target", ("left", [0, 0, np.inf], [1, 0, 0, 0])),
    ("push", ("nose", [1, 0, 0], 0.1)),
    ("push", ("right_tcp", [1, 0, 0], -0.1)),
    ("push", ("right_tcp", [np.nan, 0, 0], 0.1)),
    ("push", ("right_tcp", [1e6, 0, 0], 0.1)),
    ("push", ("right_tcp", [1, 0], 0.1)),
    ("step", (-1.0,)),
    ("step", (np.nan,)),
]


@pytest.mark.parametrize("method,args", BAD_CALLS, ids=[f"{m}{a}" for m, a in BAD_CALLS])
def test_bad_input_is_refused_and_changes_nothing(fresh, method, args):
    sim = fresh
    sim.step(0.05)
    before = (sim.time, sim.plant.data.qpos.copy(), sim.tcp_target["right"], sim.tcp_target["left"], len(sim.pushes))
    with pytest.raises(ValueError):
        getattr(sim, method)(*args)
    after = (sim.time, sim.plant.data.qpos.copy(), sim.tcp_target["right"], sim.tcp_target["left"], len(sim.pushes))
    assert before[0] == after[0] and np.array_equal(before[1], after[1]) and before[4] == after[4]
    for b, a in zip(before[2:4], after[2:4]):
        assert np.array_equal(b[0], a[0]) and np.array_equal(b[1], a[1])
    sim.step(0.05)  # and it goes on
    assert np.all(np.isfinite(sim.plant.data.qpos))


def test_nearly_unit_quaternions_are_normalized(fresh):
    p, wxyz = fresh.tcp_pose["right"]
    fresh.set_tcp_target("right", p, 1.005 * wxyz)
    assert np.isclose(np.linalg.norm(fresh.tcp_target["right"][1]), 1.0)


def test_a_diverging_plant_resets_to_home_with_a_message(fresh):
    sim = fresh
    sim.step(0.1)
    sim.plant.data.qvel[sim.robot.groups["arms"].dof[0]] = np.nan
    with pytest.warns(RuntimeWarning, match="diverged"):
        sim.step(0.01)
    assert "diverged" in sim.messages[-1]
    assert np.all(np.isfinite(sim.plant.data.qpos))
    body = np.concatenate([sim.robot.groups[g].qpos for g in ("base", "torso_all", "arms", "hands")])
    assert np.abs(sim.plant.data.qpos[body] - sim.robot.home[body]).max() < 1e-2
    sim.step(0.1)


class _BrokenSubtask(Subtask):
    name = "broken"

    def torque(self, ctx):
        return np.full(N_CONTROLLED, np.nan)


def test_a_subtask_level_must_be_a_level(sim):
    before = list(sim.controller.subtasks)
    with pytest.raises(TypeError, match="Level.TOP or Level.NULL"):
        sim.controller.add_subtask(_ConstantTorque(np.zeros(N_CONTROLLED), "top"))
    assert sim.controller.subtasks == before
    with pytest.raises(TypeError):
        Subtask()  # abstract: torque() is what a subtask is


def test_a_non_finite_subtask_torque_gives_a_safe_command(robot):
    sim = Simulation(robot)
    sim.add_subtask(_BrokenSubtask())
    sim.step(0.2)
    command = sim.last_command
    assert command.fault and "non-finite" in sim.messages[-1]
    assert np.all(np.isfinite(command.joint_torques)) and np.all(np.isfinite(command.base_velocity))
    assert np.linalg.norm(sim.tcp_pose["right"][0] - sim.tcp_target["right"][0]) < 0.02


def test_log_rows_hold_the_cycle_norms_under_their_names(fresh):
    sim = fresh
    p, wxyz = sim.tcp_pose["right"]
    sim.set_tcp_target("right", p + [0.3, 0.1, 0.0], wxyz)
    sim.step(0.3)
    command = sim.last_command
    for name, value in command.subtask_norms.items():
        assert sim.log.last(f"subtask_{name}") == value
    for name, value in command.addend_norms.items():
        assert sim.log.last(f"addend_{name}") == value
    assert len({round(v, 12) for v in command.subtask_norms.values()}) >= 3  # distinct values: a shift would show
