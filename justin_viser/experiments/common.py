"""What the three experiments share: a progress bar, CSV logs, figures with named panels, metric print-outs."""

from __future__ import annotations

import csv
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence, TextIO

import numpy as np
from matplotlib.figure import Figure

from ..energy import ENERGY
from ..simulation import Simulation

PANELS_KEY = "Panels"  # PNG text chunk listing a figure's panel titles, "; "-separated
ENERGY_PANEL = "energy since the start (J): storage S and what each port put in (justin_viser.energy)"
ENERGY_CHANNELS = tuple(f"energy_{k}" for k in ENERGY)
LOG_CHANNELS = (  # what each experiment's CSV holds (the trajectory's adds the norms)
    "time",
    "tcp_position_right",
    "tcp_desired_right",
    "tcp_error_right",
    "base_velocity",
    "base_pose",
    *ENERGY_CHANNELS,
)
ENERGY_LINES = {  # the balance S - S_0 = external + targets + null space - dissipated + residual, line by line
    "storage": "storage S",
    "injected_external": "external (pushes)",
    "injected_targets": "targets",
    "null_space": "null-space exchange (eq. 24)",
    "dissipated": "dissipated (minus)",
    "residual": "residual",
}


@dataclass
class Result:
    """What an experiment hands back: its metrics, its figures (file stem -> figure) and the files it wrote."""

    name: str
    metrics: dict[str, float]
    figures: dict[str, Figure] = field(default_factory=dict)
    files: list[Path] = field(default_factory=list)
    wall_s: float = 0.0
    notes: list[str] = field(default_factory=list)


class Progress:
    """A one-line text progress bar over an experiment's simulated seconds, with the wall time spent."""

    def __init__(self, label: str, total_s: float, stream: TextIO | None = None, width: int = 30):
        self.label, self.total_s, self.width = label, total_s, width
        self.stream = stream if stream is not None else sys.stderr
        self.done_s = 0.0
        self.start = time.perf_counter()
        self._shown = -1
        self._tty = self.stream.isatty()

    def advance(self, sim: Simulation, seconds: float, chunk_s: float = 0.05) -> None:
        """Step ``sim`` by ``seconds`` in chunks, redrawing the bar as it goes."""
        remaining = seconds
        while remaining > 1e-9:
            dt = min(chunk_s, remaining)
            sim.step(dt)
            remaining -= dt
            self.done_s += dt
            self._draw()

    def _draw(self) -> None:
        fraction = min(round(self.done_s / self.total_s, 6), 1.0) if self.total_s > 0 else 1.0
        # A terminal gets every percent; a log file (CI) one line per 10 %.
        shown = int(fraction * 100) if self._tty else int(fraction * 10) * 10
        if shown == self._shown:
            return
        self._shown = shown
        filled = int(round(fraction * self.width))
        bar = "#" * filled + "-" * (self.width - filled)
        line = (
            f"{self.label:<10} [{bar}] {self.done_s:5.1f}/{self.total_s:.1f} s simulated, "
            f"{time.perf_counter() - self.start:5.1f} s wall"
        )
        self.stream.write(("\r" + line) if self._tty else (line + "\n"))
        if self._tty and fraction >= 1.0:
            self.stream.write("\n")
        self.stream.flush()


def write_log_csv(path: Path, sim: Simulation, channels: Sequence[str]) -> Path:
    """The named channels of ``sim.log``, every row (1 kHz), as one CSV headed by the channel table's columns."""
    table = {c.name: c for c in sim.channels}
    header = [name for channel in channels for name in table[channel].columns()]
    columns = [np.asarray(sim.log[c]).reshape(len(sim.log), -1) for c in channels]
    np.savetxt(path, np.hstack(columns), delimiter=",", header=",".join(header), comments="", fmt="%.7g")
    return path


def write_metrics_csv(path: Path, metrics: dict[str, float]) -> Path:
    """Metrics as a two-column CSV (name, value)."""
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["metric", "value"])
        writer.writerows((k, f"{v:.6g}") for k, v in metrics.items())
    return path


def panel_figure(
    panels: Sequence[str], width_in: float = 8.0, height_per_panel_in: float = 2.0, sharex: bool = True
) -> tuple[Figure, list]:
    """A figure of stacked panels titled ``panels`` (no pyplot: no global state, no GUI backend)."""
    fig = Figure(figsize=(width_in, height_per_panel_in * len(panels) + 0.6), layout="constrained")
    axes = fig.subplots(len(panels), 1, sharex=sharex, squeeze=False)[:, 0]
    for ax, title in zip(axes, panels):
        ax.set_title(title, fontsize=10, loc="left")
        ax.grid(True, alpha=0.3)
    return fig, list(axes)


def save_figure(fig: Figure, path: Path, title: str) -> Path:
    """Save a figure as PNG, its panel titles stored in the PNG's metadata under ``PANELS_KEY``."""
    panels = "; ".join(ax.get_title(loc="left") or ax.get_title() for ax in fig.axes)
    fig.savefig(path, dpi=110, metadata={"Title": title, PANELS_KEY: panels})
    return path


def plot_energy(ax, t: np.ndarray, log) -> None:
    """The energy panel: S and the cumulative energy of each port, dissipation drawn negative (what it took out)."""
    for key, label in ENERGY_LINES.items():
        sign = -1.0 if key == "dissipated" else 1.0
        style = "--" if key == "residual" else "-"
        ax.plot(t, sign * log[f"energy_{key}"], style, label=label, lw=1.8 if key == "storage" else 1.2)
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.legend(loc="upper left", fontsize=7, ncol=3)


def energy_metrics(log) -> dict[str, float]:
    """The balance at the end of the run (J), and the residual as a share of what was put in."""
    end = {key: float(log[f"energy_{key}"][-1]) for key in ENERGY}
    put_in = abs(end["injected_external"]) + abs(end["injected_targets"]) + abs(end["null_space"])
    return {
        **{f"energy_{key}_J": value for key, value in end.items()},
        "energy_residual_share": end["residual"] / put_in if put_in > 0 else 0.0,
    }


def print_metrics(result: Result, stream: TextIO | None = None) -> None:
    """The metrics of a result, one per line, then the files written."""
    stream = stream if stream is not None else sys.stdout
    stream.write(f"\n{result.name}: {result.wall_s:.1f} s wall\n")
    width = max(map(len, result.metrics), default=0)
    for key, value in result.metrics.items():
        stream.write(f"  {key:<{width}}  {value:10.4g}\n")
    for note in result.notes:
        stream.write(f"  note: {note}\n")
    for path in result.files:
        stream.write(f"  wrote {path}\n")
    stream.flush()
