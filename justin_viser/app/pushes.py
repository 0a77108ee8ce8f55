"""Virtual pushes: a panel for timed pushes, mouse springs on the links, and an arrow per active force."""

from __future__ import annotations

from typing import Any

import numpy as np
import viser

from .gizmos import Send
from .scene import force_arrows

ARROW_RGB = (220, 40, 40)
PUSH_LINKS = {
    "right TCP": "right_tcp",
    "left TCP": "left_tcp",
    "torso": "torso4",
    "head": "head2",
    "base": "base_link",
}  # label -> link of the model


class Pushes:
    """The "Push" panel, link dragging (a spring from the grabbed point to the pointer) and force arrows."""

    def __init__(self, server: viser.ViserServer, send: Send, meshes: dict[str, list[viser.MeshHandle]]):
        self.send = send
        with server.gui.add_folder("Push"):
            self.link = server.gui.add_dropdown("Link", tuple(PUSH_LINKS), initial_value="right TCP")
            self.direction = server.gui.add_vector3(
                "Direction", (-1.0, 0.0, 0.0), step=0.1, hint="World frame; any length but zero"
            )
            self.magnitude = server.gui.add_number("Force (N)", 40.0, step=1.0, hint="At most 1000 N")
            self.duration = server.gui.add_number("Duration (s)", 0.5, step=0.1, hint="0 to 60 s")
            self.button = server.gui.add_button("Push")
            server.gui.add_markdown("Or drag any link with the mouse: a spring pulls it towards the pointer.")

        @self.button.on_click
        async def _(event: viser.GuiEvent) -> None:
            send(
                "push",
                PUSH_LINKS[self.link.value],
                self.direction.value,
                self.magnitude.value,
                self.duration.value,
                client=event.client_id,
            )

        for link, handles in meshes.items():
            for handle in handles:
                handle.on_drag(self._dragger(link))
        self.arrows = force_arrows(server, "/forces", ARROW_RGB, 0.008)
        self._shown = np.zeros((0, 2, 3))

    def _dragger(self, link: str) -> Any:
        async def dragged(event: viser.SceneNodeDragEvent) -> None:  # async: viser keeps the order
            self.send(
                "drag",
                (event.client_id, link),
                event.phase,
                link,
                event.start_position,
                event.end_position,
                client=event.client_id,
            )

        return dragged

    def update(self, arrows: np.ndarray) -> None:
        """Draw the active forces (tail, head pairs); nothing is sent while they stay the same."""
        if arrows.shape == self._shown.shape and np.allclose(arrows, self._shown, atol=1e-4):
            return
        self._shown = arrows.copy()
        if len(arrows):
            self.arrows.points = arrows.astype(np.float32)
        self.arrows.visible = bool(len(arrows))
