"""Benchmark: ``python -m justin_viser.bench [--seconds S]`` prints the cycle-time figures.

Two closed-loop runs of the paper's step experiment (a 0.2 m step of the right TCP, then rest),
timing each part of every 1 ms cycle: the controller (eq. 21), the MuJoCo step, and the whole
cycle against simulated time (the real-time factor).  The first run has only the main task and
the stabilizing null-space terms (torso and base impedance, null-space damping), the second every
subtask of Sec. III-B, with the number of collision pairs evaluated per cycle.  Pinocchio's
``computeAllTerms`` on the same model is timed for scale.
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np
import pinocchio as pin

from .simulation import Simulation


def speed_probe() -> float:
    """Seconds a fixed pure-Python loop takes now: virtual machines' speed drifts (here by up to 2.4x within an
    hour), so figures taken at different times are compared through it."""
    start, total = time.perf_counter(), 0
    for i in range(3_000_000):
        total += i * i
    return time.perf_counter() - start


def _percentiles(samples_s: list[float]) -> tuple[float, float]:
    us = np.array(samples_s) * 1e6
    return float(np.median(us)), float(np.percentile(us, 99))


MAIN_TASK_ONLY = ("torso", "base", "damping")


def run(seconds: float = 5.0, every_subtask: bool = True) -> dict[str, float]:
    """Time ``seconds`` of closed loop; returns the figures (microseconds, real-time factor, pairs per cycle)."""
    sim = Simulation()
    for name in sim.subtask_names:
        sim.set_subtask_enabled(name, every_subtask or name in MAIN_TASK_ONLY)
    p, wxyz = sim.tcp_pose("right")
    sim.set_tcp_target("right", p + [0.2, 0.0, 0.0], wxyz, smooth=False)
    controller_s, plant_s = [], []
    controller, plant = sim.controller, sim.plant
    original_compute, original_step = controller.compute, plant.step

    scene = sim.controller.subtask("self_collision_I").scene
    pairs = []

    def timed_compute(*args, **kwargs):
        start = time.perf_counter()
        out = original_compute(*args, **kwargs)
        controller_s.append(time.perf_counter() - start)
        pairs.append(scene.evaluated)
        return out

    def timed_step():
        start = time.perf_counter()
        original_step()
        plant_s.append(time.perf_counter() - start)

    controller.compute, plant.step = timed_compute, timed_step
    start = time.perf_counter()
    sim.step(seconds)
    wall = time.perf_counter() - start
    controller.compute, plant.step = original_compute, original_step

    model, data = sim.robot.pin_model, sim.robot.pin_data()
    q, v = sim.plant.data.qpos.copy(), sim.plant.data.qvel.copy()
    terms_s = []
    for _ in range(2000):
        t0 = time.perf_counter()
        pin.computeAllTerms(model, data, q, v)
        terms_s.append(time.perf_counter() - t0)
    c_med, c_p99 = _percentiles(controller_s)
    p_med, p_p99 = _percentiles(plant_s)
    return {
        "controller_median_us": c_med,
        "controller_p99_us": c_p99,
        "plant_step_median_us": p_med,
        "plant_step_p99_us": p_p99,
        "real_time_factor": seconds / wall,
        "pinocchio_compute_all_terms_us": _percentiles(terms_s)[0],
        "model_dofs": float(model.nv),
        "collision_pairs_per_cycle": float(np.mean(pairs)) if every_subtask else 0.0,
        "collision_pairs_listed": float(len(scene.pairs)),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=5.0, help="simulated seconds to time (default 5)")
    args = parser.parse_args()
    probe_before = speed_probe()
    main = run(args.seconds, every_subtask=False)
    full = run(args.seconds, every_subtask=True)
    probe = (probe_before + speed_probe()) / 2
    print(f"justin-viser benchmark on {platform.processor() or platform.machine()}, Python {platform.python_version()}")
    print(f"  speed probe (pure-Python loop, lower is faster)  {probe:.3f} s")
    for label, f in (("main task", main), ("every subtask", full)):
        print(f"  controller cycle, {label:13s} median {f['controller_median_us']:7.1f} us   p99 {f['controller_p99_us']:7.1f} us")
    print(f"  collision pairs evaluated per cycle  {full['collision_pairs_per_cycle']:.1f} of {full['collision_pairs_listed']:.0f} listed")
    for label, f in (("main task", main), ("every subtask", full)):
        print(f"  plant step (MuJoCo), {label:13s} median {f['plant_step_median_us']:7.1f} us   p99 {f['plant_step_p99_us']:7.1f} us")
        print(f"  closed loop, {label:13s} real-time factor {f['real_time_factor']:.2f} ({args.seconds:g} s simulated)")
    print(f"  pinocchio computeAllTerms ({main['model_dofs']:.0f} dofs)  median {main['pinocchio_compute_all_terms_us']:.1f} us")


if __name__ == "__main__":
    main()
