"""A TCP gizmo after a drag: it waits for the simulation's target instead of jumping back to a stale one."""

import numpy as np
import pytest
import viser

from justin_viser.app import gizmos
from justin_viser.app.probes import free_port


@pytest.fixture(scope="module")
def server():
    s = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    yield s
    s.stop()


def _gizmo(server) -> gizmos.Gizmo:
    g = gizmos.Gizmo(server, f"/test/{free_port()}", lambda *args: None, 0.2)
    g.handle.position, g.handle.wxyz = (0.5, 0.0, 1.0), (1.0, 0.0, 0.0, 0.0)
    return g


def test_after_a_drag_the_gizmo_ignores_a_stale_target_until_the_new_one_arrives(server):
    g = _gizmo(server)
    dragged, stale = np.array([0.5, 0.0, 1.0]), np.array([0.4, 0.0, 1.0])
    unit = np.array([1.0, 0.0, 0.0, 0.0])
    g.hold(dragged, unit)  # as a drag's end does
    g.follow(stale, unit)  # a snapshot from before the simulation took the new target
    assert np.allclose(g.handle.position, dragged)
    g.follow(dragged, -unit)  # the target arrived (the same rotation, the other sign)
    assert not g.holding
    g.follow(stale, unit)  # from now on the gizmo follows the simulation again
    assert np.allclose(g.handle.position, stale)


def test_a_refused_target_sends_the_gizmo_back_once_the_wait_is_over(server):
    g = _gizmo(server)
    kept = np.array([0.4, 0.0, 1.0])
    unit = np.array([1.0, 0.0, 0.0, 0.0])
    g.hold(np.array([0.5, 0.0, 1.0]), unit, seconds=-1e-3)  # the wait is over
    g.follow(kept, unit)
    assert np.allclose(g.handle.position, kept)
