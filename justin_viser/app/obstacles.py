"""Obstacles: add a box or a cylinder, move it with a gizmo, remove it; the time-of-flight rays and hits.

The simulation owns the obstacles: the scene is rebuilt from the set it reports after each change.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import trimesh
import viser

from .gizmos import Send

OBSTACLE_RGB = (217, 115, 38)
RAY_RGB = (60, 160, 60)
HIT_RGB = (230, 30, 30)


class Obstacles:
    """The "Obstacles" panel and the obstacles' meshes and gizmos."""

    def __init__(self, server: viser.ViserServer, send: Send):
        self.server, self.send = server, send
        self.nodes: dict[str, tuple[Any, viser.TransformControlsHandle]] = {}
        self._count = 0
        gui = server.gui
        with gui.add_folder("Obstacles"):
            self.shape = gui.add_dropdown("Shape", ("box", "cylinder"), initial_value="box")
            self.box_size = gui.add_vector3("Box size (m)", (0.4, 0.4, 0.8), step=0.05)
            self.cylinder_size = gui.add_vector2("Radius, height (m)", (0.2, 0.8), step=0.05, visible=False)
            self.position = gui.add_vector2("Floor position (m)", (1.5, 0.0), step=0.1)
            add = gui.add_button("Add obstacle")
            self.placed = gui.add_dropdown("Placed", ("-",), initial_value="-")
            remove = gui.add_button("Remove obstacle")
            self.show_rays = gui.add_checkbox("Time-of-flight rays", False)

        @self.shape.on_update
        async def _(_: viser.GuiEvent) -> None:
            self.box_size.visible = self.shape.value == "box"
            self.cylinder_size.visible = self.shape.value == "cylinder"

        @add.on_click
        async def _(event: viser.GuiEvent) -> None:
            self._count += 1
            shape = self.shape.value
            size = self.box_size.value if shape == "box" else self.cylinder_size.value
            send("add_obstacle", f"{shape}{self._count}", shape, size, self.position.value, client=event.client_id)

        @remove.on_click
        async def _(event: viser.GuiEvent) -> None:
            if self.placed.value in self.nodes:
                send("remove_obstacle", self.placed.value, client=event.client_id)

        @self.show_rays.on_update
        async def _(_: viser.GuiEvent) -> None:
            self.rays.visible = self.hits.visible = self.show_rays.value

        self.rays = server.scene.add_line_segments(
            "/tof/rays", np.zeros((1, 2, 3)), RAY_RGB, thickness=0.004, visible=False
        )
        self.hits = server.scene.add_point_cloud(
            "/tof/hits", np.zeros((1, 3)), HIT_RGB, point_size=0.03, point_shape="circle", visible=False
        )

    def placed_changed(self, placed: dict[str, tuple[str, list[float], list[float]]]) -> None:
        """Rebuild the scene's obstacles from the simulation's set: name -> (shape, size, centre)."""
        for name in [n for n in self.nodes if n not in placed]:
            for handle in self.nodes.pop(name):
                handle.remove()
        for name, (shape, size, centre) in placed.items():
            if name in self.nodes:  # moved by its gizmo, which viser keeps in sync between browsers
                continue
            gizmo = self.server.scene.add_transform_controls(
                f"/obstacles/{name}", scale=0.5, position=centre, disable_rotations=True, depth_test=False
            )
            solid = (
                trimesh.creation.box(extents=size)
                if shape == "box"
                else trimesh.creation.cylinder(radius=size[0], height=size[1], sections=48)
            )  # z up, centred
            mesh = self.server.scene.add_mesh_simple(
                f"/obstacles/{name}/mesh", np.asarray(solid.vertices), np.asarray(solid.faces), color=OBSTACLE_RGB
            )
            gizmo.on_update(self._mover(name, gizmo))
            self.nodes[name] = (mesh, gizmo)
        self.placed.options = tuple(self.nodes) or ("-",)

    def _mover(self, name: str, gizmo: viser.TransformControlsHandle) -> Any:
        async def moved(event: viser.TransformControlsEvent) -> None:
            self.send("move_obstacle", name, np.array(gizmo.position), client=event.client_id)

        return moved

    def update(self, rays: np.ndarray, points: np.ndarray) -> None:
        """Draw the latest scan when the rays are shown."""
        if not self.show_rays.value or not len(rays):
            return
        self.rays.points = rays.astype(np.float32)
        if len(points):
            self.hits.points = points.astype(np.float32)
        self.hits.visible = bool(len(points))
