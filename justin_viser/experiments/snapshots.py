"""Snapshots of robot configurations, rendered from the model's own meshes by MuJoCo's offscreen renderer.

MuJoCo picks its OpenGL backend when it is first imported, which ``justin_viser`` has done before
any experiment runs; so the rendering happens in a child process started with ``MUJOCO_GL=egl``
(unless the caller set another backend).  That also keeps a broken GL driver from taking the
experiment down with it: without OpenGL the experiment goes on and says why it has no snapshots.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

_PACKAGE_ROOT = Path(__file__).resolve().parents[2]
_SHAPES = ("sphere", "box")


@dataclass
class View:
    """One free camera shared by every snapshot, so the robot's motion between them shows."""

    width: int = 480
    height: int = 480
    lookat: tuple[float, float, float] = (1.0, -0.2, 0.75)
    distance_m: float = 3.6
    azimuth_deg: float = 100.0  # from the robot's right side, a little ahead: forward is to the right
    elevation_deg: float = -25.0  # steep enough to keep the horizon out of the frame


@dataclass
class Marker:
    """A coloured point drawn into every snapshot (e.g. where the TCP started)."""

    position: tuple[float, float, float]
    rgba: tuple[float, float, float, float]
    shape: str = "sphere"
    size_m: float = 0.035

    def __post_init__(self) -> None:
        if self.shape not in _SHAPES:
            raise ValueError(f"marker shape must be one of {_SHAPES}, got {self.shape!r}")


@dataclass
class Snapshots:
    """Rendered images (height x width x 3, uint8), or none and the reason why."""

    images: list[np.ndarray] = field(default_factory=list)
    message: str = ""


def render(
    configurations: Sequence[np.ndarray],
    markers: Sequence[Marker] = (),
    view: View | None = None,
    timeout_s: float = 120.0,
) -> Snapshots:
    """Images of the robot at each configuration (MuJoCo qpos), in a child process with an offscreen GL context."""
    view = view or View()
    env = dict(os.environ)
    env.setdefault("MUJOCO_GL", "egl")
    # The child must import this very package, wherever it lives (a checkout need not be installed).
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(_PACKAGE_ROOT), env.get("PYTHONPATH")]))
    with tempfile.TemporaryDirectory() as tmp:
        request, reply = Path(tmp) / "request.npz", Path(tmp) / "reply.npz"
        np.savez(request, qpos=np.array(configurations, dtype=float))
        spec = json.dumps({"view": asdict(view), "markers": [asdict(m) for m in markers]})
        try:
            done = subprocess.run(
                [sys.executable, "-m", __name__, str(request), str(reply), spec],
                env=env,
                capture_output=True,
                text=True,
                timeout=timeout_s,
            )
        except subprocess.TimeoutExpired:
            return Snapshots(message=f"no snapshots: offscreen rendering took over {timeout_s:.0f} s")
        if done.returncode != 0 or not reply.exists():
            reason = (done.stderr.strip().splitlines() or [f"exit code {done.returncode}"])[-1]
            return Snapshots(message=f"no snapshots: no offscreen OpenGL (MUJOCO_GL={env['MUJOCO_GL']}): {reason}")
        with np.load(reply) as data:
            return Snapshots(images=list(data["images"]))


def _add_marker(scene, marker: dict) -> None:
    import mujoco

    if scene.ngeom >= scene.maxgeom:
        return
    kind = mujoco.mjtGeom.mjGEOM_SPHERE if marker["shape"] == "sphere" else mujoco.mjtGeom.mjGEOM_BOX
    mujoco.mjv_initGeom(
        scene.geoms[scene.ngeom],
        kind,
        np.full(3, marker["size_m"]),
        np.array(marker["position"], dtype=float),
        np.eye(3).ravel(),
        np.array(marker["rgba"], dtype=np.float32),
    )
    scene.ngeom += 1


def _render_here(qpos: np.ndarray, spec: dict) -> np.ndarray:
    """The child's side: load the robot, pose it at each qpos, render."""
    import mujoco

    from ..robot import load

    model = mujoco.MjModel.from_xml_string(load().mjcf)  # with its visual geoms, which the plant leaves out
    data = mujoco.MjData(model)
    v = spec["view"]
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = v["lookat"]
    camera.distance, camera.azimuth, camera.elevation = v["distance_m"], v["azimuth_deg"], v["elevation_deg"]
    images = []
    with mujoco.Renderer(model, v["height"], v["width"]) as renderer:
        for q in qpos:
            data.qpos[:] = q
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera)
            # The shadow map streaks the far floor; the snapshots are about the configuration.
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
            for marker in spec["markers"]:
                _add_marker(renderer.scene, marker)
            images.append(renderer.render().copy())
    return np.array(images)


if __name__ == "__main__":
    request_path, reply_path, request_spec = sys.argv[1:4]
    with np.load(request_path) as request_data:
        rendered = _render_here(request_data["qpos"], json.loads(request_spec))
    np.savez(reply_path, images=rendered)
