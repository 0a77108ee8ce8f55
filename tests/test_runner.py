"""The simulation worker's loop without a viewer: keeping time, and surviving the OS's refusals."""

import os
import queue
import time

import pytest

from justin_viser.app.runner import SimLoop
from justin_viser.app.snapshot import Snapshot, allocate, snapshot_layout


@pytest.fixture(scope="module")
def loop(robot):
    layout = snapshot_layout(robot.mj_model.nbody)
    return SimLoop(Snapshot(layout, allocate(layout)), queue.SimpleQueue(), queue.SimpleQueue(), spin=True)


def test_a_refused_switch_of_scheduling_class_leaves_the_loop_running(loop, monkeypatch):
    def refuse(*args):
        raise PermissionError(1, "Operation not permitted")

    loop._fifo = os.sched_param(10)  # as if the loop had started under SCHED_FIFO
    monkeypatch.setattr(os, "sched_setscheduler", refuse)
    t0 = loop.sim.time
    for _ in range(3):
        loop._wall0, loop._sim0 = time.perf_counter(), loop.sim.time - 1e-3  # 1 ms ahead: the loop spins
        loop._keep_time()
        loop._cycle()
    assert loop.sim.time == pytest.approx(t0 + 3 * loop.sim.dt)
    assert loop._fifo is None, "the loop kept trying a switch the OS refuses"
    events = []
    while not loop.outbox.empty():
        events.append(loop.outbox.get())
    assert any(kind == "message" and "scheduling class" in text for kind, _, text in events)
