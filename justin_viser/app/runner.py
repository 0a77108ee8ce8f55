"""The simulation's worker: the 1 kHz loop that tracks wall-clock time, its inbox and its snapshot.

The worker is a process of its own by default (``mode="process"``): Python runs one thread at a
time, and beside the viewer a simulation thread loses real time (``python -m
justin_viser.app.bench`` measures both).  The viewer never touches ``Simulation``: it puts
commands in the inbox, which the loop applies between two cycles, takes events (notices,
errors, messages) from the outbox, and copies the shared snapshot the loop writes every 10 ms.
"""

from __future__ import annotations

import gc
import math
import multiprocessing
import os
import queue
import threading
import time
import traceback
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np

from ..simulation import Simulation
from . import commands
from .commands import Spring
from .scenarios import SCENARIOS, Script
from .snapshot import MAX_ARROWS, MAX_PLOT_CHANNELS, MAX_RAYS, STATUS, Snapshot, allocate, snapshot_layout

PUBLISH_CYCLES = 10  # snapshot and plot row every 10 ms
DRAIN_CYCLES = 5  # the inbox is read every 5 ms: polling a process queue costs about 15 us, a user waits no longer
MAX_LAG_S = 0.1  # further behind than this, the loop gives the time up instead of racing to catch up
STATS_WINDOW_S = 0.5
ARROW_M_PER_N = 0.005  # drawn force arrows: 40 N is 0.2 m long
PAUSED_PERIOD_S = 0.01
LOOP_NICE = -20  # the control loop first: before the viewer (-10) and a browser on the same cores
# Where the OS allows it (root or CAP_SYS_NICE) and another CPU is left for everything else, the loop runs
# under SCHED_FIFO, as a robot's control loop does: no ordinary process preempts it (measured beside one
# Chromium with software WebGL on 2 vCPUs: the loop got 79 % of a CPU at nice -20, 95 % under SCHED_FIFO).
# Linux's real-time throttling still leaves others 5 % of its CPU.  The price: while the loop cannot keep
# real time it holds its CPU, and everything else shares the rest (four software-rendered pages on 2 vCPUs
# then load slowly).  JUSTIN_VISER_REALTIME=0 in the environment keeps the loop at LOOP_NICE only.
LOOP_REALTIME_PRIORITY = 10
REALTIME_SWITCH = "JUSTIN_VISER_REALTIME"
# Between cycles the loop of its own process spins instead of sleeping: a CPU that went idle for the
# 0.4 ms to the next cycle (on a VM: a halted vCPU) comes back with cold caches, and the next cycle then
# took 960 instead of 530 us here.  The price is one CPU kept busy; JUSTIN_VISER_SPIN=0 sleeps instead.
SPIN_SWITCH = "JUSTIN_VISER_SPIN"
# A loop that spins under SCHED_FIFO uses all of its CPU, so Linux's real-time throttling
# (sched_rt_runtime_us: 950 ms of every second) stopped it for 46-50 ms once a second, and it then had to
# race to catch up.  It therefore spins as an ordinary thread at LOOP_NICE and takes SCHED_FIFO back for the
# cycle itself (two system calls, 1.8 us): only the cycles count against the real-time budget.
# The controller's matrices are small: BLAS threads only add hand-offs, and a pool thread left below the
# loop's raised priority stalls it outright on a busy machine (measured: no cycle at all in 4 s).
SINGLE_THREADED_BLAS = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
_FIELD = {name: k for k, name in enumerate(STATUS)}
_ORDINARY = os.sched_param(0) if hasattr(os, "sched_param") else None

Event = tuple[str, Any, Any]  # (kind, client id or None, payload)


