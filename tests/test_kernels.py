"""Every compiled kernel agrees with its pure-Python form (numba's ``py_func``) to 1e-10 relative.

The closed loop runs a few cycles in pure Python, every kernel replaced by a recorder that keeps its
arguments and runs ``py_func`` (so the kernels it calls are recorded too), from states where every
subtask acts: hands near each other (self-collision pairs within both levels), an arm near its
singularity, joints near their end stops, the base's ICR near a wheel, an obstacle beside the base, a TCP
target moving and one out of reach.  Each recorded call is then replayed through the compiled kernel and its
``py_func``.
"""

import copy
import sys

import numpy as np
import pytest

from justin_viser import Simulation
from justin_viser.compiled import KERNELS
from justin_viser.controller.cartesian import TaskModes

CALLS_PER_PHASE = 10  # recorded calls per kernel and state
TOLERANCE = 1e-10


class Recorder:
    """Stands in for a kernel: records copies of its arguments (the first few in each state), then runs its
    pure-Python form."""

    def __init__(self, kernel, calls, phase):
        self.kernel, self.calls, self.phase = kernel, calls, phase

    def __call__(self, *args):
        recorded = self.calls.setdefault(self.kernel, {}).setdefault(self.phase[0], [])
        if len(recorded) < CALLS_PER_PHASE:
            recorded.append(copy.deepcopy(args))
        return self.kernel.py_func(*args)


def agree(a, b) -> bool:
    """Compiled output ``a`` equals the pure-Python output ``b`` to TOLERANCE relative (eigenvectors up to sign)."""
    if isinstance(b, TaskModes):
        return (
            agree(a.k_sqrt, b.k_sqrt)
            and agree(a.mu, b.mu)
            and agree(a.u @ np.diag(a.mu) @ a.u.T, b.u @ np.diag(b.mu) @ b.u.T)
        )
    if b is None:  # a kernel that writes its outputs in place
        return a is None
    if isinstance(b, tuple):
        return len(a) == len(b) and all(agree(x, y) for x, y in zip(a, b))
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape:
        return False
    if b.dtype == bool or np.issubdtype(b.dtype, np.integer):
        return bool(np.array_equal(a, b))
    if not np.array_equal(np.isfinite(a), np.isfinite(b)) or not np.array_equal(a[~np.isfinite(a)], b[~np.isfinite(b)]):
        return False
    finite = np.isfinite(b)
    scale = max(float(np.abs(b[finite]).max(initial=0.0)), 1e-9)
    return float(np.abs(a[finite] - b[finite]).max(initial=0.0)) <= TOLERANCE * scale


def random_state_until(sim, rng, found, tries=300):
    """Random upper-body configurations (inside the limits, at rest) until ``found(sim)`` after one cycle."""
    robot, c = sim.robot, sim.controller.coords
    lower = robot.pin_model.lowerPositionLimit[c.upper_q_index]
    upper = robot.pin_model.upperPositionLimit[c.upper_q_index]
    for _ in range(tries):
        sim.reset()
        q = robot.home.copy()
        q[c.upper_q_index] = np.clip(
            q[c.upper_q_index] + rng.uniform(-1, 1, len(lower)) * (upper - lower) / 2, lower + 0.05, upper - 0.05
        )
        q[robot.qpos_of("torso4_joint")] = -(q[robot.qpos_of("torso2_joint")] + q[robot.qpos_of("torso3_joint")])
        sim.plant.reset(q)
        sim.reset_targets()
        sim.step()
        if found(sim):
            return
    pytest.fail("no such state found")


def states(sim, rng):
    """Drive ``sim`` through the states named in the module docstring, a few cycles each (a generator)."""
    robot, c = sim.robot, sim.controller.coords
    upper = robot.pin_model.upperPositionLimit[c.upper_q_index]
    scene = sim.controller.subtask("self_collision_I").scene
    random_state_until(sim, rng, lambda s: (scene.distance[scene.in_range] < 0.05).any())
    yield "self-collision"
    arms = sim.controller.subtask("arm_singularity")
    random_state_until(sim, rng, lambda s: 0.0 < arms.last_m < arms.params.m0)
    yield "arm singularity"
    sim.reset()
    q = robot.home.copy()
    q[c.upper_q_index] = upper - 0.03  # every joint inside both end-stop zones
    q[robot.qpos_of("torso4_joint")] = -(q[robot.qpos_of("torso2_joint")] + q[robot.qpos_of("torso3_joint")])
    sim.plant.reset(q)
    sim.reset_targets()
    yield "end stops"
    sim.reset()
    sim.add_obstacle("box", "box", [0.3, 0.3, 0.5], [0.75, 0.0])
    sim.step(0.012)  # the cameras' next scan sees it
    axis = robot.design.wheel_axes_xy(sim.plant.leg_lengths())[0]
    w = 0.6
    sim.controller.base_velocity = np.array([-w * axis[1], w * axis[0], w])  # the ICR on a wheel's steering axis
    p, wxyz = sim.tcp_pose["right"]
    sim.set_tcp_target("right", p + [0.3, 0.1, 0.0], wxyz)  # moving desired frame
    sim.set_tcp_target("left", sim.tcp_pose["left"][0] + [0.0, 0.0, 5.0], wxyz, smooth=False)  # out of reach
    sim.set_base_target(0.2, -0.1, 0.3)
    yield "ICR, obstacle, targets"


