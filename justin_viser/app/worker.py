"""The simulation's worker, a process of its own by default, and the viewer's handle on it.

Python runs one thread at a time, and beside the viewer a simulation thread loses real time
(``python -m justin_viser.app.bench`` measures both).  The viewer never touches ``Simulation``: it
puts commands in the inbox, which the loop applies between two cycles, takes events (notices,
errors, messages) from the outbox, and copies the shared snapshot the loop writes every 10 ms.
"""

from __future__ import annotations

import gc
import multiprocessing
import os
import queue
import threading
import time
from typing import Any

import numpy as np

from .pacer import (
    LOOP_NICE,
    LOOP_REALTIME_PRIORITY,
    REALTIME_SWITCH,
    SPIN_SWITCH,
    prioritize,
    single_threaded_blas,
    switched_on,
)
from .runner import Event, SimLoop
from .snapshot import Snapshot, allocate, snapshot_layout


def run_worker(n_bodies: int, buffer: Any, inbox: Any, outbox: Any, viewer_pid: int | None) -> None:
    """Entry point of the worker: build the simulation, then run its loop; in a process of its own (``viewer_pid``,
    the viewer's process, which it outlives by no more than a second), else in a thread of the viewer's."""
    own_process = viewer_pid is not None
    # A thread stays at its process's priority: the process's BLAS pool is running already and would stall it.
    realtime = LOOP_REALTIME_PRIORITY if switched_on(REALTIME_SWITCH) else None
    scheduling = prioritize(LOOP_NICE, realtime) if own_process else "the viewer's thread"
    try:
        # A thread must not spin: it would hold the interpreter the viewer runs in.
        spin = own_process and switched_on(SPIN_SWITCH)
        loop = SimLoop(Snapshot(snapshot_layout(n_bodies), buffer), inbox, outbox, scheduling, spin)
    except Exception as error:  # report why the simulation cannot start instead of dying silently
        outbox.put(("fatal", None, f"{type(error).__name__}: {error}"))
        return
    gc.freeze()  # the model and its data live for good: keep them out of the collector's passes
    loop.run(viewer_pid)


class SimulationHost:
    """The viewer's handle on the worker: ``send`` commands, take ``events``, ``read`` the snapshot."""

    def __init__(self, n_bodies: int, mode: str = "process"):
        layout = snapshot_layout(n_bodies)
        buffer = allocate(layout)
        self.snapshot = Snapshot(layout, buffer)
        if mode == "process":
            ctx = multiprocessing.get_context("spawn")  # the viewer has threads already: never fork them
            self._inbox, self._outbox = ctx.Queue(), ctx.Queue()
            self._worker: Any = ctx.Process(
                target=run_worker,
                args=(n_bodies, buffer, self._inbox, self._outbox, os.getpid()),
                name="justin-simulation",
                daemon=True,
            )
        elif mode == "thread":
            self._inbox, self._outbox = queue.SimpleQueue(), queue.SimpleQueue()
            self._worker = threading.Thread(
                target=run_worker,
                args=(n_bodies, buffer, self._inbox, self._outbox, None),
                name="justin-simulation",
                daemon=True,
            )
        else:
            raise ValueError(f"mode must be 'process' or 'thread', got {mode!r}")
        with single_threaded_blas():
            self._worker.start()

    def wait_ready(self, timeout_s: float = 900.0) -> dict[str, Any]:
        """Block until the simulation runs (a first start compiles the control cycle first: minutes on a slow
        machine); returns its ``SimLoop.info``."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            try:
                kind, _, payload = self._outbox.get(timeout=0.5)
            except queue.Empty:
                if not self._worker.is_alive():
                    break
                continue
            if kind == "info":
                return payload
            if kind == "fatal":
                raise RuntimeError(f"the simulation did not start: {payload}")
        raise RuntimeError("the simulation did not start in time")

    def send(self, name: str, *args: Any, client: Any = None) -> None:
        """Queue a command for the loop (applied between two cycles)."""
        self._inbox.put((name, args, client))

    def events(self) -> list[Event]:
        """Everything the loop reported since the last call."""
        out = []
        while True:
            try:
                out.append(self._outbox.get_nowait())
            except queue.Empty:
                return out

    def read(self, blocks: tuple[str, ...] | None = None) -> dict[str, np.ndarray]:
        """A consistent copy of the latest snapshot."""
        return self.snapshot.read(blocks)

    def alive(self) -> bool:
        """Whether the worker runs."""
        return self._worker.is_alive()

    def close(self, timeout_s: float = 5.0) -> None:
        """Stop the worker (ask first, then insist if it is a process)."""
        if self._worker.is_alive():
            self.send("quit")
            self._worker.join(timeout_s)
        if isinstance(self._worker, multiprocessing.process.BaseProcess) and self._worker.is_alive():
            self._worker.terminate()
            self._worker.join(timeout_s)
