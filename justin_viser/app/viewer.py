"""The browser app: a viser server over the simulation worker, its scene and panels, and the frame loop.

The frame loop copies the worker's snapshot at ``FRAME_HZ`` and sends each frame inside
``server.atomic()``, so no frame mixes two simulation instants; it also turns the worker's events
into notifications.  It never waits for the simulation, and the simulation never waits for it.
It sends from its own thread, as viser allows; but viser also wakes its websocket senders by
setting an ``asyncio.Event`` from the calling thread, which can race with the event loop (seen with
four browsers as "deque mutated during iteration" inside viser).  Sending from viser's event-loop
thread instead avoids the race but cut the scene rate two- to eightfold here, so the loop sends
itself and, after any such error, flushes every client (thread-safe), so that no sender is left
asleep.
"""

from __future__ import annotations

import threading
import time
import traceback
from typing import Any

import numpy as np
import viser

from ..robot import load
from .contacts import Contacts
from .controls import Controls
from .gizmos import Gizmos
from .obstacles import Obstacles
from .overlays import EndStopChart, Overlays
from .pacer import prioritize
from .plots import Plots
from .pushes import Pushes
from .scene import RobotScene
from .snapshot import MAX_PAIRS, plot_rows, status
from .status import StatusLine
from .subtasks import SubtaskSwitches
from .worker import SimulationHost

FRAME_HZ = 40.0
PLOT_HZ = 10.0
STATUS_HZ = 5.0
NOTICE_S = 15.0  # a refusal stays long enough to be read
VIEWER_NICE = -10  # after the control loop (-20), before a browser rendering on the same cores
FRAME_BLOCKS = (
    "status",
    "xpos",
    "xquat",
    "tcp",
    "tcp_error",
    "tcp_state",
    "readout",
    "base_pose",
    "arrows",
    "contacts",
    "rays",
    "points",
    "pairs",
    "pair_force",
    "icr",
    "steering",
    "joints",
    "manipulability",
)


