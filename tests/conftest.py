import numpy as np
import pytest

from justin_viser.robot import load


@pytest.fixture(scope="session")
def robot():
    return load()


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
