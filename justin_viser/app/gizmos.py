"""Transform controls for the TCP targets, and optionally for the torso and base desired frames (eq. 18).

A gizmo sends its pose while it is dragged; while nobody drags it, it follows the simulation
(targets moved by "Reset targets", a scenario or a reset show where they are).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
import viser
import viser.transforms as tf

from ..robot import SIDES

FOLLOW_TOLERANCE = 1e-4  # m and quaternion units: closer than this, a gizmo is not moved
# After a drag the gizmo waits until the simulation's target has reached the dragged pose (on a busy machine
# the command and the next snapshot can take longer than a fixed pause: the gizmo then jumped back and forth),
# and at most this long: a refused target (a notice says so) sends the gizmo back to where the target is.
SETTLE_S = 3.0

Send = Callable[..., None]


def same_pose(p: np.ndarray, wxyz: np.ndarray, p_ref: np.ndarray, wxyz_ref: np.ndarray) -> bool:
    """Within FOLLOW_TOLERANCE of each other (q and -q are the same rotation)."""
    turn = min(np.abs(wxyz - wxyz_ref).max(), np.abs(wxyz + wxyz_ref).max())
    return bool(np.abs(p - p_ref).max() <= FOLLOW_TOLERANCE and turn <= FOLLOW_TOLERANCE)


def move_if_changed(handle: Any, position: np.ndarray, wxyz: np.ndarray) -> None:
    """Pose a scene node, sending nothing when it is already there."""
    if not same_pose(np.asarray(handle.position), np.asarray(handle.wxyz), position, wxyz):
        handle.position, handle.wxyz = position, wxyz


def planar_base(base_pose: np.ndarray) -> tf.SE3:
    """The base frame on the floor plane (x, y, yaw), as used by eq. (18)."""
    x, y, theta = base_pose
    return tf.SE3.from_rotation_and_translation(tf.SO3.from_z_radians(float(theta)), np.array([x, y, 0.0]))


class Gizmo:
    """One transform control that reports drags and otherwise follows a pose."""

    def __init__(
        self,
        server: viser.ViserServer,
        name: str,
        on_pose: Callable[[np.ndarray, np.ndarray, Any], None],
        scale: float,
        **kwargs: Any,
    ):
        self.handle = server.scene.add_transform_controls(name, scale=scale, depth_test=False, **kwargs)
        self.dragging = 0
        self._held: tuple[np.ndarray, np.ndarray] | None = None  # the pose a drag ended at, until the target is there
        self._hold_until = 0.0

        @self.handle.on_update
        async def _(event: viser.TransformControlsEvent) -> None:  # async: viser keeps the order
            position, wxyz = np.array(self.handle.position), np.array(self.handle.wxyz)
            if event.phase == "start":
                self.dragging += 1
            elif event.phase == "end":
                self.dragging = max(0, self.dragging - 1)
                self.hold(position, wxyz)
            on_pose(position, wxyz, event.client_id)

    def hold(self, position: np.ndarray, wxyz: np.ndarray, seconds: float = SETTLE_S) -> None:
        """Stay at the pose a drag ended at until the simulation's target arrives there, or ``seconds`` pass."""
        self._held, self._hold_until = (position, wxyz), time.monotonic() + seconds

    @property
    def holding(self) -> bool:
        """Whether the gizmo still waits for the target of a drag."""
        return self._held is not None

    def follow(self, position: np.ndarray, wxyz: np.ndarray) -> None:
        """Show ``position``/``wxyz`` unless someone is dragging the gizmo or the target has not yet caught up
        with a drag."""
        if self.dragging or not self.handle.visible:
            return
        if self._held is not None:
            if not same_pose(position, wxyz, *self._held) and time.monotonic() < self._hold_until:
                return
            self._held = None
        move_if_changed(self.handle, position, wxyz)


TCP_GIZMO_M = 0.15  # the TCPs are 0.44 m apart at home: the two gizmos do not overlap
SIDE_RGB = {"right": (210, 50, 50), "left": (40, 110, 220)}


