"""The "Drive" tab: pause/resume, reset, speed and single steps, the paper's scenarios, impedance parameters."""

from __future__ import annotations

from typing import Any

import viser

from .gizmos import Send
from .pacer import SPEEDS

STEPS = {"Step 1 ms": 0.001, "Step 10 ms": 0.01}  # button label -> seconds (handlers.SINGLE_STEPS_S)
CARTESIAN_LABELS = {
    "translational_stiffness_n_per_m": ("Translational stiffness (N/m)", 10.0),
    "rotational_stiffness_nm_per_rad": ("Rotational stiffness (N m/rad)", 5.0),
    "damping_ratio": ("Damping ratio", 0.05),
}


class Controls:
    """The "Drive" tab's buttons and inputs: pause, reset, speed and single steps, scenarios, impedance."""

    def __init__(self, server: viser.ViserServer, send: Send, info: dict[str, Any]):
        self.send = send
        gui = server.gui
        self.pause = gui.add_button("Pause", hint="Pause or resume the simulation")
        reset = gui.add_button("Reset", hint="Back to home at rest; obstacles stay")
        self.paused = False
        self.speed = gui.add_dropdown("Speed", tuple(SPEEDS), initial_value="1", hint="Share of real time")
        for label, seconds in STEPS.items():
            step = gui.add_button(label, hint="While paused: advance by exactly this much")
            step.on_click(self._stepper(seconds))

        @self.speed.on_update
        async def _(event: viser.GuiEvent) -> None:
            send("speed", self.speed.value, client=event.client_id)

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

    def _stepper(self, seconds: float) -> Any:
        async def clicked(event: viser.GuiEvent) -> None:
            self.send("single_step", seconds, client=event.client_id)

        return clicked

    def _cartesian_changed(self, field: str, handle: viser.GuiNumberHandle) -> Any:
        async def changed(event: viser.GuiEvent) -> None:
            if handle.value != self.accepted[field]:
                self.send("cartesian", field, handle.value, client=event.client_id)

        return changed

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
