"""The energy monitor (justin_viser.energy): passivity where theory gives it, and the ports' bookkeeping."""

import numpy as np
import pytest

from justin_viser import Simulation
from justin_viser.controller.admittance import AdmittanceParams
from justin_viser.energy import ENERGY

BRAKED = AdmittanceParams(damping=np.array([1e5, 1e5, 1e5]))  # the base held still: N s/m, N s/m, N m s


@pytest.fixture(scope="module")
def main_task_only(robot):
    """The base held, every subtask off: the main task of eqs. (4)-(8) alone, which theory makes passive."""
    sim = Simulation(robot, admittance=BRAKED)
    for name in sim.subtask_names:
        sim.set_subtask_enabled(name, False)
    return sim


def watch(sim: Simulation, seconds: float) -> list:
    """The balance at every sample (10 ms) over ``seconds``."""
    out = []
    for _ in range(int(round(seconds / 0.01))):
        sim.step(0.01)
        out.append(sim.energy)
    return out


def test_after_a_step_the_main_task_never_gains_energy(main_task_only):
    sim = main_task_only
    sim.reset()
    sim.step(0.2)
    p, wxyz = sim.tcp_pose["right"]
    sim.set_tcp_target("right", p + [0.2, 0.0, 0.0], wxyz, smooth=False)
    sim.step(0.01)
    start = sim.energy
    assert start.springs == pytest.approx(0.5 * 500.0 * 0.2**2, rel=0.02)  # the jump stored 1/2 k 0.2^2
    assert start.injected_targets == pytest.approx(start.springs, rel=0.02)
    balances = watch(sim, 3.0)
    storage = np.array([b.storage for b in balances])
    assert storage.max() <= 1.01 * start.storage
    assert storage[-1] < 0.05 * start.storage  # it settled: the damping took the energy out
    end = balances[-1]
    assert end.dissipated["main task"] > 0.9 * start.storage
    assert end.null_space == 0.0 and end.injected_external == 0.0  # no null-space subtask, no push
    assert abs(end.residual) < 0.01 * end.injected_targets  # the balance closes where the model is the plant


def test_a_push_injects_at_least_what_the_storage_gains(main_task_only):
    sim = main_task_only
    sim.reset()
    sim.step(0.2)
    before = sim.energy
    start = sim.tcp_pose["right"].position
    force = np.array([0.0, 40.0, 0.0])
    sim.push("right_tcp", force, 0.5)
    balances = watch(sim, 0.5)
    moved = sim.tcp_pose["right"].position - start
    during = watch(sim, 1.0)
    injected = balances[-1].injected_external + balances[-1].external_on_base
    assert injected == pytest.approx(force @ moved, rel=0.02)  # a constant force's work: F . displacement
    assert injected > 1.0
    for b in balances + during:
        gained = b.storage - before.storage
        assert gained <= b.injected_external + 0.01 * balances[-1].injected_external
    end = during[-1]
    assert end.injected_external == pytest.approx(during[2].injected_external, rel=1e-12)  # the push has ended
    assert abs(end.residual) < 0.01 * end.injected_external


def test_a_new_base_target_is_energy_put_in_by_the_targets(robot):
    sim = Simulation(robot)
    sim.step(0.05)
    before = sim.energy.injected_targets
    x, y, theta = sim.base_pose
    sim.set_base_target(x + 1.0, y, theta)
    sim.step(0.01)
    b = sim.energy
    base = sim.subtask("base").params
    assert b.injected_targets - before == pytest.approx(0.5 * base.translational_stiffness_n_per_m, rel=0.02)
    assert abs(b.dissipated["base"]) < 0.01 * (b.injected_targets - before)  # not mistaken for its dissipation


def test_the_whole_system_logs_a_finite_balance(robot):
    sim = Simulation(robot)
    p, wxyz = sim.tcp_pose["right"]
    sim.set_tcp_target("right", p + [0.3, 0.0, 0.0], wxyz)
    sim.step(1.0)
    sim.push("left_tcp", [0.0, 0.0, -30.0], 0.3)
    sim.step(1.0)
    columns = [sim.log[f"energy_{k}"] for k in ENERGY]
    assert all(np.isfinite(c).all() for c in columns)
    b = sim.energy
    assert b.injected_targets > 0.0 and b.injected_external != 0.0
    assert b.dissipated["damping"] > 0.0 and b.dissipated["admittance"] > 0.0  # eq. (20) and eq. (2) dissipate
    assert sim.log["energy_storage"][-1] == pytest.approx(b.storage)
    assert b.storage == pytest.approx(b.kinetic + b.springs + sum(b.potentials.values()))
