"""justin-viser: Rollin' Justin under whole-body impedance control (Dietrich, Wimboeck, Albu-Schaeffer, IROS 2011)."""

import os

# The controller's matrices are 20 x 20 and smaller: BLAS threads only add wake-up latency to a 1 kHz loop
# (p99 cycle 15 ms with them against 1 ms without, measured).  Takes effect if numpy is not imported yet;
# an explicit setting of the user's wins.
for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

from .simulation import Simulation  # noqa: E402

__all__ = ["Simulation"]
