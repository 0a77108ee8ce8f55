"""Benchmark: ``python -m justin_viser.bench [--seconds S] [--only step|trajectory|overlays]`` prints the cycle-time
figures.

Three closed-loop workloads, timing each part of every 1 ms cycle: the controller (eq. 21), the
MuJoCo step, and the whole cycle (controller, plant, log, trajectory) against simulated time (the
real-time factor).  "step, main task": the paper's 0.2 m step with only the main task and the
stabilizing null-space terms (torso and base impedance, null-space damping); "step, every
subtask": the same with every subtask of Sec. III-B; "trajectory": the paper's 1 m forward and
back (Figs. 5-6), every subtask on.  Pinocchio's ``computeAllTerms`` on the same model is timed in
a tight loop right after each run (the reference of the ratio controller / computeAllTerms, which
holds across the machine's speed swings: it is the figure to compare), and every few cycles inside
the run, where it finds its data out of cache as the controller does.  "overlays": what the app's overlays, the
TCP states and the energy monitor cost, the hands close together and the base turning, against one cycle.
"""

from __future__ import annotations

import argparse
import gc
import platform
import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .energy import EnergyMonitor, EnergyParams
from .simulation import Simulation

MAIN_TASK_ONLY = ("torso", "base", "damping")
TERMS_EVERY = 5  # cycles between two timings of computeAllTerms inside the run


def speed_probe() -> float:
    """Seconds a fixed pure-Python loop takes now: virtual machines' speed drifts (here by up to 2.4x within an
    hour), so figures taken at different times are compared through it."""
    start, total = time.perf_counter(), 0
    for i in range(3_000_000):
        total += i * i
    return time.perf_counter() - start


@dataclass
class Workload:
    """A closed-loop run to time: which subtasks are on and how the right TCP's target moves."""

    name: str
    every_subtask: bool
    legs: tuple[tuple[float, bool, float], ...]  # (x offset of the target from the start (m), smooth, seconds)


def workloads(seconds: float) -> list[Workload]:
    """The step (main task only, then every subtask) over ``seconds``, and the 1 m trajectory (4 s out, 5 s back)."""
    return [
        Workload("step, main task", False, ((0.2, False, seconds),)),
        Workload("step, every subtask", True, ((0.2, False, seconds),)),
        Workload("trajectory, every subtask", True, ((1.0, True, 4.0), (0.0, True, 5.0))),
    ]


def run(workload: Workload) -> dict[str, float]:
    """Time ``workload``; returns the figures (microseconds, real-time factor, pairs per cycle)."""
    sim = Simulation()
    gc.freeze()  # as the app's worker does: the model and its data stay out of the collector's passes
    for name in sim.subtask_names:
        sim.set_subtask_enabled(name, workload.every_subtask or name in MAIN_TASK_ONLY)
    controller_s, plant_s, cycle_s, terms_s, pairs = [], [], [], [], []
    controller, plant = sim.controller, sim.plant
    original_compute, original_step = controller.compute, plant.step
    scene = sim.controller.subtask("self_collision_I").scene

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

    model, data = sim.robot.pin_model, sim.robot.pin_data()
    controller.compute, plant.step = timed_compute, timed_step
    start_position, wxyz = sim.tcp_pose["right"]
    for offset, smooth, seconds in workload.legs:
        sim.set_tcp_target("right", start_position + [offset, 0.0, 0.0], wxyz, smooth=smooth)
        for k in range(int(round(seconds / sim.dt))):
            start = time.perf_counter()
            sim.step()
            cycle_s.append(time.perf_counter() - start)
            if k % TERMS_EVERY == 0:
                d = sim.plant.data
                start = time.perf_counter()
                pin.computeAllTerms(model, data, d.qpos, d.qvel)
                terms_s.append(time.perf_counter() - start)
    controller.compute, plant.step = original_compute, original_step
    d = sim.plant.data
    tight_s = []
    for _ in range(2000):  # as Pinocchio's own benchmarks time it: in a tight loop, its data in cache
        start = time.perf_counter()
        pin.computeAllTerms(model, data, d.qpos, d.qvel)
        tight_s.append(time.perf_counter() - start)
    us = {
        name: np.array(samples) * 1e6
        for name, samples in (
            ("controller", controller_s),
            ("plant", plant_s),
            ("cycle", cycle_s),
            ("terms", terms_s),
            ("tight", tight_s),
        )
    }
    terms = float(np.median(us["tight"]))
    return {
        "controller_median_us": float(np.median(us["controller"])),
        "controller_p99_us": float(np.percentile(us["controller"], 99)),
        "plant_step_median_us": float(np.median(us["plant"])),
        "cycle_median_us": float(np.median(us["cycle"])),
        "real_time_factor": len(cycle_s) * sim.dt / float(np.sum(cycle_s)),
        "compute_all_terms_us": terms,
        "compute_all_terms_in_loop_us": float(np.median(us["terms"])),
        "controller_ratio_median": float(np.median(us["controller"])) / terms,
        "controller_ratio_p99": float(np.percentile(us["controller"], 99)) / terms,
        "model_dofs": float(model.nv),
        "collision_pairs_per_cycle": float(np.mean(pairs)) if workload.every_subtask else 0.0,
        "collision_pairs_listed": float(len(scene.pairs)),
    }


