"""Shared snapshot of the simulation: fixed float64 blocks behind a sequence lock.

The control loop is the only writer and never waits; viewers copy a consistent state, retrying
while a write is in progress.  The buffer is a ``multiprocessing.RawArray`` so that the same
code serves a simulation thread or a simulation process.
"""

from __future__ import annotations

import ctypes
import math
import multiprocessing.sharedctypes
import time
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np

MAX_ARROWS = 16
MAX_CONTACTS = 32
MAX_RAYS = 256
MAX_PLOT_CHANNELS = 40
MAX_PAIRS = 16
MAX_JOINTS = 24
PLOT_SECONDS = 10.0
MIN_READ_ATTEMPTS = 100
PLOT_PERIOD_S = 0.01  # a plot row every 10 ms: 1000 rows for the 10 s window
STATUS = (
    "seq",
    "time",
    "real_time_factor",
    "cycle_us",
    "late_share",
    "paused",
    "speed",
    "lag_ms",
    "arrows",
    "contacts",
    "rays",
    "points",
    "pairs",
    "plot_rows",
    "plot_head",
    "writes",
    "cycles",
    "late_cycles",
    "busy_s",
    "loop_cpu_s",
)


class Layout:
    """Named float64 blocks packed one after the other in one flat buffer."""

    def __init__(self, blocks: dict[str, tuple[int, ...]]):
        self.blocks = blocks
        self.offsets: dict[str, int] = {}
        start = 0
        for name, shape in blocks.items():
            self.offsets[name] = start
            start += math.prod(shape)
        self.size = start

    def views(self, flat: np.ndarray) -> dict[str, np.ndarray]:
        """One shaped view per block into ``flat``."""
        return {
            name: flat[self.offsets[name] : self.offsets[name] + math.prod(shape)].reshape(shape)
            for name, shape in self.blocks.items()
        }


def snapshot_layout(n_bodies: int) -> Layout:
    """Blocks of one simulation instant: status, body poses, TCP frames, forces, rays, and the plot ring."""
    rows = int(round(PLOT_SECONDS / PLOT_PERIOD_S))
    return Layout(
        {
            "status": (len(STATUS),),
            "xpos": (n_bodies, 3),
            "xquat": (n_bodies, 4),
            "tcp": (2, 3, 7),  # per side: measured pose, target, desired frame (position, wxyz)
            "tcp_error": (2, 6),
            "tcp_state": (2,),  # per side: the index of its state in feedback.state_names
            "readout": (6,),  # eq. (21)'s three addends (footnote-4 norms), the commanded base twist
            "base_pose": (3,),
            "arrows": (MAX_ARROWS, 2, 3),  # tail, head (world)
            "contacts": (MAX_CONTACTS, 2, 3),  # contact point, head of its force arrow (world)
            "rays": (MAX_RAYS, 2, 3),
            "points": (MAX_RAYS, 3),
            "pairs": (MAX_PAIRS, 2, 3),  # witness points of the pairs self-collision avoidance pushes apart (world)
            "pair_force": (MAX_PAIRS, 2),  # their repulsive force (N), and 1 at level I, 0 at level II
            "icr": (3,),  # the ICR of the commanded twist (world x, y), and 1 if the base turns (else 0)
            "steering": (4, 2),  # the steering axes on the floor (world)
            "joints": (MAX_JOINTS, 3),  # each limited upper-body joint: position, lower, upper limit
            "manipulability": (2,),  # eq. (11) per arm
            "plot": (rows, MAX_PLOT_CHANNELS),
        }
    )


def allocate(layout: Layout) -> ctypes.Array:
    """A zeroed buffer for ``layout`` that a spawned process can share."""
    return multiprocessing.sharedctypes.RawArray(ctypes.c_double, layout.size)


class Snapshot:
    """Seqlock access to a snapshot buffer: ``writing()`` for the loop, ``read()`` for viewers."""

    def __init__(self, layout: Layout, buffer: ctypes.Array):
        self._flat = np.frombuffer(buffer, dtype=np.float64)
        self.views = layout.views(self._flat)
        self._seq = self.views["status"][:1]

    @contextmanager
    def writing(self) -> Iterator[dict[str, np.ndarray]]:
        """Write blocks in place; readers see either all of it or none."""
        self._seq[0] += 1.0  # odd: a write is in progress
        try:
            yield self.views
        finally:
            self._seq[0] += 1.0

    def read(self, blocks: tuple[str, ...] | None = None, timeout_s: float = 2.0) -> dict[str, np.ndarray]:
        """A consistent copy of ``blocks`` (default: all); raises TimeoutError if the writer never pauses."""
        names = blocks or tuple(self.views)
        deadline = time.perf_counter() + timeout_s
        attempts = 0
        while True:
            before = self._seq[0]
            if before % 2.0 == 0.0:
                out = {name: self.views[name].copy() for name in names}
                if self._seq[0] == before:
                    return out
            attempts += 1
            if attempts > MIN_READ_ATTEMPTS and time.perf_counter() > deadline:  # not just this reader descheduled
                raise TimeoutError("the simulation's snapshot stayed mid-write")
            time.sleep(0)


def status(snapshot: dict[str, np.ndarray]) -> dict[str, float]:
    """The status block by field name."""
    return dict(zip(STATUS, snapshot["status"].tolist()))


def plot_rows(snapshot: dict[str, np.ndarray]) -> np.ndarray:
    """The plot ring's rows, oldest first."""
    s = status(snapshot)
    ring, count, head = snapshot["plot"], int(s["plot_rows"]), int(s["plot_head"])
    order = (np.arange(count) + head - count) % len(ring)
    return ring[order]
