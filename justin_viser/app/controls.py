"""The control panel: status line, pause/resume, reset, the paper's scenarios, impedance parameters, subtasks."""

from __future__ import annotations

from typing import Any

import numpy as np
import viser

from .gizmos import Send
from .network import loopback

CARTESIAN_LABELS = {
    "translational_stiffness_n_per_m": ("Translational stiffness (N/m)", 10.0),
    "rotational_stiffness_nm_per_rad": ("Rotational stiffness (N m/rad)", 5.0),
    "damping_ratio": ("Damping ratio", 0.05),
}


def status_text(status: dict[str, float], right_error_mm: float, left_error_mm: float, view_hz: float) -> str:
    """The status line: simulated time, real-time factor, cycle time, late cycles, TCP errors, view rate."""
    state = "paused" if status["paused"] else "running"
    return (
        f"**{state}** · t = {status['time']:.2f} s · real-time factor {status['real_time_factor']:.3f} · "
        f"cycle {status['cycle_us']:.0f} µs · late {100 * status['late_share']:.1f} %  \n"
        f"right TCP error: {right_error_mm:.1f} mm · left TCP error: {left_error_mm:.1f} mm · "
        f"view {view_hz:.0f} Hz"
    )


def served_text(address: str) -> str:
    """Where the page is served, and who can reach it."""
    host = address.split("//", 1)[-1].rsplit(":", 1)[0]
    if loopback(host):
        return f"Served at {address}: this machine only."
    return f"Served at {address}: **anyone who can reach this address can drive the robot.**"


class Controls:
    """Buttons and inputs that steer the simulation, and the status line."""

    def __init__(self, server: viser.ViserServer, send: Send, info: dict[str, Any], address: str):
        self.send = send
        gui = server.gui
        self.status = gui.add_markdown("starting")
        gui.add_markdown(served_text(address))
        self.pause = gui.add_button("Pause", hint="Pause or resume the simulation")
        reset = gui.add_button("Reset", hint="Back to home at rest; obstacles stay")
        self.paused = False
        with gui.add_folder("Scenarios (Sec. IV)"):
            self.scenario = gui.add_dropdown("Experiment", tuple(info["scenarios"]), initial_value="step")
            play = gui.add_button("Play from home")
        self.accepted: dict[str, float] = dict(info["cartesian"])
        self.cartesian: dict[str, viser.GuiNumberHandle] = {}
        with gui.add_folder("Impedance"):
            for field, (label, step) in CARTESIAN_LABELS.items():
                handle = gui.add_number(label, self.accepted[field], step=step)
                handle.on_update(self._cartesian_changed(field, handle))
                self.cartesian[field] = handle
        self.subtasks: dict[str, viser.GuiCheckboxHandle] = {}
        with gui.add_folder("Subtasks", expand_by_default=False):
            for name, enabled in info["subtasks"].items():
                box = gui.add_checkbox(name, enabled)
                box.on_update(self._subtask_changed(name, box))
                self.subtasks[name] = box

        # Callbacks are async: viser awaits them in order on its event loop (plain ones race in a pool).
        @self.pause.on_click
        async def _(event: viser.GuiEvent) -> None:
            send("pause", not self.paused, client=event.client_id)

        @reset.on_click
        async def _(event: viser.GuiEvent) -> None:
            send("reset", client=event.client_id)

        @play.on_click
        async def _(event: viser.GuiEvent) -> None:
            send("scenario", self.scenario.value, client=event.client_id)

    def _cartesian_changed(self, field: str, handle: viser.GuiNumberHandle) -> Any:
        async def changed(event: viser.GuiEvent) -> None:
            if handle.value != self.accepted[field]:
                self.send("cartesian", field, handle.value, client=event.client_id)

        return changed

    def _subtask_changed(self, name: str, box: viser.GuiCheckboxHandle) -> Any:
        async def changed(event: viser.GuiEvent) -> None:
            self.send("subtask", name, bool(box.value), client=event.client_id)

        return changed

    def show_status(self, status: dict[str, float], tcp_error: np.ndarray, view_hz: float) -> None:
        """Refresh the status line from a snapshot's status block and TCP errors (12)."""
        right, left = (1e3 * float(np.linalg.norm(tcp_error[k, :3])) for k in (0, 1))
        self.status.content = status_text(status, right, left, view_hz)

    def set_paused(self, paused: bool) -> None:
        """Show the loop's state on the pause button."""
        self.paused = paused
        self.pause.label = "Resume" if paused else "Pause"

    def set_cartesian(self, values: dict[str, float]) -> None:
        """Show the parameters the controller runs with (a refused value springs back)."""
        self.accepted = dict(values)
        for field, value in values.items():
            if self.cartesian[field].value != value:
                self.cartesian[field].value = value
