"""justin-viser: Rollin' Justin under whole-body impedance control (Dietrich, Wimboeck, Albu-Schaeffer, IROS 2011)."""

import os

# The controller's matrices are 20 x 20 and smaller: BLAS threads only add wake-up latency to a 1 kHz loop
# (its p99 cycle: docs/performance.md), and a pool thread left below the app loop's raised priority stalls it.
# Takes effect if numpy is not imported yet; an explicit setting of the user's wins here (the app's worker
# process is always given one thread).
SINGLE_THREADED_BLAS = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
for _variable, _value in SINGLE_THREADED_BLAS.items():
    os.environ.setdefault(_variable, _value)

from .simulation import Pose, Simulation  # noqa: E402

__all__ = ["Pose", "Simulation"]
