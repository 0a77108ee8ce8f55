"""The 3-D scene: Justin's meshes on one frame per MuJoCo body, a floor grid and lights.

Every visual STL ``meshes/visual/<link>__<material>.stl`` is drawn in the frame of the MuJoCo
body ``<link>``; a frame moves only when its body did, so a robot at rest costs no traffic.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh
import viser

from ..robot import Robot
from ..robot.meshes import MATERIALS

POSITION_TOLERANCE_M = 1e-5
QUATERNION_TOLERANCE = 1e-5


def rgb(material: str) -> tuple[int, int, int]:
    """A material's colour as 8-bit RGB."""
    r, g, b, _ = MATERIALS[material]
    return int(round(255 * r)), int(round(255 * g)), int(round(255 * b))


def visual_parts(mesh_dir: Path) -> dict[str, list[tuple[str, trimesh.Trimesh]]]:
    """Link name -> its (material, mesh) parts from the visual STL files."""
    parts: dict[str, list[tuple[str, trimesh.Trimesh]]] = {}
    for path in sorted((mesh_dir / "visual").glob("*__*.stl")):
        link, material = path.stem.split("__")
        parts.setdefault(link, []).append((material, trimesh.load_mesh(path, process=False)))
    return parts


class RobotScene:
    """Justin's links, the floor and the lights in a viser scene, posed from snapshots."""

    def __init__(self, server: viser.ViserServer, robot: Robot, bodies: list[str]):
        scene = server.scene
        scene.set_up_direction("+z")
        scene.configure_default_lights(enabled=True, cast_shadow=False)  # shadows cost software WebGL too much
        scene.add_light_hemisphere("/lights/sky", sky_color=(235, 240, 255), ground_color=(90, 90, 90), intensity=0.8)
        scene.add_grid("/floor", width=20.0, height=20.0, cell_size=0.5, section_size=1.0, plane="xy",
                       plane_color=(236, 236, 236), plane_opacity=1.0, position=(0.0, 0.0, -0.001))
        self.bodies = bodies
        self.frames: dict[int, viser.FrameHandle] = {}
        self.meshes: dict[str, list[viser.MeshHandle]] = {}
        for link, parts in visual_parts(robot.mesh_dir).items():
            body = bodies.index(link)
            frame = scene.add_frame(f"/robot/{link}", show_axes=False)
            self.frames[body] = frame
            self.meshes[link] = [scene.add_mesh_simple(f"/robot/{link}/{material}", np.asarray(mesh.vertices),
                                                       np.asarray(mesh.faces), color=rgb(material), flat_shading=False)
                                 for material, mesh in parts]
        self._ids = np.array(sorted(self.frames))
        self._sent_pos = np.full((len(self._ids), 3), np.inf)
        self._sent_quat = np.full((len(self._ids), 4), np.inf)

    def update(self, xpos: np.ndarray, xquat: np.ndarray) -> int:
        """Move every frame whose body moved since it was last sent; returns how many moved."""
        pos, quat = xpos[self._ids], xquat[self._ids]
        moved = (np.abs(pos - self._sent_pos).max(axis=1) > POSITION_TOLERANCE_M) | (
            np.abs(quat - self._sent_quat).max(axis=1) > QUATERNION_TOLERANCE)
        for k in np.flatnonzero(moved):
            frame = self.frames[int(self._ids[k])]
            frame.position, frame.wxyz = pos[k], quat[k]
        self._sent_pos[moved], self._sent_quat[moved] = pos[moved], quat[moved]
        return int(moved.sum())
