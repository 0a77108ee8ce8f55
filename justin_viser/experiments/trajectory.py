"""The paper's second experiment (Figs. 5-6): the right TCP 1 m forward and back again, smoothly.

The TCP comes back to where it started, the robot does not: the base's commands on the way out
and back are not mirror images, so the redundant joints end elsewhere (the paper's Fig. 5 right).
"""

from __future__ import annotations

import csv
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

import numpy as np
from matplotlib.figure import Figure

from ..controller.cartesian import CartesianImpedanceParams
from ..controller.coordinates import N_BASE
from ..controller.subtasks import Level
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
from .snapshots import Marker, Snapshots, View, render

NAME = "trajectory"
PANELS = (
    "right TCP: measured (solid) and desired (dashed), world frame (m)",
    "norms of the active null-space subtasks (footnote 4)",
    "norms of the addends of eq. (21) (footnote 4)",
    "base velocities commanded by the admittance, eq. (2)",
    ENERGY_PANEL,
)
SNAPSHOT_PANELS = (
    "start",
    "middle: 1 m forward",
    "end: back at the start",
    "joint-space difference, end minus start (deg)",
)
JOINT_GROUPS = ("base", "torso", "right_arm", "left_arm")
ADDENDS = {
    "cart": r"$\tau_{cart}$ (main task, eq. 8)",
    "ca_I": r"$\tau_{ca,I}$ (top-priority avoidance)",
    "null": r"$N(J)\,\tau_{null}$ (eqs. 22-24)",
}
_ACTIVE = 1e-9  # a subtask norm above this counts as taking part


@dataclass
class TrajectoryConfig:
    """Fig. 6's run: the distance, the impedance, and how long each leg is given (travel and settling)."""

    distance_m: float = 1.0
    translational_stiffness_n_per_m: float = 500.0
    rotational_stiffness_nm_per_rad: float = 100.0
    damping_ratio: float = 0.7
    settle_s: float = 0.5
    forward_s: float = 5.0  # the desired frame needs about 3 s for 1 m (trajectory limits), then settling
    back_s: float = 7.0
    snapshots: bool = True

    @classmethod
    def quick(cls) -> "TrajectoryConfig":
        """The same motion with shorter holds (the test suite's)."""
        return cls(settle_s=0.2, forward_s=4.0, back_s=5.0)


def joint_vector(sim: Simulation) -> tuple[list[str], np.ndarray]:
    """Names and positions of the base and the upper body's controlled joints."""
    positions = sim.joint_positions
    names = [n for g in JOINT_GROUPS for n in sim.robot.groups[g].names]
    return names, np.array([positions[n] for n in names])


def quaternion_angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    """Angle (deg) of the rotation between two unit quaternions."""
    return float(np.degrees(2.0 * np.arccos(min(abs(float(a @ b)), 1.0))))


def _short(name: str) -> str:
    return name.removesuffix("_joint").replace("right_arm", "r").replace("left_arm", "l")


def write_joints_csv(path: Path, names: list[str], start: np.ndarray, middle: np.ndarray, end: np.ndarray) -> Path:
    """Start, middle and end joint positions and the end-minus-start difference (rad, or m for base x, y)."""
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["joint", "start", "middle", "end", "end_minus_start"])
        for row in zip(names, start, middle, end, end - start):
            writer.writerow([row[0], *(f"{v:.6g}" for v in row[1:])])
    return path