class Gizmos:
    """TCP target gizmos (always) and torso and base gizmos (on request), with their panel."""

    def __init__(self, server: viser.ViserServer, send: Send):
        self.send = send
        self.tcp = {side: Gizmo(server, f"/targets/{side}", self._tcp_moved(side), TCP_GIZMO_M) for side in SIDES}
        for side in SIDES:  # told apart: a coloured ball and a label at each gizmo's centre
            server.scene.add_icosphere(f"/targets/{side}/marker", radius=0.02, color=SIDE_RGB[side])
            server.scene.add_label(f"/targets/{side}/label", f"{side} TCP target")
        self.desired = {  # thin and small: the desired frame of eq. (4), between the target and the TCP
            side: server.scene.add_frame(f"/desired/{side}", axes_length=0.06, axes_radius=0.002) for side in SIDES
        }
        self.torso = Gizmo(server, "/targets/torso", self._torso_moved, 0.35, visible=False)
        self.base = Gizmo(
            server, "/targets/base", self._base_moved, 0.6, active_axes=(True, True, False), visible=False
        )
        self.torso_in_base: tf.SE3 | None = None  # what the user set, relative to the base
        self.base_target: np.ndarray | None = None
        self._base_pose = np.zeros(3)
        with server.gui.add_folder("Targets"):
            reset = server.gui.add_button("Reset targets", hint="Put both TCP targets back on the hands")
            self.show_body = server.gui.add_checkbox(
                "Torso and base gizmos", False, hint="Desired chest and base frames of eq. (18)"
            )
            release = server.gui.add_button("Release base target", hint="The base follows the hands alone")

        @reset.on_click
        async def _(event: viser.GuiEvent) -> None:
            send("reset_targets", client=event.client_id)

        @self.show_body.on_update
        async def _(_: viser.GuiEvent) -> None:
            self.torso.handle.visible = self.base.handle.visible = self.show_body.value

        @release.on_click
        async def _(event: viser.GuiEvent) -> None:
            self.base_target = None
            send("clear_base_target", client=event.client_id)

    def _tcp_moved(self, side: str) -> Callable[[np.ndarray, np.ndarray, Any], None]:
        def moved(position: np.ndarray, wxyz: np.ndarray, client: Any) -> None:
            self.send("tcp_target", side, position, wxyz, client=client)

        return moved

    def _torso_moved(self, position: np.ndarray, wxyz: np.ndarray, client: Any) -> None:
        chest = tf.SE3.from_rotation_and_translation(tf.SO3(wxyz), position)
        self.torso_in_base = planar_base(self._base_pose).inverse() @ chest
        self.send("torso_target", self.torso_in_base.translation(), self.torso_in_base.rotation().wxyz, client=client)

    def _base_moved(self, position: np.ndarray, wxyz: np.ndarray, client: Any) -> None:
        rotation = tf.SO3(wxyz).as_matrix()
        self.base_target = np.array([position[0], position[1], np.arctan2(rotation[1, 0], rotation[0, 0])])
        self.send("base_target", *self.base_target, client=client)

    def reset(self) -> None:
        """The simulation went back home: its torso and base targets are the defaults again."""
        self.torso_in_base = None
        self.base_target = None

    def update(self, tcp: np.ndarray, base_pose: np.ndarray, chest: tuple[np.ndarray, np.ndarray]) -> None:
        """Follow the snapshot: TCP targets and desired frames, chest and base frames."""
        self._base_pose = base_pose
        for k, side in enumerate(SIDES):
            self.tcp[side].follow(tcp[k, 1, :3], tcp[k, 1, 3:])
            move_if_changed(self.desired[side], tcp[k, 2, :3], tcp[k, 2, 3:])
        if not self.show_body.value:
            return
        base = planar_base(base_pose)
        torso = (
            (base @ self.torso_in_base)
            if self.torso_in_base is not None
            else tf.SE3.from_rotation_and_translation(tf.SO3(chest[1]), chest[0])
        )
        self.torso.follow(torso.translation(), torso.rotation().wxyz)
        x, y, theta = base_pose if self.base_target is None else self.base_target
        self.base.follow(np.array([x, y, 0.0]), tf.SO3.from_z_radians(float(theta)).wxyz)
