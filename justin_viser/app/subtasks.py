"""The "Subtasks" tab: a switch per subtask of Sec. III-B (and any added), in the order eq. (21) sums them."""

from __future__ import annotations

from typing import Any

import viser

from .gizmos import Send


class SubtaskSwitches:
    """One checkbox per subtask; a change goes to the simulation."""

    def __init__(self, server: viser.ViserServer, send: Send, enabled: dict[str, bool]):
        self.boxes: dict[str, viser.GuiCheckboxHandle] = {}
        for name, on in enabled.items():
            box = server.gui.add_checkbox(name, on)
            box.on_update(self._changed(send, name, box))
            self.boxes[name] = box

    @staticmethod
    def _changed(send: Send, name: str, box: viser.GuiCheckboxHandle) -> Any:
        async def changed(event: viser.GuiEvent) -> None:
            send("subtask", name, bool(box.value), client=event.client_id)

        return changed