class SimLoop:
    """Owns the Simulation; runs cycles on time, applies commands between them, publishes snapshots."""

    def __init__(self, snapshot: Snapshot, inbox: Any, outbox: Any, scheduling: str = "default priority",
                 spin: bool = False):
        self.sim = Simulation()
        self.spin = spin
        realtime = hasattr(os, "sched_getscheduler") and os.sched_getscheduler(0) == os.SCHED_FIFO
        self._fifo = os.sched_getparam(0) if spin and realtime else None  # the class the cycles run in
        self.scheduling = scheduling + (", spinning between cycles" if spin else "") + (
            " as an ordinary thread" if self._fifo is not None else "")
        self.snapshot, self.inbox, self.outbox = snapshot, inbox, outbox
        self.paused = False
        self.quit = False
        self.springs: dict[Any, Spring] = {}
        self.script: Script = []
        self._script_start = 0.0
        self._spring_arrows: list[tuple[np.ndarray, np.ndarray]] = []
        self._seen_messages = len(self.sim.messages)
        self._totals = {"cycles": 0, "late_cycles": 0, "busy_s": 0.0}  # since start, for benchmarks
        self._plot_count = 0
        self._stats = {"real_time_factor": 0.0, "cycle_us": 0.0, "late_share": 0.0, "lag_ms": 0.0}
        self.channels = (["time"] + [f"subtask:{n}" for n in self.sim.subtask_names]
                         + [f"addend:{k}" for k in ("cart", "ca_I", "null")]
                         + [f"base:{k}" for k in ("vx", "vy", "vtheta")] + ["error:right", "error:left"])
        if len(self.channels) > MAX_PLOT_CHANNELS:
            raise ValueError(f"{len(self.channels)} plot channels exceed the snapshot's {MAX_PLOT_CHANNELS}")
        s = self.sim
        self._handlers = {
            "tcp_target": lambda side, p, q: s.set_tcp_target(side, p, q),
            "reset_targets": s.reset_targets,
            "push": lambda link, direction, magnitude, duration: s.push(
                link, commands.push_force(direction, magnitude), duration),
            "drag": self._drag,
            "add_obstacle": lambda *a: self._obstacles(s.add_obstacle, *a),
            "move_obstacle": s.move_obstacle,
            "remove_obstacle": lambda *a: self._obstacles(s.remove_obstacle, *a),
            "subtask": s.set_subtask_enabled,
            "cartesian": self._cartesian,
            "torso_target": s.set_torso_target,
            "base_target": s.set_base_target,
            "clear_base_target": s.clear_base_target,
            "pause": self._pause,
            "reset": self._reset,
            "scenario": self._scenario,
            "quit": self._quit,
        }
        self._anchor()

    def info(self) -> dict[str, Any]:
        """What the viewer needs to build its controls."""
        s = self.sim
        return {
            "subtasks": {n: s.subtask_enabled(n) for n in s.subtask_names},
            "cartesian": {f: float(getattr(s.controller.cartesian, f)) for f in commands.CARTESIAN_LIMITS},
            "channels": self.channels,
            "scenarios": list(SCENARIOS),
            "dt": s.dt,
            "scheduling": self.scheduling,
        }

    # -- the loop --------------------------------------------------------------------------------
    def run(self) -> None:
        """Cycle until told to quit (or orphaned), keeping simulated time on wall-clock time."""
        self.outbox.put(("info", None, self.info()))
        parent, cycles = os.getppid(), 0
        self._publish(plot=False)
        while not self.quit:
            if cycles % DRAIN_CYCLES == 0 or self.paused:
                self._drain()
            if self.paused or self.quit:
                self._publish(plot=False)
                time.sleep(PAUSED_PERIOD_S)
                self._anchor()
                continue
            self._keep_time()
            try:
                self._cycle()
            except Exception as error:  # the loop must survive anything a cycle throws
                self._fail(error)
                continue
            cycles += 1
            if cycles % PUBLISH_CYCLES == 0:
                self._publish(plot=True)
            if cycles % 1000 == 0 and os.getppid() != parent:
                return

    def _anchor(self, restart_stats: bool = True) -> None:
        """Tie the present simulated time to now (after a pause, a reset or a lag given up)."""
        self._wall0, self._sim0 = time.perf_counter(), self.sim.time
        if restart_stats:
            self._window = [self._wall0, self._sim0, 0, 0.0, 0]  # wall, sim, cycles, busy s, late cycles

    def _keep_time(self) -> None:
        ahead = (self.sim.time - self._sim0) - (time.perf_counter() - self._wall0)
        if ahead > 0.0:
            if self.spin:
                until = time.perf_counter() + ahead
                self._schedule(os.SCHED_OTHER, _ORDINARY)
                while time.perf_counter() < until:
                    pass
                self._schedule(os.SCHED_FIFO, self._fifo)
            else:
                time.sleep(ahead)
        elif ahead < -MAX_LAG_S:
            self._anchor(restart_stats=False)  # the time lost still counts against the real-time factor

    def _schedule(self, policy: int, param: Any) -> None:
        """Switch the loop's scheduling class (spin ordinary, cycle real-time); if the OS stops allowing it, the
        loop stays as it is and says so."""
        if self._fifo is None:
            return
        try:
            os.sched_setscheduler(0, policy, param)
        except OSError as error:
            self._fifo = None
            self.outbox.put(("message", None, f"the loop keeps its present scheduling class ({error})"))

    def _cycle(self) -> None:
        s = self.sim
        while self.script and self.script[0][0] <= s.time - self._script_start:
            self.script.pop(0)[1](s)
        self._spring_arrows = [commands.apply_spring(s, spring) for spring in self.springs.values()]
        start = time.perf_counter()
        s.advance()
        end = time.perf_counter()
        if len(s.messages) > self._seen_messages:  # diverged and reset to home
            for text in s.messages[self._seen_messages:]:
                self.outbox.put(("message", None, text))
            self._seen_messages = len(s.messages)
            self._after_reset()
            return
        w, late = self._window, (end - self._wall0) > (s.time - self._sim0)  # finished after its simulated end
        w[2] += 1
        w[3] += end - start
        w[4] += late
        self._totals["cycles"] += 1
        self._totals["late_cycles"] += late
        self._totals["busy_s"] += end - start
        if end - w[0] >= STATS_WINDOW_S:
            self._stats = {"real_time_factor": (s.time - w[1]) / (end - w[0]), "cycle_us": 1e6 * w[3] / w[2],
                           "late_share": w[4] / w[2], "lag_ms": 1e3 * ((end - self._wall0) - (s.time - self._sim0))}
            self._window = [end, s.time, 0, 0.0, 0]

    def _fail(self, error: Exception) -> None:
        self.paused = True
        where = traceback.extract_tb(error.__traceback__)[-1]
        text = f"{type(error).__name__}: {error} ({os.path.basename(where.filename)}:{where.lineno}); paused"
        self.outbox.put(("error", None, text))
        self.outbox.put(("paused", None, True))

    # -- commands --------------------------------------------------------------------------------
    def _drain(self) -> None:
        while True:
            try:
                name, args, client = self.inbox.get_nowait()
            except queue.Empty:
                return
            try:
                handler = self._handlers.get(name)
                if handler is None:
                    raise ValueError(f"unknown command {name!r}")
                handler(*args)
            except ValueError as error:
                self.outbox.put(("notice", client, str(error)))
            except Exception as error:  # a bad command must not end the loop
                self._fail(error)

    def _drag(self, key: Any, phase: str, link: str, grabbed, pointer) -> None:
        if phase == "end":
            self.springs.pop(key, None)
        elif phase == "start" or key not in self.springs:
            self.springs[key] = commands.start_spring(self.sim, link, grabbed, pointer)
        else:
            self.springs[key].pointer = commands.point("pointer", pointer)

    def _obstacles(self, change, *args) -> None:
        change(*args)
        placed = {n: (o.shape, o.size.tolist(), o.position.tolist()) for n, o in self.sim.obstacles.items()}
        self.outbox.put(("obstacles", None, placed))

    def _cartesian(self, field: str, value: Any) -> None:
        try:
            commands.set_cartesian(self.sim, field, value)
        finally:  # accepted or refused, every browser shows what the controller runs with
            self.outbox.put(("cartesian", None, self.info()["cartesian"]))

    def _pause(self, paused: bool) -> None:
        self.paused = bool(paused)
        self.outbox.put(("paused", None, self.paused))

    def _reset(self) -> None:
        self.sim.reset()
        self._after_reset()

    def _after_reset(self) -> None:
        self.springs.clear()
        self.script = []
        self._plot_count = 0
        self._anchor()
        self.outbox.put(("reset", None, None))

    def _scenario(self, name: str) -> None:
        if name not in SCENARIOS:
            raise ValueError(f"unknown scenario {name!r}; have {list(SCENARIOS)}")
        self._reset()
        self.script, self._script_start = SCENARIOS[name](self.sim), self.sim.time
        self.outbox.put(("scenario", None, name))

    def _quit(self) -> None:
        self.quit = True

    # -- snapshot --------------------------------------------------------------------------------
    def _publish(self, plot: bool) -> None:
        s, d = self.sim, self.sim.plant.data
        arrows = [(p.site, p.body, p.force) for p in s.active_pushes()]
        rays, points = s.plant.tof.rays_world[:MAX_RAYS], s.plant.tof.points[:MAX_RAYS]
        row = self._plot_row() if plot and len(s.log) else None
        with self.snapshot.writing() as v:
            st = v["status"]
            st[_FIELD["time"]] = s.time
            for name, value in self._stats.items():
                st[_FIELD[name]] = value
            st[_FIELD["paused"]] = float(self.paused)
            for name, value in self._totals.items():
                st[_FIELD[name]] = value
            st[_FIELD["loop_cpu_s"]] = time.thread_time()
            v["xpos"][:] = d.xpos
            v["xquat"][:] = d.xquat
            for k, side in enumerate(("right", "left")):
                for j, (p, q) in enumerate((s.tcp_pose(side), s.tcp_target(side), s.tcp_desired(side))):
                    v["tcp"][k, j, :3], v["tcp"][k, j, 3:] = p, q
            v["tcp_error"][:] = 0.0 if s.last_command is None else s.last_command.tcp_errors.reshape(2, 6)
            v["base_pose"][:] = s.base_pose()
            n = 0
            for site, body, force in arrows[:MAX_ARROWS]:
                head = d.site_xpos[site] if site >= 0 else d.xipos[body]
                v["arrows"][n] = (head - ARROW_M_PER_N * force, head)
                n += 1
            for at, force in self._spring_arrows[:MAX_ARROWS - n]:
                v["arrows"][n] = (at, at + ARROW_M_PER_N * force)
                n += 1
            st[_FIELD["arrows"]] = n
            v["rays"][:len(rays)] = rays
            v["points"][:len(points)] = points
            st[_FIELD["rays"]], st[_FIELD["points"]] = len(rays), len(points)
            if row is not None:
                ring = v["plot"]
                ring[self._plot_count % len(ring), :len(row)] = row
                self._plot_count += 1
            st[_FIELD["plot_rows"]] = min(self._plot_count, len(v["plot"]))
            st[_FIELD["plot_head"]] = self._plot_count % len(v["plot"])
            st[_FIELD["writes"]] += 1.0

    def _plot_row(self) -> list[float]:
        log = self.sim.log
        c = log.columns
        names = ["time", *(f"subtask_{n}" for n in self.sim.subtask_names), "addend_cart", "addend_ca_I", "addend_null"]
        scalars = [c[n].start for n in names] + list(range(c["base_velocity"].start, c["base_velocity"].stop))
        errors = [c[f"tcp_error_{side}"].start for side in ("right", "left")]
        row = log.last_row()
        return row[scalars].tolist() + [math.sqrt(float(row[k:k + 3] @ row[k:k + 3])) for k in errors]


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


