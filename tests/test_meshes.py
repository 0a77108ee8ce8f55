"""The mesh generator: reproducible files, one tight convex hull per link."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from justin_viser.robot import meshes
from justin_viser.robot.base_design import CORNERS
from justin_viser.robot.table import BODIES

COMMITTED = Path(__file__).resolve().parents[1] / "justin_viser" / "meshes"
MODEL_LINKS = set(BODIES) | {f"{c}_{part}" for c in CORNERS for part in ("leg", "steer", "wheel")}


@pytest.fixture(scope="module")
def parts():
    return meshes.link_parts()


@pytest.fixture(scope="module")
def hulls():
    return meshes.collision_hulls()


def _stl_files(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.glob("*/*.stl"))}


def test_generation_reproduces_the_committed_meshes(tmp_path):
    written = meshes.write_meshes(tmp_path)
    fresh, committed = _stl_files(tmp_path), _stl_files(COMMITTED)
    assert len(written) == len(fresh)
    assert sorted(fresh) == sorted(committed), "file sets differ: rerun python -m justin_viser.robot.meshes"
    changed = [name for name in fresh if fresh[name] != committed[name]]
    assert not changed, f"regenerated files differ: {changed[:5]}"


def test_rewriting_removes_stale_files(tmp_path):
    (tmp_path / "visual").mkdir()
    stale = tmp_path / "visual" / "gone__blue.stl"
    stale.write_bytes(b"old")
    meshes.write_meshes(tmp_path)
    assert not stale.exists()


def test_every_model_link_has_geometry_and_a_hull(parts, hulls):
    assert set(parts) == MODEL_LINKS
    assert set(hulls) == MODEL_LINKS
    assert all(mat in meshes.MATERIALS for link in parts.values() for mat, _ in link)


def test_hulls_are_small_closed_convex_polytopes(hulls):
    for name, hull in hulls.items():
        assert len(hull.vertices) <= meshes.MAX_HULL_VERTICES, name
        assert hull.is_watertight and hull.is_convex, name
        assert hull.volume > 0.0, name


def test_hulls_contain_their_visual_meshes(parts, hulls):
    for name, hull in hulls.items():
        vertices = np.vstack([mesh.vertices for _, mesh in parts[name]])
        plane_offsets = np.einsum("ij,ij->i", hull.face_normals, hull.triangles[:, 0])
        outside = (hull.face_normals @ vertices.T - plane_offsets[:, None]).max(axis=0)
        assert np.mean(outside <= 0.002) >= 0.95, name
