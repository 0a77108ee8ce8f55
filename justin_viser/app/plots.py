"""Live uPlot charts over a rolling 10 s window: subtask norms, the addends of eq. (21), base velocities, TCP errors."""

from __future__ import annotations

import numpy as np
import viser
import viser.uplot

PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22",
           "#17becf", "#393b79", "#637939")
DECIMATE = 2  # plot rows are 10 ms apart: every second one is plenty for a 10 s window
GROUPS = {  # chart title -> (channel prefix, y-axis unit, scale of the stored value)
    "Null-space subtasks |tau|": ("subtask:", "N m", 1.0),
    "Addends of eq. (21) |tau|": ("addend:", "N m", 1.0),
    "Base velocity (commanded)": ("base:", "m/s, rad/s", 1.0),
    "TCP position error": ("error:", "mm", 1e3),
}


class Plots:
    """One chart per group of logged channels, refreshed from the snapshot's plot ring."""

    def __init__(self, server: viser.ViserServer, channels: list[str]):
        self.columns: dict[str, list[int]] = {}
        self.charts: dict[str, viser.GuiUplotHandle] = {}
        with server.gui.add_folder("Plots"):
            for title, (prefix, unit, _) in GROUPS.items():
                cols = [k for k, c in enumerate(channels) if c.startswith(prefix)]
                self.columns[title] = cols
                series = (viser.uplot.Series(label="t (s)"),) + tuple(
                    viser.uplot.Series(label=channels[k][len(prefix):], stroke=PALETTE[i % len(PALETTE)], width=1.5)
                    for i, k in enumerate(cols))
                empty = tuple(np.zeros(1) for _ in range(len(cols) + 1))
                self.charts[title] = server.gui.add_uplot(
                    empty, series, title=title, aspect=1.6,
                    scales={"x": viser.uplot.Scale(time=False, auto=True), "y": viser.uplot.Scale(auto=True)},
                    axes=(viser.uplot.Axis(label="t (s)"), viser.uplot.Axis(label=unit)),
                    legend=viser.uplot.Legend(show=True))

    def update(self, rows: np.ndarray) -> None:
        """Redraw every chart with the ring's rows (oldest first, time in column 0)."""
        if len(rows) < 2:
            return
        rows = rows[::-1][::DECIMATE][::-1]  # keep the newest row
        for title, (_, _, scale) in GROUPS.items():
            self.charts[title].data = (rows[:, 0],) + tuple(scale * rows[:, k] for k in self.columns[title])
