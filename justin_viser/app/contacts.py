"""Where the robot touches an obstacle: the contact points and the forces on the robot, as MuJoCo's viewer shows."""

from __future__ import annotations

import numpy as np
import viser

CONTACT_RGB = (250, 200, 20)


class Contacts:
    """A point and a force arrow per contact; nothing is drawn while there is none."""

    def __init__(self, server: viser.ViserServer):
        self.points = server.scene.add_point_cloud(
            "/contacts/points", np.zeros((1, 3)), CONTACT_RGB, point_size=0.025, point_shape="circle", visible=False
        )
        self.arrows = server.scene.add_arrows(
            "/contacts/forces",
            np.zeros((1, 2, 3)),
            CONTACT_RGB,
            shaft_radius=0.006,
            head_radius=0.015,
            head_length=0.03,
            visible=False,
        )
        self._shown = 0

    def update(self, contacts: np.ndarray) -> None:
        """Draw the contacts (point, arrow head pairs, world)."""
        if len(contacts):
            self.points.points = contacts[:, 0].astype(np.float32)
            self.arrows.points = contacts.astype(np.float32)
        if bool(len(contacts)) != bool(self._shown):
            self.points.visible = self.arrows.visible = bool(len(contacts))
        self._shown = len(contacts)
