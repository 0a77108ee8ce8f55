"""The simulation worker's loop without a viewer: keeping time, and surviving the OS's refusals."""

import os
import queue

import pytest

from justin_viser.app.pacer import Pacer
from justin_viser.app.runner import SimLoop
from justin_viser.app.snapshot import Snapshot, allocate, snapshot_layout


@pytest.fixture(scope="module")
def loop(robot):
    layout = snapshot_layout(robot.mj_model.nbody)
    return SimLoop(Snapshot(layout, allocate(layout)), queue.SimpleQueue(), queue.SimpleQueue(), spin=True)


def test_a_refused_switch_of_scheduling_class_leaves_the_loop_running(loop, monkeypatch):
    def refuse(*args):
        raise PermissionError(1, "Operation not permitted")

    reports = []
    pacer = Pacer(spin=True, report=reports.append)
    pacer.fifo = os.sched_param(10)  # as if the loop had started under SCHED_FIFO
    monkeypatch.setattr(os, "sched_setscheduler", refuse)
    loop.pacer = pacer
    t0 = loop.sim.time
    for _ in range(3):
        pacer.anchor(loop.sim.time - 1e-3)  # 1 ms ahead: the loop spins
        pacer.wait(loop.sim.time)
        loop.cycle()
    assert loop.sim.time == pytest.approx(t0 + 3 * loop.sim.dt)
    assert pacer.fifo is None, "the loop kept trying a switch the OS refuses"
    assert pacer.totals["cycles"] == 3
    assert any("scheduling class" in text for text in reports)


def test_commands_go_through_the_table_and_bad_ones_are_refused(loop):
    loop.inbox.put(("subtask", ("torso", False), "client"))
    loop.inbox.put(("cartesian", ("damping_ratio", 99.0), "client"))
    loop.inbox.put(("no_such_command", (), "client"))
    loop.inbox.put(("push", ("right_tcp", [1, 0, 0]), "client"))  # an argument short
    loop.drain()
    events = []
    while not loop.outbox.empty():
        events.append(loop.outbox.get())
    notices = [text for kind, client, text in events if kind == "notice" and client == "client"]
    assert len(notices) == 3 and "damping_ratio" in notices[0] and "unknown command" in notices[1]
    assert not loop.sim.subtask_enabled["torso"]
    assert loop.sim.impedance.damping_ratio == pytest.approx(0.7)
    assert not loop.paused
    loop.inbox.put(("subtask", ("torso", True), None))
    loop.drain()
    assert loop.sim.subtask_enabled["torso"]
