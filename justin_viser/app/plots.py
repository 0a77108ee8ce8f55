"""Live uPlot charts over a rolling 10 s window, one per chart of the channel table (justin_viser.channels)."""

from __future__ import annotations

import numpy as np
import viser
import viser.uplot

from ..channels import CHARTS

PALETTE = (
    "#1f77b4",
    "#ff7f0e",
    "#2ca02c",
    "#d62728",
    "#9467bd",
    "#8c564b",
    "#e377c2",
    "#7f7f7f",
    "#bcbd22",
    "#17becf",
    "#393b79",
    "#637939",
)
CHART_ASPECT = 2.4  # wide and low: the subtask and base charts fit one screen together
DECIMATE = 4  # plot rows are 10 ms apart: every fourth, 250 in the 10 s window, is about one per pixel of a chart


class Plots:
    """The charts, refreshed from the snapshot's plot ring (column 0: time; then one per plotted series)."""

    def __init__(self, server: viser.ViserServer, series: list[tuple[str, str]]):
        self.columns: dict[str, list[int]] = {}
        self.charts: dict[str, viser.GuiUplotHandle] = {}
        for key, chart in CHARTS.items():
            cols = [1 + k for k, (chart_key, _) in enumerate(series) if chart_key == key]
            self.columns[key] = cols
            lines = (viser.uplot.Series(label="t (s)"),) + tuple(
                viser.uplot.Series(label=series[k - 1][1], stroke=PALETTE[i % len(PALETTE)], width=1.5)
                for i, k in enumerate(cols)
            )
            empty = tuple(np.zeros(1) for _ in range(len(cols) + 1))
            self.charts[key] = server.gui.add_uplot(
                empty,
                lines,
                title=chart.title,
                aspect=CHART_ASPECT,
                scales={"x": viser.uplot.Scale(time=False, auto=True), "y": viser.uplot.Scale(auto=True)},
                axes=(viser.uplot.Axis(label="t (s)"), viser.uplot.Axis(label=chart.axis)),
                legend=viser.uplot.Legend(show=True),
            )

    def update(self, rows: np.ndarray) -> None:
        """Redraw every chart with the ring's rows (oldest first, time in column 0)."""
        if len(rows) < 2:
            return
        rows = rows[::-1][::DECIMATE][::-1]  # keep the newest row
        for key, chart in CHARTS.items():
            self.charts[key].data = (rows[:, 0],) + tuple(chart.scale * rows[:, k] for k in self.columns[key])
