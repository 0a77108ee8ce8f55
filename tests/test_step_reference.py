"""The closed loop follows the recorded step trajectory within 1e-6 m.

The reference was recorded before the control cycle was compiled, by ``python tests/test_step_reference.py``;
rerun that only when the controller's behaviour is meant to change.
"""

from pathlib import Path

import numpy as np

from justin_viser.experiments.step import StepConfig
from justin_viser.simulation import Simulation

DATA = Path(__file__).parent / "data" / "step_reference.npz"
CHANNELS = ("time", "tcp_position_right", "tcp_position_left", "base_pose")


def record(config: StepConfig) -> dict[str, np.ndarray]:
    """The step of Fig. 4 (every subtask on), logged every cycle: time, both TCPs, the base pose."""
    sim = Simulation()
    sim.step(config.settle_s)
    start, wxyz = sim.tcp_pose["right"]
    sim.set_tcp_target("right", start + [config.step_m, 0.0, 0.0], wxyz, smooth=False)
    sim.step(config.watch_s)
    return {name: sim.log[name] for name in CHANNELS}


def test_step_trajectory_matches_the_recorded_one():
    reference = np.load(DATA)
    now = record(StepConfig.quick())
    for name in CHANNELS:
        assert now[name].shape == reference[name].shape, name
        assert np.abs(now[name] - reference[name]).max() <= 1e-6, name


if __name__ == "__main__":
    np.savez_compressed(DATA, **record(StepConfig.quick()))
    print(f"wrote {DATA}")