def plot(t: np.ndarray, log, subtasks: list[str], phases: tuple[float, float]) -> Figure:
    """Fig. 6: TCP trajectory, subtask norms, addend norms of eq. (21), base velocities; the energy balance."""
    fig, (ax_p, ax_s, ax_a, ax_b, ax_e) = panel_figure(PANELS, height_per_panel_in=2.1)
    position, desired = log["tcp_position_right"], log["tcp_desired_right"]
    for k, axis in enumerate("xyz"):
        (line,) = ax_p.plot(t, position[:, k], label=axis)
        ax_p.plot(t, desired[:, k], "--", color=line.get_color())
    for name in subtasks:
        ax_s.plot(t, log[f"subtask_{name}"], label=name)
    for key, label in ADDENDS.items():
        ax_a.plot(t, log[f"addend_{key}"], label=label)
    for k, label in enumerate(("$v_x$ (m/s)", "$v_y$ (m/s)", r"$v_\theta$ (rad/s)")):
        ax_b.plot(t, log["base_velocity"][:, k], label=label)
    for ax in (ax_s, ax_a):
        ax.set_yscale("symlog", linthresh=1e-3)  # norms span decades and touch zero
    for ax in (ax_p, ax_s, ax_a, ax_b):
        ax.legend(loc="upper right", fontsize=7, ncol=2)
    plot_energy(ax_e, t, log)
    for ax in (ax_p, ax_s, ax_a, ax_b, ax_e):
        for t_phase in phases:
            ax.axvline(t_phase, color="0.5", lw=0.8, ls=":")
    ax_e.set_xlabel("time (s); dotted: the forward and the backward target are set")
    fig.suptitle("Right TCP 1 m forward and back, 500 N/m, 100 Nm/rad, damping ratio 0.7 (cf. Fig. 6)", fontsize=10)
    return fig


def plot_snapshots(snapshots: Snapshots, names: list[str], difference: np.ndarray) -> Figure:
    """Fig. 5: start, middle and end configurations, and the joint-space difference end minus start."""
    fig = Figure(figsize=(11.0, 6.6), layout="constrained")
    axes = fig.subplot_mosaic([["start", "middle", "end"], ["diff", "diff", "diff"]], height_ratios=[3, 2])
    for key, title in zip(("start", "middle", "end"), SNAPSHOT_PANELS):
        ax = axes[key]
        ax.set_title(title, fontsize=10, loc="left")
        ax.set_axis_off()
        if snapshots.images:
            ax.imshow(snapshots.images[("start", "middle", "end").index(key)])
        else:
            ax.text(
                0.5, 0.5, snapshots.message, ha="center", va="center", wrap=True, fontsize=8, transform=ax.transAxes
            )
    ax = axes["diff"]
    ax.set_title(SNAPSHOT_PANELS[3], fontsize=10, loc="left")
    # Torso and arms in degrees; the base (metres and radians) goes into the note.
    ax.bar([_short(n) for n in names[N_BASE:]], np.degrees(difference[N_BASE:]))
    ax.tick_params(axis="x", labelrotation=60, labelsize=7)
    ax.grid(True, axis="y", alpha=0.3)
    ax.text(
        0.01,
        0.95,
        f"base moved dx = {difference[0]:+.3f} m, dy = {difference[1]:+.3f} m, "
        f"dtheta = {np.degrees(difference[2]):+.1f} deg",
        transform=ax.transAxes,
        va="top",
        fontsize=8,
    )
    fig.suptitle(
        "Snapshots (red sphere: the right TCP's start; green cube: its intermediate location; cf. Fig. 5)", fontsize=10
    )
    return fig