@pytest.fixture(scope="module")
def recorded(robot):
    sim = Simulation(robot)
    calls, phase = {}, ["setup"]
    patches = [
        (module, name, value)
        for module in list(sys.modules.values())
        if getattr(module, "__name__", "").startswith("justin_viser")
        for name, value in list(vars(module).items())
        if any(value is k for k in KERNELS)
    ]
    rng = np.random.default_rng(16)
    try:
        for module, name, kernel in patches:
            setattr(module, name, Recorder(kernel, calls, phase))
        for phase[0] in states(sim, rng):
            for _ in range(3):
                sim.step()
    finally:
        for module, name, kernel in patches:
            setattr(module, name, kernel)
        for name in list(sim.obstacles):  # the model is shared by the session's Simulations (load() is cached)
            sim.remove_obstacle(name)
    assert not sim.messages or all("out of reach" in m for m in sim.messages), sim.messages
    return {
        kernel: [args for phase_calls in by_phase.values() for args in phase_calls]
        for kernel, by_phase in calls.items()
    }


def test_every_kernel_is_exercised(recorded):
    missing = [k.py_func.__qualname__ for k in KERNELS if k not in recorded]
    assert not missing, f"never called in the recorded cycles: {missing}"


def test_compiled_and_python_forms_agree(recorded):
    for kernel, calls in recorded.items():
        for args in calls:
            compiled_args, python_args = copy.deepcopy(args), copy.deepcopy(args)
            compiled, python = kernel(*compiled_args), kernel.py_func(*python_args)
            name = kernel.py_func.__qualname__
            assert agree(compiled, python), (name, compiled, python)
            for k, (x, y) in enumerate(zip(compiled_args, python_args)):  # outputs written in place
                assert agree(x, y), (name, f"argument {k}")


def written_torque(kernel, args) -> np.ndarray:
    """The torque a subtask's kernel writes into its last argument, at a recorded call (on a copy of it)."""
    args = copy.deepcopy(args)
    kernel.py_func(*args)
    return args[-1]


def test_states_reach_every_subtask(recorded):
    """The recorded states are the ones the kernels are meant to be checked at."""
    from justin_viser.controller.subtasks.end_stops import end_stops_torque
    from justin_viser.controller.subtasks.platform_collision import platform_collision_torque
    from justin_viser.controller.subtasks.platform_singularity import icr_field
    from justin_viser.controller.subtasks.self_collision import collision_torque

    assert any((args[0] < 0.06).any() for args in recorded[collision_torque])  # a pair within level I
    assert any(np.abs(written_torque(end_stops_torque, args)).max() > 0 for args in recorded[end_stops_torque])
    platform = recorded[platform_collision_torque]
    assert any(np.abs(written_torque(platform_collision_torque, args)).max() > 0 for args in platform)
    assert any(icr_field.py_func(*args)[0] > 0 for args in recorded[icr_field])


def test_the_warm_up_reaches_every_kernel_the_loop_calls(robot):
    """After Simulation() no kernel is loaded or compiled for the first time, whatever the loop does next: a first
    start compiles everything before the real-time loop runs (a compile inside it stalls the loop for seconds)."""
    sim = Simulation(robot)
    before = {k: len(k.signatures) for k in KERNELS}
    p, wxyz = sim.tcp_pose["right"]
    sim.set_tcp_target("right", p + [0.4, 0.0, 0.2], wxyz)
    sim.set_tcp_target("left", sim.tcp_pose["left"][0] + [0.0, 0.0, 5.0], wxyz, smooth=False)
    sim.set_base_target(0.3, 0.1, 0.4)
    sim.add_obstacle("post", "cylinder", [0.1, 1.0], [0.6, 0.3])
    try:
        sim.push("right_tcp", [0.0, 30.0, 0.0], 0.05)
        sim.step(0.3)
        sim.reset()
        sim.step(0.01)
    finally:  # the model is shared by every Simulation of the session (load() is cached): leave no obstacle in it
        sim.remove_obstacle("post")
    grown = [k.py_func.__qualname__ for k in KERNELS if len(k.signatures) > before[k]]
    assert not grown, f"first called after the warm-up: {grown}"


def test_rotation_log_and_exp_agree_with_pinocchio(rng):
    """The trajectory's SO(3) maps equal Pinocchio's log3 and exp3: at random, near the identity, near pi."""
    import pinocchio as pin

    from justin_viser.controller.trajectory import rotation_exp, rotation_log

    axes = rng.normal(size=(60, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = np.concatenate([rng.uniform(0.0, np.pi, 20), rng.uniform(0.0, 1e-4, 20), np.pi - rng.uniform(0, 1e-2, 20)])
    for vector in axes * angles[:, None]:
        rotation = pin.exp3(vector)
        assert np.abs(rotation_exp(vector) - rotation).max() < 1e-12
        assert np.abs(rotation_log(rotation) - pin.log3(rotation)).max() < 1e-9
    assert np.array_equal(rotation_log(np.eye(3)), np.zeros(3))
