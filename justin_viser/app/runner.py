"""The simulation's 1 kHz loop: apply the browser's commands, keep time, run a cycle, publish.

Its parts each have a module: ``pacer`` (real-time scheduling, waiting, statistics), ``handlers``
(one function per command), ``scenarios`` (the paper's experiments as scripts), ``publisher``
(the snapshot the viewer copies); ``worker`` starts the loop in its own process.
"""

from __future__ import annotations

import os
import queue
import time
import traceback
from typing import Any

from ..simulation import Simulation
from .handlers import HANDLERS, impedance_values
from .pacer import Pacer
from .publisher import Publisher, plot_series
from .scenarios import SCENARIOS, Player
from .snapshot import Snapshot

PUBLISH_CYCLES = 10  # snapshot and plot row every 10 ms
DRAIN_CYCLES = 5  # the inbox is read every 5 ms: polling a process queue is not free, and a user waits no longer
PAUSED_PERIOD_S = 0.01

Event = tuple[str, Any, Any]  # (kind, client id or None, payload)


class SimLoop:
    """Owns the Simulation; runs cycles on time, applies commands between them, publishes snapshots."""

    def __init__(
        self, snapshot: Snapshot, inbox: Any, outbox: Any, scheduling: str = "default priority", spin: bool = False
    ):
        self.sim = Simulation()
        self.inbox, self.outbox = inbox, outbox
        self.pacer = Pacer(spin, lambda text: self.outbox.put(("message", None, text)))
        self.scheduling = self.pacer.describe(scheduling)
        self.publisher = Publisher(snapshot, self.sim)
        self.player = Player()
        self.paused = False
        self.quit = False
        self._seen_messages = len(self.sim.messages)
        self._seen_recoveries = self.sim.recoveries
        self.pacer.anchor(self.sim.time)

    def info(self) -> dict[str, Any]:
        """What the viewer needs to build its controls."""
        s = self.sim
        return {
            "subtasks": s.subtask_enabled,
            "cartesian": impedance_values(self),
            "plot_series": plot_series(s),
            "tcp_states": list(self.publisher.states),
            "end_stop_joints": [j.name for j in s.joint_ranges],
            "end_stop_zones": {level.numeral: zone for level, zone in s.joint_ranges[0].zones.items()},
            "keep_out_m": s.subtask("platform_singularity").params.radius_m,
            "arm_m0": s.subtask("arm_singularity").params.m0,
            "scenarios": list(SCENARIOS),
            "dt": s.dt,
            "scheduling": self.scheduling,
        }

    def run(self, viewer_pid: int | None = None) -> None:
        """Cycle until told to quit, keeping simulated time on wall-clock time; a process whose viewer ``viewer_pid``
        is gone (its parent changed: killed, even before the loop started) stops within a second, paused or not."""

        def orphaned() -> bool:
            return viewer_pid is not None and os.getppid() != viewer_pid

        self.outbox.put(("info", None, self.info()))
        cycles = 0
        self.publish(plot=False)
        if orphaned():
            return
        while not self.quit:
            if cycles % DRAIN_CYCLES == 0 or self.paused:
                self.drain()
            if self.paused or self.quit:
                self.publish(plot=False)
                time.sleep(PAUSED_PERIOD_S)
                self.pacer.anchor(self.sim.time)
                if orphaned():
                    return
                continue
            self.pacer.wait(self.sim.time)
            try:
                self.cycle()
            except Exception as error:  # the loop must survive anything a cycle throws
                self.fail(error)
                continue
            cycles += 1
            if cycles % PUBLISH_CYCLES == 0:
                self.publish(plot=True)
            if cycles % 1000 == 0 and orphaned():
                return

    def cycle(self) -> None:
        """The scenario's due actions, one simulation cycle, counted; the simulation's messages passed on (a TCP out of
        reach or blocked, a diverged plant)."""
        s = self.sim
        self.player.run_due(s)
        start = time.perf_counter()
        s.step()
        end = time.perf_counter()
        if len(s.messages) > self._seen_messages:
            for text in s.messages[self._seen_messages :]:
                self.outbox.put(("message", None, text))
            self._seen_messages = len(s.messages)
        if s.recoveries > self._seen_recoveries:  # diverged and reset to home
            self._seen_recoveries = s.recoveries
            self.after_reset()
            return
        self.pacer.count(start, end, s.time)

    def drain(self) -> None:
        """Apply every queued command; a refused one is told to its browser, a failing one pauses the loop."""
        while True:
            try:
                name, args, client = self.inbox.get_nowait()
            except queue.Empty:
                return
            try:
                if name not in HANDLERS:
                    raise ValueError(f"unknown command {name!r}")
                HANDLERS[name](self, *args)
            except (ValueError, TypeError) as error:
                self.outbox.put(("notice", client, str(error)))
            except Exception as error:  # a bad command must not end the loop
                self.fail(error)

    def publish(self, plot: bool) -> None:
        """The snapshot of this instant (and, with ``plot``, a plot row)."""
        self.publisher.publish(self.sim, self.pacer, self.paused, plot)

    def fail(self, error: Exception) -> None:
        """Pause and say why."""
        self.paused = True
        where = traceback.extract_tb(error.__traceback__)[-1]
        text = f"{type(error).__name__}: {error} ({os.path.basename(where.filename)}:{where.lineno}); paused"
        self.outbox.put(("error", None, text))
        self.outbox.put(("paused", None, True))

    def after_reset(self) -> None:
        """After the simulation went home: no script, the plots and the clock start again, the viewer is told."""
        self.player.stop()
        self.publisher.rows = 0
        self.pacer.anchor(self.sim.time)
        self.outbox.put(("reset", None, None))
