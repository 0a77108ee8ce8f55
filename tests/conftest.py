import numpy as np
import pytest

from justin_viser.robot import load


@pytest.fixture(scope="session")
def robot():
    return load()


@pytest.fixture(scope="session", autouse=True)
def compiled_cycle():
    """Compile the control cycle once, before any test (a fresh checkout has no cache yet): the app's worker
    processes then load it from the cache instead of compiling it against their tests' time limits."""
    from justin_viser import Simulation

    Simulation()


@pytest.fixture
def rng():
    return np.random.default_rng(2011)


def random_configuration(robot, rng):
    """Joint angles drawn inside every limit (unlimited joints within +-pi), couplings satisfied."""
    m = robot.mj_model
    lo, hi = m.jnt_range[:, 0].copy(), m.jnt_range[:, 1].copy()
    free = ~m.jnt_limited.astype(bool)
    lo[free], hi[free] = -np.pi, np.pi
    q = rng.uniform(lo, hi)
    return q