def run(config: TrajectoryConfig | None = None, out: Path | None = None, progress: TextIO | None = None) -> Result:
    """Run the trajectory experiment; write trajectory*.csv, trajectory.png and trajectory_snapshots.png to ``out``."""
    config = config or TrajectoryConfig()
    out = Path(out) if out is not None else Path("out") / NAME
    out.mkdir(parents=True, exist_ok=True)
    wall = time.perf_counter()
    sim = Simulation(
        cartesian=CartesianImpedanceParams(
            translational_stiffness_n_per_m=config.translational_stiffness_n_per_m,
            rotational_stiffness_nm_per_rad=config.rotational_stiffness_nm_per_rad,
            damping_ratio=config.damping_ratio,
        )
    )
    bar = Progress(NAME, config.settle_s + config.forward_s + config.back_s, progress)
    bar.advance(sim, config.settle_s)
    start, wxyz = sim.tcp_pose["right"]
    names, q_start = joint_vector(sim)
    qpos = [sim.plant.data.qpos.copy()]
    t_forward = sim.time
    sim.set_tcp_target("right", start + [config.distance_m, 0.0, 0.0], wxyz)
    bar.advance(sim, config.forward_s)
    middle = sim.tcp_pose["right"][0]
    q_middle = joint_vector(sim)[1]
    qpos.append(sim.plant.data.qpos.copy())
    t_back = sim.time
    sim.set_tcp_target("right", start, wxyz)
    bar.advance(sim, config.back_s)
    end, wxyz_end = sim.tcp_pose["right"]
    q_end = joint_vector(sim)[1]
    qpos.append(sim.plant.data.qpos.copy())

    log = sim.log
    t = log["time"]
    null_tasks = [task.name for task in sim.controller.subtasks if task.level is Level.NULL]
    active = [n for n in null_tasks if np.nanmax(log[f"subtask_{n}"]) > _ACTIVE]
    difference = q_end - q_start
    upper = np.abs(difference[N_BASE:])
    forward, back = (t > t_forward) & (t <= t_back), t > t_back
    metrics = {
        "return_error_mm": float(np.linalg.norm(end - start)) * 1e3,
        "return_orientation_error_deg": quaternion_angle_deg(wxyz, wxyz_end),
        "forward_error_mm": float(np.linalg.norm(middle - start - [config.distance_m, 0.0, 0.0])) * 1e3,
        "joint_difference_max_deg": float(np.degrees(upper.max())),
        "joint_difference_norm_deg": float(np.degrees(np.linalg.norm(upper))),
        "base_end_offset_m": float(np.linalg.norm(difference[:2])),
        "base_end_rotation_deg": float(np.degrees(difference[2])),
        "base_peak_speed_mps": float(np.max(np.linalg.norm(log["base_velocity"][:, :2], axis=1))),
        "base_peak_rate_radps": float(np.max(np.abs(log["base_velocity"][:, 2]))),
    }
    for key in ADDENDS:
        metrics[f"peak_addend_{key}"] = float(np.nanmax(log[f"addend_{key}"]))
    for name in active:
        metrics[f"peak_{name}_forward"] = float(np.nanmax(log[f"subtask_{name}"][forward]))
        metrics[f"peak_{name}_back"] = float(np.nanmax(log[f"subtask_{name}"][back]))
    metrics |= energy_metrics(log)

    snapshots = (
        Snapshots(message="no snapshots: switched off")
        if not config.snapshots
        else render(
            qpos,
            [Marker(tuple(start), (0.9, 0.1, 0.1, 1.0)), Marker(tuple(middle), (0.1, 0.75, 0.1, 1.0), "box")],
            View(lookat=(float(start[0] + 0.3 * config.distance_m), float(start[1]), 0.75)),
        )
    )
    figure = plot(t, log, active, (t_forward, t_back))
    snapshot_figure = plot_snapshots(snapshots, names, difference)
    channels = [*LOG_CHANNELS, *(f"addend_{k}" for k in ADDENDS), *(f"subtask_{n}" for n in sim.subtask_names)]
    files = [
        write_log_csv(out / f"{NAME}.csv", sim, channels),
        write_joints_csv(out / f"{NAME}_joints.csv", names, q_start, q_middle, q_end),
        write_metrics_csv(out / f"{NAME}_metrics.csv", metrics),
        save_figure(figure, out / f"{NAME}.png", "continuous trajectory (Fig. 6)"),
        save_figure(snapshot_figure, out / f"{NAME}_snapshots.png", "snapshots (Fig. 5)"),
    ]
    notes = list(sim.messages) + ([snapshots.message] if snapshots.message else [])
    return Result(
        NAME, metrics, {NAME: figure, f"{NAME}_snapshots": snapshot_figure}, files, time.perf_counter() - wall, notes
    )
