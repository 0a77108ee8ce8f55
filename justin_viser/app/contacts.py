"""Where the robot touches an obstacle: the contact points and the forces on the robot, as MuJoCo's viewer shows."""

from __future__ import annotations

import numpy as np
import viser

from .scene import force_arrows

CONTACT_RGB = (250, 200, 20)


class Contacts:
    """A point and a force arrow per contact; nothing is drawn while there is none."""

    def __init__(self, server: viser.ViserServer):
        self.points = server.scene.add_point_cloud(
            "/contacts/points", np.zeros((1, 3)), CONTACT_RGB, point_size=0.025, point_shape="circle", visible=False
        )
        self.arrows = force_arrows(server, "/contacts/forces", CONTACT_RGB, 0.006)
        self._shown = 0

    def update(self, contacts: np.ndarray) -> None:
        """Draw the contacts (point, arrow head pairs, world)."""
        if len(contacts):
            self.points.points = contacts[:, 0].astype(np.float32)
            self.arrows.points = contacts.astype(np.float32)
        if bool(len(contacts)) != bool(self._shown):
            self.points.visible = self.arrows.visible = bool(len(contacts))
        self._shown = len(contacts)
