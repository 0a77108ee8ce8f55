"""The paper's first experiment (Fig. 4): a 0.2 m forward step of the right TCP's desired frame."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

import numpy as np
from matplotlib.figure import Figure

from ..controller.cartesian import CartesianImpedanceParams
from ..simulation import Simulation
from .common import (
    ENERGY_PANEL,
    LOG_CHANNELS,
    Progress,
    Result,
    energy_metrics,
    panel_figure,
    plot_energy,
    save_figure,
    write_log_csv,
    write_metrics_csv,
)
from .metrics import overshoot_percent, time_to_fraction

NAME = "step"
PANELS = (
    "right TCP x: measured and desired (m)",
    "right TCP y: deviation from its start (mm)",
    "right TCP z: deviation from its start (mm)",
    "base velocity commanded by the admittance, eq. (2)",
    ENERGY_PANEL,
)


@dataclass
class StepConfig:
    """The step of Fig. 4: its size along world x, the impedance, and how long to watch."""

    step_m: float = 0.2
    stiffness_n_per_m: float = 500.0
    damping_ratio: float = 0.7
    settle_s: float = 0.5  # at rest before the step
    watch_s: float = 4.0  # after the step

    @classmethod
    def quick(cls) -> "StepConfig":
        """The same step, watched for a shorter time (the test suite's)."""
        return cls(settle_s=0.2, watch_s=2.0)


def step_metrics(
    t: np.ndarray,
    position: np.ndarray,
    start: np.ndarray,
    step_m: float,
    base_velocity: np.ndarray,
    base_pose: np.ndarray,
) -> dict[str, float]:
    """Fig. 4's figures of merit from the samples after the step (t from 0 at the step)."""
    progress = (position[:, 0] - start[0]) / step_m
    target = start + np.array([step_m, 0.0, 0.0])
    peak = int(np.argmax(base_velocity[:, 0]))
    return {
        "time_constant_s": time_to_fraction(t, progress, 1.0 - np.exp(-1.0)),
        "overshoot_percent": overshoot_percent(progress),
        "steady_state_error_mm": float(np.linalg.norm(position[-1] - target)) * 1e3,
        "steady_state_error_x_mm": float(target[0] - position[-1, 0]) * 1e3,
        "cross_axis_y_max_mm": float(np.max(np.abs(position[:, 1] - start[1]))) * 1e3,
        "cross_axis_z_max_mm": float(np.max(np.abs(position[:, 2] - start[2]))) * 1e3,
        "base_peak_vx_mps": float(base_velocity[peak, 0]),
        "base_peak_vx_time_s": float(t[peak]),
        "base_travel_x_m": float(base_pose[-1, 0] - base_pose[0, 0]),
    }


def plot(t: np.ndarray, log, start: np.ndarray) -> Figure:
    """Fig. 4: x, y, z of the right TCP and the base velocity against time since the step; the energy balance."""
    position, desired, base_velocity = log["tcp_position_right"], log["tcp_desired_right"], log["base_velocity"]
    fig, (ax_x, ax_y, ax_z, ax_b, ax_e) = panel_figure(PANELS, height_per_panel_in=1.8)
    ax_x.plot(t, position[:, 0], label="measured")
    ax_x.plot(t, desired[:, 0], "--", label="desired")
    ax_y.plot(t, (position[:, 1] - start[1]) * 1e3)
    ax_z.plot(t, (position[:, 2] - start[2]) * 1e3)
    for k, label in enumerate(("$v_x$ (m/s)", "$v_y$ (m/s)", r"$v_\theta$ (rad/s)")):
        ax_b.plot(t, base_velocity[:, k], label=label)
    ax_x.legend(loc="lower right", fontsize=8)
    ax_b.legend(loc="upper right", fontsize=8)
    plot_energy(ax_e, t, log)
    ax_e.set_xlabel("time since the step (s)")
    fig.suptitle("Step response of the right TCP, 0.2 m in x, 500 N/m, damping ratio 0.7 (cf. Fig. 4)", fontsize=10)
    return fig


def run(config: StepConfig | None = None, out: Path | None = None, progress: TextIO | None = None) -> Result:
    """Run the step experiment; write step.csv, step_metrics.csv and step.png to ``out``."""
    config = config or StepConfig()
    out = Path(out) if out is not None else Path("out") / NAME
    out.mkdir(parents=True, exist_ok=True)
    wall = time.perf_counter()
    sim = Simulation(
        cartesian=CartesianImpedanceParams(
            translational_stiffness_n_per_m=config.stiffness_n_per_m, damping_ratio=config.damping_ratio
        )
    )
    bar = Progress(NAME, config.settle_s + config.watch_s, progress)
    bar.advance(sim, config.settle_s)
    start, wxyz = sim.tcp_pose["right"]
    t_step = sim.time
    sim.set_tcp_target("right", start + [config.step_m, 0.0, 0.0], wxyz, smooth=False)
    bar.advance(sim, config.watch_s)

    log = sim.log
    t = log["time"] - t_step
    after = t > 0.0
    metrics = step_metrics(
        t[after],
        log["tcp_position_right"][after],
        start,
        config.step_m,
        log["base_velocity"][after],
        log["base_pose"][after],
    ) | energy_metrics(log)
    figure = plot(t, log, start)
    files = [
        write_log_csv(out / f"{NAME}.csv", sim, LOG_CHANNELS),
        write_metrics_csv(out / f"{NAME}_metrics.csv", metrics),
        save_figure(figure, out / f"{NAME}.png", "step response (Fig. 4)"),
    ]
    return Result(NAME, metrics, {NAME: figure}, files, time.perf_counter() - wall, list(sim.messages))