class App:
    """Justin in the browser: ``App(host, port)``, then ``start()`` (or ``serve_forever()``) and ``close()``."""

    def __init__(self, host: str = "127.0.0.1", port: int = 8080, mode: str = "process"):
        if mode == "process":  # before viser starts its threads, which inherit it; a simulation thread would
            prioritize(VIEWER_NICE)  # too, and wait on BLAS threads left below it
        robot = load()
        bodies = [robot.mj_model.body(b).name for b in range(robot.mj_model.nbody)]
        self.worker = SimulationHost(len(bodies), mode)  # boots while the scene is built
        self.server = viser.ViserServer(host=host, port=port, label="Rollin' Justin", verbose=False)
        self.server.initial_camera.position = (2.1, -1.8, 1.6)
        self.server.initial_camera.look_at = (0.3, 0.0, 0.9)
        self.server.initial_camera.up = (0.0, 0.0, 1.0)
        self.scene = RobotScene(self.server, robot, bodies)
        self.info = info = self.worker.wait_ready()
        send, gui = self.worker.send, self.server.gui
        gui.configure_theme(control_width="large")  # room for the charts beside the 3-D view
        self.status = StatusLine(self.server, self.address, info["tcp_states"])  # above the tabs: in view from each
        tabs = gui.add_tab_group()
        with tabs.add_tab("Drive", viser.Icon.STEERING_WHEEL):
            self.controls = Controls(self.server, send, info)
            self.gizmos = Gizmos(self.server, send)
        with tabs.add_tab("Push & obstacles", viser.Icon.HAND_STOP):
            self.pushes = Pushes(self.server, send, self.scene.meshes)
            self.obstacles = Obstacles(self.server, send)
        self.contacts = Contacts(self.server)
        with tabs.add_tab("Subtasks", viser.Icon.LIST_CHECK):
            self.subtasks = SubtaskSwitches(self.server, send, info["subtasks"])
            self.overlays = Overlays(self.server, info, MAX_PAIRS)
        with tabs.add_tab("Plots", viser.Icon.CHART_LINE):
            self.plots = Plots(self.server, info["plot_series"])
            self.end_stops = EndStopChart(self.server, info)
        self._chest = bodies.index("torso4")
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._view_hz = 0.0

    @property
    def address(self) -> str:
        """Where the server listens (the port viser actually bound)."""
        return f"http://{self.server.get_host()}:{self.server.get_port()}"

    def start(self) -> None:
        """Run the frame loop in a background thread."""
        self._thread = threading.Thread(target=self.serve_forever, name="justin-viewer", daemon=True)
        self._thread.start()

    def serve_forever(self) -> None:
        """The frame loop: snapshot -> one atomic frame, until ``close``."""
        period = 1.0 / FRAME_HZ
        next_frame = next_plot = next_status = time.perf_counter()
        rate_start, rate_frames = next_frame, 0
        last_error = ""
        while not self._stop.is_set():
            now = time.perf_counter()
            if now < next_frame:
                self._stop.wait(next_frame - now)
                continue
            next_frame = max(next_frame + period, now)  # never burst to catch up
            plot, show = now >= next_plot, now >= next_status
            if plot:
                next_plot = now + 1.0 / PLOT_HZ
            if show:
                next_status = now + 1.0 / STATUS_HZ
            try:
                self._tick(plot, show)
                rate_frames += 1
                if now - rate_start >= 1.0:
                    self._view_hz, rate_start, rate_frames = rate_frames / (now - rate_start), now, 0
            except Exception as error:  # one bad frame must not freeze every browser's view
                traceback.print_exc()
                self._wake_senders()
                if repr(error) != last_error:
                    last_error = repr(error)
                    self._notify_all("Viewer error", f"{type(error).__name__}: {error}", "red")
            if not self.worker.alive():
                self._notify_all("Simulation stopped", "The simulation worker ended; restart the app.", "red")
                return

    def _wake_senders(self) -> None:
        """Flush the broadcast and every client's buffer (thread-safe in viser): no sender stays asleep on a wake-up
        that an error interrupted."""
        self.server.flush()
        for client in self.server.get_clients().values():
            client.flush()

    def _tick(self, plot: bool, show_status: bool) -> None:
        """One pass of the frame loop: the worker's events, a frame, and (when due) the plots and the status line."""
        self._handle_events()
        snap = self.worker.read(FRAME_BLOCKS)
        self.frame(snap)
        if plot:
            self.plots.update(plot_rows(self.worker.read(("status", "plot"))))
        if show_status:
            self.status.show(snap, status(snap), self._view_hz)
            self.end_stops.update(snap["joints"][: len(self.end_stops.names)])

    def frame(self, snap: dict[str, np.ndarray]) -> None:
        """Send one simulation instant to every browser as one batch."""
        s = status(snap)
        with self.server.atomic():
            self.scene.update(snap["xpos"], snap["xquat"])
            self.gizmos.update(snap["tcp"], snap["base_pose"], (snap["xpos"][self._chest], snap["xquat"][self._chest]))
            self.pushes.update(snap["arrows"][: int(s["arrows"])])
            self.contacts.update(snap["contacts"][: int(s["contacts"])])
            self.obstacles.update(snap["rays"][: int(s["rays"])], snap["points"][: int(s["points"])])
            self.overlays.update(snap, s, self._avoiding_singularity(snap))

    def _avoiding_singularity(self, snap: dict[str, np.ndarray]) -> bool:
        """Whether eq. (12) acts: the product of the arms' manipulabilities below m_0, the avoidance switched on."""
        right, left = snap["manipulability"]
        return bool(self.subtasks.boxes["arm_singularity"].value and right * left <= self.info["arm_m0"])

    def _handle_events(self) -> None:
        for kind, client, payload in self.worker.events():
            if kind == "notice":
                self._notify(client, "Refused", payload, "yellow", auto_close_s=NOTICE_S)
            elif kind == "error":
                self._notify_all("Simulation error", payload, "red")
            elif kind == "message":
                self._notify_all("Simulation", payload, "orange")
            elif kind == "paused":
                self.controls.set_paused(bool(payload))
            elif kind == "cartesian":
                self.controls.set_cartesian(payload)
            elif kind == "obstacles":
                self.obstacles.placed_changed(payload)
            elif kind == "reset":
                self.gizmos.reset()

    def _notify(self, client_id: Any, title: str, body: str, color: str, auto_close_s: float | None = None) -> None:
        clients = self.server.get_clients()
        targets = [clients[client_id]] if client_id in clients else list(clients.values())
        for client in targets:
            client.add_notification(title, body, color=color, auto_close_seconds=auto_close_s)

    def _notify_all(self, title: str, body: str, color: str) -> None:
        self._notify(None, title, body, color)

    def close(self) -> None:
        """Stop the frame loop, the server and the simulation."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(5.0)
        self.server.stop()
        self.worker.close()