def mean_us(call, repeats: int) -> float:
    """Mean microseconds of ``call()``."""
    start = time.perf_counter()
    for _ in range(repeats):
        call()
    return (time.perf_counter() - start) / repeats * 1e6


def overlay_costs(repeats: int = 300) -> dict[str, float]:
    """Microseconds of each overlay's property (read once per 10 ms snapshot) and of the TCP states' update (every 10
    ms in ``step``), the hands close enough for a collision pair and the base turning; and of one cycle."""
    sim = Simulation()
    (right, wxyz), left = sim.tcp_pose["right"], sim.tcp_pose["left"][0]
    middle, gap = 0.5 * (right + left), np.array([0.0, 0.03, 0.0])
    sim.set_tcp_target("right", middle - gap, wxyz)
    sim.set_tcp_target("left", middle + gap, wxyz)
    sim.set_base_target(0.3, 0.3, 1.6)
    sim.step(1.5)
    return {
        "cycle": mean_us(sim.step, repeats),
        "collision_pairs": mean_us(lambda: sim.collision_pairs, repeats),
        "icr and steering axes": mean_us(lambda: (sim.icr, sim.steering_axes), repeats),
        "joint_ranges": mean_us(lambda: sim.joint_ranges, repeats),
        "manipulability": mean_us(lambda: sim.manipulability, repeats),
        "tcp states": mean_us(lambda: sim._update_feedback(sim.last_command), repeats),
        "energy: storage sample": energy_sample_us(sim, repeats),
    }


def energy_cycle_us(sim: Simulation, period_s: float, repeats: int) -> float:
    """Microseconds of an energy monitor's work after one plant step, sampling the storage function every
    ``period_s`` (0: at every call)."""
    monitor = EnergyMonitor(sim.controller, EnergyParams(period_s=period_s))
    d, dt = sim.plant.data, sim.dt
    positions, rotations = np.array([p for p, _ in sim.tcp_desired.values()]), np.zeros((2, 3, 3))
    rotations[:] = np.eye(3)
    return mean_us(lambda: monitor.cycle(sim.time, positions, rotations, d.qvel, dt), repeats)


def energy_sample_us(sim: Simulation, repeats: int) -> float:
    """Microseconds of one sample of the storage function (every 10 ms): the monitor sampling at every call, less
    one that does not."""
    return energy_cycle_us(sim, 0.0, repeats) - energy_cycle_us(sim, 1e9, repeats)


def print_overlay_costs() -> None:
    """The overlays' cost per snapshot and, spread over its 10 cycles, as a share of the cycle."""
    f = overlay_costs()
    probe = speed_probe()
    cycle = f.pop("cycle")
    print(f"overlays (speed probe after it {probe:.3f} s); one cycle {cycle:.0f} us")
    for name, us in f.items():
        print(f"  {name:<22} {us:6.1f} us every 10 ms = {100 * us / 10 / cycle:4.2f} % of the cycle")
    print(f"  together               {sum(f.values()):6.1f} us every 10 ms = {sum(f.values()) / 10 / cycle:.2%}")
    works = energy_cycle_us(Simulation(), 1e9, 300)
    print(f"  energy: works          {works:6.1f} us every cycle = {100 * works / cycle:4.2f} % of the cycle")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=5.0, help="simulated seconds of the step runs (default 5)")
    parser.add_argument("--only", choices=("step", "trajectory", "overlays"), help="run only these workloads")
    args = parser.parse_args()
    Simulation()  # compiles the control cycle on a first start, outside the timings
    print(f"justin-viser benchmark on {platform.processor() or platform.machine()}, Python {platform.python_version()}")
    if args.only in (None, "overlays"):
        print_overlay_costs()
    for workload in workloads(args.seconds):
        if args.only and not workload.name.startswith(args.only):
            continue
        f = run(workload)
        probe = speed_probe()
        print(f"{workload.name} (speed probe after it {probe:.3f} s; lower is faster)")
        print(
            f"  controller cycle      median {f['controller_median_us']:7.1f} us   p99 {f['controller_p99_us']:7.1f} us"
        )
        print(
            f"  computeAllTerms       median {f['compute_all_terms_us']:7.1f} us   "
            f"({f['model_dofs']:.0f} dofs, tight loop "
            f"after the run; {f['compute_all_terms_in_loop_us']:.1f} us between the cycles)"
        )
        print(
            f"  controller / computeAllTerms  median {f['controller_ratio_median']:5.2f}   p99 "
            f"{f['controller_ratio_p99']:5.2f}"
        )
        print(f"  plant step (MuJoCo)   median {f['plant_step_median_us']:7.1f} us")
        print(
            f"  whole cycle           median {f['cycle_median_us']:7.1f} us   real-time factor "
            f"{f['real_time_factor']:.2f} (headless)"
        )
        if workload.every_subtask:
            print(
                f"  collision pairs measured per cycle  {f['collision_pairs_per_cycle']:.1f} of "
                f"{f['collision_pairs_listed']:.0f} listed"
            )


if __name__ == "__main__":
    main()