def _switched_on(variable: str) -> bool:
    """An on/off environment switch, on unless set to 0."""
    return os.environ.get(variable, "1") != "0"


def run_worker(n_bodies: int, buffer: Any, inbox: Any, outbox: Any, own_process: bool) -> None:
    """Entry point of the worker (process or thread): build the simulation, then run its loop."""
    # A thread stays at its process's priority: the process's BLAS pool is running already and would stall it.
    realtime = LOOP_REALTIME_PRIORITY if _switched_on(REALTIME_SWITCH) else None
    scheduling = prioritize(LOOP_NICE, realtime) if own_process else "the viewer's thread"
    try:
        # A thread must not spin: it would hold the interpreter the viewer runs in.
        spin = own_process and _switched_on(SPIN_SWITCH)
        loop = SimLoop(Snapshot(snapshot_layout(n_bodies), buffer), inbox, outbox, scheduling, spin)
    except Exception as error:  # report why the simulation cannot start instead of dying silently
        outbox.put(("fatal", None, f"{type(error).__name__}: {error}"))
        return
    gc.freeze()  # the model and its data live for good: keep them out of the collector's passes
    loop.run()


class SimulationHost:
    """The viewer's handle on the worker: ``send`` commands, take ``events``, ``read`` the snapshot."""

    def __init__(self, n_bodies: int, mode: str = "process"):
        layout = snapshot_layout(n_bodies)
        buffer = allocate(layout)
        self.snapshot = Snapshot(layout, buffer)
        if mode == "process":
            ctx = multiprocessing.get_context("spawn")  # the viewer has threads already: never fork them
            self._inbox, self._outbox = ctx.Queue(), ctx.Queue()
            self._worker: Any = ctx.Process(target=run_worker,
                                            args=(n_bodies, buffer, self._inbox, self._outbox, True),
                                            name="justin-simulation", daemon=True)
        elif mode == "thread":
            self._inbox, self._outbox = queue.SimpleQueue(), queue.SimpleQueue()
            self._worker = threading.Thread(target=run_worker,
                                            args=(n_bodies, buffer, self._inbox, self._outbox, False),
                                            name="justin-simulation", daemon=True)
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
