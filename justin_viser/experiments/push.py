"""The paper's third experiment (Fig. 7): someone pushes the right TCP away, twice, and lets go.

The paper's human pushes at t = 1 s and t = 5 s; here two 40 N pushes of 0.5 s act at the TCP,
the first backwards (world -x, toward the robot), the second sideways (world +y, toward its left
hand), so that both the base's vx and vy answer.  The TCP's desired frame does not move.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

import numpy as np
from matplotlib.figure import Figure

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
from .metrics import settling_time

NAME = "push"
PANELS = (
    "right TCP: translational deviation from its desired frame (mm)",
    "right TCP: rotational deviation from its desired frame (deg)",
    "platform commands from the admittance, eq. (2)",
    ENERGY_PANEL,
)


@dataclass
class PushConfig:
    """Two pushes on the right TCP: onsets, direction (world frame), force, duration, and the run's end."""

    times_s: tuple[float, ...] = (1.0, 5.0)
    directions: tuple[tuple[float, float, float], ...] = ((-1.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    force_n: float = 40.0
    duration_s: float = 0.5
    end_s: float = 9.5
    band_m: float = 0.005  # "settled": within this distance of the desired position

    @classmethod
    def quick(cls) -> "PushConfig":
        """The same pushes, the last one watched for 3.1 s instead of 4 s (the test suite's)."""
        return cls(end_s=8.6)


def push_metrics(
    t: np.ndarray,
    deviation: np.ndarray,
    direction: np.ndarray,
    base_velocity: np.ndarray,
    onset: float,
    release: float,
    until: float,
    band_m: float,
) -> dict[str, float]:
    """One push's figures: peak deviation, settling after release, overshoot past the target, base response."""
    during = (t >= onset) & (t < until)
    after = (t >= release) & (t < until)
    distance = np.linalg.norm(deviation, axis=1)
    along = deviation @ direction  # > 0: where the push sent it; < 0: past the target
    return {
        "peak_deviation_mm": float(distance[during].max()) * 1e3,
        "settling_time_s": settling_time(t[after], distance[after], band_m),
        "overshoot_after_release_mm": max(float(-along[after].min()), 0.0) * 1e3,
        "base_peak_speed_mps": float(np.linalg.norm(base_velocity[during, :2], axis=1).max()),
    }


def plot(
    t: np.ndarray,
    deviation: np.ndarray,
    rotation_deg: np.ndarray,
    log,
    pushes: list[tuple[float, float]],
    band_m: float,
) -> Figure:
    """Fig. 7: TCP deviations and platform commands, the pushes shaded; the energy balance."""
    base_velocity = log["base_velocity"]
    fig, (ax_t, ax_r, ax_b, ax_e) = panel_figure(PANELS, height_per_panel_in=2.0)
    for k, axis in enumerate("xyz"):
        ax_t.plot(t, deviation[:, k] * 1e3, label=axis)
        ax_r.plot(t, rotation_deg[:, k], label=f"about {axis}")
    for k, label in enumerate(("$v_x$ (m/s)", "$v_y$ (m/s)", r"$v_\theta$ (rad/s)")):
        ax_b.plot(t, base_velocity[:, k], label=label)
    plot_energy(ax_e, t, log)
    for ax in (ax_t, ax_r, ax_b, ax_e):
        for onset, release in pushes:
            ax.axvspan(onset, release, color="orange", alpha=0.25, lw=0)
    for ax in (ax_t, ax_r, ax_b):
        ax.legend(loc="upper right", fontsize=7)
    for sign in (-1, 1):
        ax_t.axhline(sign * band_m * 1e3, color="0.5", lw=0.8, ls=":")
    ax_e.set_xlabel("time (s); shaded: pushed; dotted: the settling band")
    fig.suptitle(
        "Pushes on the right TCP at 1 s (backwards) and 5 s (sideways), 40 N for 0.5 s (cf. Fig. 7)", fontsize=10
    )
    return fig


def run(config: PushConfig | None = None, out: Path | None = None, progress: TextIO | None = None) -> Result:
    """Run the push experiment; write push.csv, push_metrics.csv and push.png to ``out``."""
    config = config or PushConfig()
    out = Path(out) if out is not None else Path("out") / NAME
    out.mkdir(parents=True, exist_ok=True)
    wall = time.perf_counter()
    sim = Simulation()
    bar = Progress(NAME, config.end_s, progress)
    directions = [np.array(d, dtype=float) / np.linalg.norm(d) for d in config.directions]
    for onset, direction in zip(config.times_s, directions):
        bar.advance(sim, onset - sim.time)
        sim.push("right_tcp", config.force_n * direction, config.duration_s)
    bar.advance(sim, config.end_s - sim.time)

    log = sim.log
    t = log["time"]
    error = log["tcp_error_right"]
    deviation = error[:, :3]
    # The orientation error is sin(phi) times the axis: back to an angle for the plot.
    rotation_deg = np.degrees(np.arcsin(np.clip(error[:, 3:], -1.0, 1.0)))
    pushes = [(onset, onset + config.duration_s) for onset in config.times_s]
    ends = [*config.times_s[1:], np.inf]  # each push is judged until the next one starts
    metrics: dict[str, float] = {}
    for k, ((onset, release), until, direction) in enumerate(zip(pushes, ends, directions), start=1):
        for key, value in push_metrics(
            t, deviation, direction, log["base_velocity"], onset, release, until, config.band_m
        ).items():
            metrics[f"push{k}_{key}"] = value
    metrics["final_error_mm"] = float(np.linalg.norm(deviation[-1])) * 1e3
    metrics |= energy_metrics(log)
    figure = plot(t, deviation, rotation_deg, log, pushes, config.band_m)
    files = [
        write_log_csv(out / f"{NAME}.csv", sim, LOG_CHANNELS),
        write_metrics_csv(out / f"{NAME}_metrics.csv", metrics),
        save_figure(figure, out / f"{NAME}.png", "push response (Fig. 7)"),
    ]
    return Result(NAME, metrics, {NAME: figure}, files, time.perf_counter() - wall, list(sim.messages))
