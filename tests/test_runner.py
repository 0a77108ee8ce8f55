"""The simulation worker's loop without a viewer: keeping time, and surviving the OS's refusals."""

import os
import queue
import subprocess
import sys
import time

import pytest

from justin_viser.app.pacer import Pacer
from justin_viser.app.runner import SimLoop
from justin_viser.app.snapshot import Snapshot, allocate, snapshot_layout


def events(loop: SimLoop) -> list:
    """Everything the loop has put in its outbox."""
    out = []
    while not loop.outbox.empty():
        out.append(loop.outbox.get())
    return out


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
    notices = [text for kind, client, text in events(loop) if kind == "notice" and client == "client"]
    assert len(notices) == 3 and "damping_ratio" in notices[0] and "unknown command" in notices[1]
    assert not loop.sim.subtask_enabled["torso"]
    assert loop.sim.impedance.damping_ratio == pytest.approx(0.7)
    assert not loop.paused
    loop.inbox.put(("subtask", ("torso", True), None))
    loop.drain()
    assert loop.sim.subtask_enabled["torso"]


def test_at_a_quarter_speed_the_loop_waits_four_times_the_simulated_time(loop):
    loop.inbox.put(("speed", ("1/4",), "client"))
    loop.inbox.put(("speed", ("2",), "client"))  # not one of the speeds
    loop.drain()
    assert loop.pacer.speed == 0.25
    assert any(kind == "notice" and "speed must be one of" in text for kind, _, text in events(loop))
    loop.pacer.spin = False
    start_sim, start_wall = loop.sim.time, time.perf_counter()
    loop.pacer.anchor(start_sim)
    for _ in range(20):
        loop.pacer.wait(loop.sim.time)
        loop.cycle()
    loop.pacer.wait(loop.sim.time)
    assert time.perf_counter() - start_wall >= 4 * (loop.sim.time - start_sim) - 1e-6
    loop.pacer.set_speed(1.0, loop.sim.time)


def test_single_steps_are_taken_only_while_paused_and_are_exact(loop):
    loop.inbox.put(("single_step", (0.01,), "client"))
    loop.drain()
    refused = [text for kind, _, text in events(loop) if kind == "notice"]
    assert refused and "pause" in refused[0]
    loop.paused = True
    t0 = loop.sim.time
    loop.inbox.put(("single_step", (0.01,), None))
    loop.inbox.put(("single_step", (0.001,), None))
    loop.inbox.put(("single_step", (0.5,), None))  # not one of the steps
    loop.drain()
    assert loop.sim.time == pytest.approx(t0 + 0.011, abs=1e-12)
    loop.paused = False


VIEWER = """
import os, signal, sys
from justin_viser.app.worker import SimulationHost
from justin_viser.robot import load
host = SimulationHost(load().mj_model.nbody)
print(host._worker.pid, flush=True)
if sys.argv[1] == "running":
    host.wait_ready()
os.kill(os.getpid(), signal.SIGKILL)
"""


def running(pid: int) -> bool:
    """Whether process ``pid`` exists and has not ended (a zombie has ended: nobody may be left to reap it)."""
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("when", ["starting", "running"])
def test_a_worker_whose_viewer_is_killed_stops_by_itself(when):
    """A killed viewer cannot stop its worker, which spins a CPU at real-time priority: the worker stops by itself,
    also when the viewer died while the worker was still building the simulation."""
    viewer = subprocess.run([sys.executable, "-c", VIEWER, when], capture_output=True, text=True, timeout=600)
    worker = int(viewer.stdout.split()[0])
    deadline = time.monotonic() + 300
    while running(worker) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not running(worker), f"the worker of a viewer killed while {when} still runs"
