"""Keeping simulated time on wall-clock time: waiting between cycles, the OS's scheduling, the loop's statistics.

Where the OS allows it (root or CAP_SYS_NICE) and another CPU is left for everything else, the loop
runs under SCHED_FIFO, as a robot's control loop does: no ordinary process preempts it.  Linux's
real-time throttling still leaves others a share of its CPU.  The price: while the loop cannot keep
real time it holds its CPU.  Between cycles the loop of its own process spins instead of sleeping: a
CPU that went idle until the next cycle (on a VM: a halted vCPU) comes back with cold caches.  A
spinning loop under SCHED_FIFO would use all of its CPU and be throttled for tens of milliseconds once
a second, so it spins as an ordinary thread and takes SCHED_FIFO back for the cycle itself: only the
cycles count against the real-time budget.  docs/performance.md has the measurements.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from .. import SINGLE_THREADED_BLAS

MAX_LAG_S = 0.1  # further behind than this, the loop gives the time up instead of racing to catch up
STATS_WINDOW_S = 0.5
SPEEDS = {"1": 1.0, "1/2": 0.5, "1/4": 0.25, "1/10": 0.1}  # simulated seconds per wall-clock second, as MuJoCo's viewer
KEEPING_UP = 0.97  # a loop at less than this share of its speed cannot keep up
LOOP_NICE = -20  # the control loop first: before the viewer (-10) and a browser on the same cores
LOOP_REALTIME_PRIORITY = 10
REALTIME_SWITCH = "JUSTIN_VISER_REALTIME"  # =0: the loop stays at LOOP_NICE, never SCHED_FIFO
SPIN_SWITCH = "JUSTIN_VISER_SPIN"  # =0: the loop sleeps between cycles instead of spinning
_ORDINARY = os.sched_param(0) if hasattr(os, "sched_param") else None


class Pacer:
    """Ties simulated time to the wall clock and measures how well the loop keeps it."""

    def __init__(self, spin: bool, report: Callable[[str], None]):
        self.spin = spin
        self.report = report  # says what the OS refused
        self.speed = 1.0  # simulated seconds per wall-clock second
        realtime = hasattr(os, "sched_getscheduler") and os.sched_getscheduler(0) == os.SCHED_FIFO
        self.fifo = os.sched_getparam(0) if spin and realtime else None  # the class the cycles run in
        self.stats = {"real_time_factor": 0.0, "cycle_us": 0.0, "late_share": 0.0, "lag_ms": 0.0}  # last window
        self.totals = {"cycles": 0, "late_cycles": 0, "busy_s": 0.0}  # since start, for benchmarks
        self.anchor(0.0)

    def describe(self, scheduling: str) -> str:
        """How the loop is scheduled, in words."""
        return (
            scheduling
            + (", spinning between cycles" if self.spin else "")
            + (" as an ordinary thread" if self.fifo is not None else "")
        )

    def anchor(self, sim_time: float, restart_stats: bool = True) -> None:
        """Tie ``sim_time`` to now (at a start, after a pause, a reset or a lag given up)."""
        self.wall0, self.sim0 = time.perf_counter(), sim_time
        if restart_stats:
            self._window = [self.wall0, sim_time, 0, 0.0, 0]  # wall, sim, cycles, busy s, late cycles

    def set_speed(self, speed: float, sim_time: float) -> None:
        """Run at ``speed`` times real time from now on."""
        self.speed = speed
        self.anchor(sim_time)

    def wait(self, sim_time: float) -> None:
        """Until the wall clock reaches ``sim_time`` (at the speed); far behind it, give the lost time up."""
        ahead = (sim_time - self.sim0) / self.speed - (time.perf_counter() - self.wall0)
        if ahead > 0.0:
            if self.spin:
                until = time.perf_counter() + ahead
                self._schedule(os.SCHED_OTHER, _ORDINARY)
                while time.perf_counter() < until:
                    pass
                self._schedule(os.SCHED_FIFO, self.fifo)
            else:
                time.sleep(ahead)
        elif ahead < -MAX_LAG_S:
            self.anchor(sim_time, restart_stats=False)  # the time lost still counts against the real-time factor

    def _schedule(self, policy: int, param: Any) -> None:
        """Switch the scheduling class (spin ordinary, cycle real-time); if the OS stops allowing it, stay as it is
        and say so."""
        if self.fifo is None:
            return
        try:
            os.sched_setscheduler(0, policy, param)
        except OSError as error:
            self.fifo = None
            self.report(f"the loop keeps its present scheduling class ({error})")

    def count(self, start: float, end: float, sim_time: float) -> None:
        """Count a cycle that ran from ``start`` to ``end`` (perf_counter) and ended at ``sim_time``."""
        w, late = self._window, (end - self.wall0) > (sim_time - self.sim0) / self.speed  # after its wall-clock end
        w[2] += 1
        w[3] += end - start
        w[4] += late
        self.totals["cycles"] += 1
        self.totals["late_cycles"] += late
        self.totals["busy_s"] += end - start
        if end - w[0] >= STATS_WINDOW_S:
            self.stats = {
                "real_time_factor": (sim_time - w[1]) / (end - w[0]),
                "cycle_us": 1e6 * w[3] / w[2],
                "late_share": w[4] / w[2],
                "lag_ms": 1e3 * ((end - self.wall0) - (sim_time - self.sim0) / self.speed),
            }
            self._window = [end, sim_time, 0, 0.0, 0]


@contextmanager
def single_threaded_blas() -> Iterator[None]:
    """Processes spawned inside get one BLAS thread (they take the environment as it is then)."""
    saved = {k: os.environ.get(k) for k in SINGLE_THREADED_BLAS}
    os.environ.update(SINGLE_THREADED_BLAS)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k)
            else:
                os.environ[k] = v


def prioritize(nice: int, realtime_priority: int | None = None) -> str:
    """Run the calling thread (and threads it starts later) at ``nice``, and under SCHED_FIFO at
    ``realtime_priority`` if given and more than one CPU is ours, where the OS allows it; says what it got."""
    got = "default priority"
    try:
        os.setpriority(os.PRIO_PROCESS, 0, nice)  # Linux: 0 is the calling thread
        got = f"nice {nice}"
    except PermissionError:
        pass  # an unprivileged user keeps the default priority: everything runs, only less protected
    if realtime_priority is not None and hasattr(os, "sched_setscheduler") and len(os.sched_getaffinity(0)) > 1:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(realtime_priority))
            got = f"SCHED_FIFO {realtime_priority}"
        except (PermissionError, OSError):
            pass
    return got


def switched_on(variable: str) -> bool:
    """An on/off environment switch, on unless set to 0."""
    return os.environ.get(variable, "1") != "0"
