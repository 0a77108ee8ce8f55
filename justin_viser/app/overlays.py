"""The subtasks at work in the 3-D view, each switchable in the Subtasks tab: the pairs self-collision avoidance pushes
apart (eq. 9), the ICR of the commanded base twist and the keep-out circles around the steering axes (eqs. 14-16),
each arm's manipulability at its wrist (eq. 11); and, beside the plots, every joint within its end-stop zones
(eq. 17) as a bar chart.

Everything is drawn from the snapshot the robot's bodies come from, so no overlay lags behind them.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import viser

LEVEL_RGB = {1.0: (220, 40, 40), 0.0: (240, 170, 30)}  # level I (strong), level II (weak)
PAIR_M_PER_N = 2e-5  # a segment's thickness: 5 mm + 0.02 mm per newton of repulsion (240 N at level I's contact)
PAIR_MIN_M = 0.005
ICR_RGB = (150, 60, 200)
CIRCLE_SEGMENTS = 48
BAR_CELLS = 24  # characters per joint bar
FLOOR_Z = 0.004  # just above the grid
LABEL_OFFSET_M = (0.0, 0.0, 0.18)  # above the wrist, clear of the gizmo's label
LABEL_TOLERANCE_M = 1e-3


def circles(centres: np.ndarray, radius_m: float, segments: int = CIRCLE_SEGMENTS) -> np.ndarray:
    """Line segments (n * segments x 2 x 3) of a circle on the floor around each centre (n x 2)."""
    angles = np.linspace(0.0, 2.0 * np.pi, segments + 1)
    ring = radius_m * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    points = centres[:, None, :] + ring[None]  # n x (segments + 1) x 2
    starts, ends = points[:, :-1].reshape(-1, 2), points[:, 1:].reshape(-1, 2)
    out = np.zeros((len(starts), 2, 3))
    out[:, 0, :2], out[:, 1, :2], out[:, :, 2] = starts, ends, FLOOR_Z
    return out


def joint_bar(position: float, lower: float, upper: float, zones: dict[str, float], cells: int = BAR_CELLS) -> str:
    """One joint as text: its range in ``cells`` characters, the zones of eq. (17) shaded (level II ░, level I ▓),
    the joint ● where it is."""
    span = upper - lower
    bar = []
    for c in range(cells):
        at = lower + (c + 0.5) * span / cells
        edge = min(at - lower, upper - at)
        bar.append("▓" if edge < zones.get("I", 0.0) else "░" if edge < zones.get("II", 0.0) else "─")
    k = int(np.clip((position - lower) / span * cells, 0, cells - 1))
    bar[k] = "●"
    return "".join(bar)


def in_zone(position: float, lower: float, upper: float, zones: dict[str, float]) -> str:
    """The deepest end-stop level whose zone the joint is in ("I", "II"), or ""."""
    edge = min(position - lower, upper - position)
    return "I" if edge < zones.get("I", 0.0) else "II" if edge < zones.get("II", 0.0) else ""


def joint_table(joints: np.ndarray, names: list[str], zones: dict[str, float]) -> str:
    """The joints (n x 3: position, lower, upper) as a fixed-width bar chart, one per line."""
    width = max(len(n) for n in names)
    lines = []
    for name, (q, lo, hi) in zip(names, joints):
        level = in_zone(q, lo, hi, zones)
        lines.append(f"{name:<{width}} {joint_bar(q, lo, hi, zones)} {q:+.2f}" + (f"  ← {level}" if level else ""))
    return "```\n" + "\n".join(lines) + "\n```"


class Overlays:
    """The overlays and their switches (built inside the Subtasks tab)."""

    def __init__(self, server: viser.ViserServer, info: dict[str, Any], max_pairs: int):
        scene, gui = server.scene, server.gui
        self.info = info
        with gui.add_folder("Show in 3-D"):
            self.show_pairs = gui.add_checkbox("Collision pairs (eq. 9)", True)
            self.show_icr = gui.add_checkbox("ICR, keep-out circles (eq. 15)", True)
            self.show_manipulability = gui.add_checkbox("Manipulability (eq. 11)", False)  # text: costly to draw
        self.pairs = [
            scene.add_line_segments(f"/overlays/pairs/{k}", np.zeros((1, 2, 3)), (0, 0, 0), visible=False)
            for k in range(max_pairs)
        ]
        self.icr = scene.add_icosphere("/overlays/icr", radius=0.04, color=ICR_RGB, visible=False)
        n_axes = 4
        self.circles = scene.add_line_segments(
            "/overlays/keep_out", np.zeros((n_axes * CIRCLE_SEGMENTS, 2, 3)), ICR_RGB, thickness=0.006, visible=False
        )
        self.labels = [
            scene.add_label(f"/overlays/manipulability/{side}", "", visible=False, anchor="bottom-center")
            for side in ("right", "left")
        ]
        self._shown_pairs = 0
        self._steering = np.zeros((0, 2))

    def update(self, snap: dict[str, np.ndarray], status: dict[str, float], avoiding_singularity: bool) -> None:
        """Draw this instant's overlays (inside the frame's ``atomic``)."""
        self._pairs(snap["pairs"][: int(status["pairs"])], snap["pair_force"] if self.show_pairs.value else None)
        icr, on = snap["icr"], self.show_icr.value
        if on and icr[2] > 0.0:
            self.icr.position = (float(icr[0]), float(icr[1]), FLOOR_Z)
        self.icr.visible = bool(on and icr[2] > 0.0)
        on = on and icr[2] > 0.0  # the circles matter while there is a centre of rotation to keep out of them
        if on and not np.array_equal(snap["steering"], self._steering):  # sent only when the base moved
            self._steering = snap["steering"].copy()
            self.circles.points = circles(self._steering, self.info["keep_out_m"]).astype(np.float32)
        self.circles.visible = on
        m, on = snap["manipulability"], self.show_manipulability.value
        for k, label in enumerate(self.labels):
            text = f"m = {m[k]:.3f}" + (" · avoiding" if avoiding_singularity else "")
            if on and text != label.text:
                label.text = text
            at = snap["tcp"][k, 0, :3] + LABEL_OFFSET_M
            if on and np.abs(at - label.position).max() > LABEL_TOLERANCE_M:  # a still arm sends nothing
                label.position = tuple(at)
            label.visible = on

    def _pairs(self, pairs: np.ndarray, forces: np.ndarray | None) -> None:
        shown = 0 if forces is None else len(pairs)
        for k in range(shown):
            force, top = forces[k]
            handle = self.pairs[k]
            handle.points = pairs[k : k + 1].astype(np.float32)
            handle.colors = np.tile(np.array(LEVEL_RGB[float(top)], dtype=np.uint8), (1, 2, 1))
            handle.thickness = PAIR_MIN_M + PAIR_M_PER_N * float(force)
            if k >= self._shown_pairs:
                handle.visible = True
        for k in range(shown, self._shown_pairs):
            self.pairs[k].visible = False
        self._shown_pairs = shown


class EndStopChart:
    """Every limited joint of the torso and arms within its range and the zones of eq. (17), as text bars."""

    def __init__(self, server: viser.ViserServer, info: dict[str, Any]):
        gui = server.gui
        self.names = [n.removesuffix("_joint") for n in info["end_stop_joints"]]
        self.zones = info["end_stop_zones"]
        with gui.add_folder("End stops (eq. 17): zones ░ II, ▓ I"):
            self.show = gui.add_checkbox("Joint ranges", True)
            self.chart = gui.add_markdown("")
        self._table = ""

        @self.show.on_update
        async def _(_: viser.GuiEvent) -> None:
            self.chart.visible = self.show.value

    def update(self, joints: np.ndarray) -> None:
        """Redraw from the snapshot's joints (at the status line's rate: it is text), if they changed."""
        if not self.show.value:
            return
        table = joint_table(joints, self.names, self.zones)
        if table != self._table:
            self.chart.content = self._table = table
