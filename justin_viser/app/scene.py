"""The 3-D scene: Justin's meshes on one frame per MuJoCo body, a floor grid and lights.

Every visual STL ``meshes/visual/<link>__<material>.stl`` is drawn in the frame of the MuJoCo
body ``<link>``.  The frames nest like the kinematic tree and carry poses relative to their
parent, and a frame is sent only when that pose changed: the fingers and legs cost nothing while
the base drives, and a frame stays within one websocket window, which viser applies at once.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh
import viser

from ..robot import Robot
from ..robot.meshes import MATERIALS

POSITION_TOLERANCE_M = 5e-5
QUATERNION_TOLERANCE = 5e-5


def force_arrows(
    server: viser.ViserServer, name: str, color: tuple[int, int, int], radius_m: float
) -> viser.ArrowsHandle:
    """A hidden set of force arrows (tail, head pairs), heads in proportion to the shaft's radius."""
    return server.scene.add_arrows(
        name,
        np.zeros((1, 2, 3)),
        color,
        shaft_radius=radius_m,
        head_radius=2.5 * radius_m,
        head_length=5.0 * radius_m,
        visible=False,
    )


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


def relative_poses(xpos: np.ndarray, xquat: np.ndarray, parent: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each body's pose in its parent's frame, from world poses (positions n x 3, quaternions wxyz n x 4)."""
    qp, qb = xquat[parent], xquat
    w1, v1 = qp[:, :1], -qp[:, 1:]  # conjugate of the parent's rotation
    w2, v2 = qb[:, :1], qb[:, 1:]
    quat = np.hstack([w1 * w2 - np.sum(v1 * v2, axis=1, keepdims=True), w1 * v2 + w2 * v1 + np.cross(v1, v2)])
    d = xpos - xpos[parent]
    t = 2.0 * np.cross(v1, d)  # rotate d by the conjugate: d + w t + v x t
    return d + w1 * t + np.cross(v1, t), quat


class RobotScene:
    """Justin's links, the floor and the lights in a viser scene, posed from snapshots."""

    def __init__(self, server: viser.ViserServer, robot: Robot, bodies: list[str]):
        m = robot.mj_model
        scene = server.scene
        scene.set_up_direction("+z")
        scene.configure_default_lights(enabled=True, cast_shadow=False)  # shadows cost software WebGL too much
        scene.add_light_hemisphere("/lights/sky", sky_color=(235, 240, 255), ground_color=(90, 90, 90), intensity=0.8)
        scene.add_grid(
            "/floor",
            width=20.0,
            height=20.0,
            cell_size=0.5,
            section_size=1.0,
            plane="xy",
            plane_color=(236, 236, 236),
            plane_opacity=1.0,
            position=(0.0, 0.0, -0.001),
        )
        parts = visual_parts(robot.mesh_dir)
        chains: dict[int, str] = {}  # body -> scene path through its ancestors

        def path(b: int) -> str:
            if b not in chains:
                up = int(m.body_parentid[b])
                chains[b] = (path(up) if up > 0 else "/robot") + "/" + bodies[b]
            return chains[b]

        for link in parts:
            path(bodies.index(link))
        self._ids = np.array(sorted(chains, key=lambda b: chains[b].count("/")))  # parents before children
        self._parents = m.body_parentid.copy()
        self.frames = {int(b): scene.add_frame(chains[int(b)], show_axes=False) for b in self._ids}
        self.meshes: dict[str, list[viser.MeshHandle]] = {
            link: [
                scene.add_mesh_simple(
                    f"{chains[bodies.index(link)]}/{material}",
                    np.asarray(mesh.vertices),
                    np.asarray(mesh.faces),
                    color=rgb(material),
                )
                for material, mesh in meshes
            ]
            for link, meshes in parts.items()
        }
        self._sent_pos = np.full((len(self._ids), 3), np.inf)
        self._sent_quat = np.full((len(self._ids), 4), np.inf)

    def update(self, xpos: np.ndarray, xquat: np.ndarray) -> int:
        """Move every frame whose pose in its parent changed since it was last sent; returns how many moved."""
        pos, quat = relative_poses(xpos, xquat, self._parents)
        pos, quat = pos[self._ids], quat[self._ids]
        # Each component on its own: a hinge turns its link without moving it, a slide moves it without turning it,
        # and every message costs the viewer's CPU.
        shifted = np.abs(pos - self._sent_pos).max(axis=1) > POSITION_TOLERANCE_M
        turned = np.abs(quat - self._sent_quat).max(axis=1) > QUATERNION_TOLERANCE
        for k in np.flatnonzero(shifted):
            self.frames[int(self._ids[k])].position = pos[k]
        for k in np.flatnonzero(turned):
            self.frames[int(self._ids[k])].wxyz = quat[k]
        self._sent_pos[shifted], self._sent_quat[turned] = pos[shifted], quat[turned]
        return int((shifted | turned).sum())
