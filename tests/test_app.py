"""The browser app, end to end: ``app.py`` in a subprocess, Chromium driven by playwright.

Software WebGL draws a frame in about a second, so every action is forced (playwright's
stability checks wait for frames) and keys go to the focused field.  The simulation's state is
read from the status line the page shows and from what the server sends a bare websocket client,
which also sends what the page would not (a NaN, a gizmo drag at known coordinates).  Without a Chromium
the page tests are skipped with the reason, except under CI, where they fail.
"""

from __future__ import annotations

import math
import os
import re
import socket
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

import imageio.v3 as iio
import msgspec
import numpy as np
import pytest
import viser
import zstandard
from playwright.sync_api import Page, sync_playwright
from viser import _messages
from websockets.sync.client import connect

from justin_viser.app.probes import CHROMIUM_ARGS, VIEW_DRAWN, find_chromium

ROOT = Path(__file__).resolve().parents[1]
START_TIMEOUT_S = 120.0
STATUS = re.compile(r"t = ([\d.]+) s.*right TCP error: ([\d.]+) mm", re.S)
VIEWPORT = {"width": 1100, "height": 760}
ROBOT_BLUE = np.array([0, 92, 168])  # MATERIALS["blue"]


def free_port() -> int:
    """A TCP port nobody listens on now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def served():
    """``python app.py --port P`` as a user starts it; yields (process, address, port)."""
    port = free_port()
    proc = subprocess.Popen(
        [sys.executable, "app.py", "--port", str(port)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    lines: list[str] = []
    found = threading.Event()

    def read() -> None:
        for line in proc.stdout:
            lines.append(line)
            if line.startswith("Justin is at "):
                found.set()

    threading.Thread(target=read, daemon=True).start()
    if not found.wait(START_TIMEOUT_S):
        proc.kill()
        pytest.fail("app.py did not print its address:\n" + "".join(lines))
    address = next(line for line in lines if line.startswith("Justin is at ")).split()[-1]
    yield proc, address, int(address.rsplit(":", 1)[1])
    proc.terminate()
    try:
        proc.wait(20)
    except subprocess.TimeoutExpired:
        proc.kill()


@pytest.fixture(scope="module")
def browser():
    """The user's Chromium under playwright (see probes.find_chromium); without one the browser tests are skipped
    with the reason, except under CI (CI=true), which installs it: there they fail."""
    try:
        chromium = find_chromium()
    except LookupError as missing:
        if os.environ.get("CI") == "true":  # CI installs it: a missing browser there is a failure
            pytest.fail(str(missing))
        pytest.skip(str(missing))
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=chromium, args=CHROMIUM_ARGS)
        yield b
        b.close()


@pytest.fixture(scope="module")
def page(served, browser) -> Page:
    """One page on the served app, loaded until the status line shows.  Its 3-D view is drawn at half resolution
    (viser's fixedDpr): software WebGL at full size keeps the page too busy to take a click for seconds."""
    page = browser.new_page(viewport=VIEWPORT)
    page.goto(served[1] + "?fixedDpr=0.5")
    page.get_by_text("right TCP error").wait_for(timeout=90_000)
    page.wait_for_function(VIEW_DRAWN, timeout=90_000)
    return page


def read_status(page: Page) -> tuple[float, float]:
    """Simulated time (s) and right TCP position error (mm) from the status line."""
    match = STATUS.search(page.get_by_text("right TCP error").inner_text())
    assert match, page.get_by_text("right TCP error").inner_text()
    return float(match.group(1)), float(match.group(2))


def from_home(page: Page) -> None:
    """Reset, and wait until the simulation runs from home: whatever a test before left (a push, a drag, arms
    wherever the null space let them settle), the next starts from the same state."""
    tab(page, "Drive")
    t_before, _ = read_status(page)
    # A page that is still drawing its first frames (software WebGL) takes long to take a click.
    page.get_by_role("button", name="Reset", exact=True).click(force=True, timeout=120_000)
    deadline = time.monotonic() + 60.0
    while read_status(page)[0] >= t_before and time.monotonic() < deadline:
        time.sleep(0.2)
    assert read_status(page)[0] < t_before, "Reset did not bring the simulation back to its start"
    time.sleep(1.0)  # the status line is refreshed 5 times a second: let it show the settled robot


def test_listens_on_loopback_only(served):
    port = served[2]
    listening = []
    for line in (
        Path("/proc/net/tcp").read_text().splitlines()[1:] + Path("/proc/net/tcp6").read_text().splitlines()[1:]
    ):
        local, state = line.split()[1], line.split()[3]
        if state == "0A" and int(local.rsplit(":", 1)[1], 16) == port:
            listening.append(local.rsplit(":", 1)[0])
    assert listening == ["0100007F"], f"listening on {listening} (hex), expected 127.0.0.1 only"
    assert served[1] == f"http://127.0.0.1:{port}"


def tab(page: Page, name: str, shows: str | None = None) -> None:
    """Open one of the panel's tabs, and wait until it is selected (and, if given, the label ``shows`` visible):
    a tab visited before keeps its inputs in the page, hidden, and a busy page switches late."""
    handle = page.get_by_role("tab", name=name)
    handle.click(force=True, timeout=120_000)
    deadline = time.monotonic() + 60.0
    while handle.get_attribute("aria-selected") != "true":
        assert time.monotonic() < deadline, f"the tab {name!r} did not open"
        time.sleep(0.2)
    if shows is not None:
        page.get_by_label(shows).wait_for(state="visible", timeout=60_000)


def test_page_shows_robot_and_controls(page: Page):
    page.wait_for_function(VIEW_DRAWN, timeout=60_000)
    tab(page, "Push & obstacles")
    assert page.get_by_role("button", name="Push", exact=True).count() == 1
    for label in ("Force (N)", "Duration (s)"):
        assert page.get_by_label(label).count() == 1, label
    tab(page, "Drive")
    for label in ("Pause", "Reset", "Reset targets", "Play from home"):
        assert page.get_by_role("button", name=label, exact=True).count() == 1, label
    for label in ("Translational stiffness (N/m)", "Rotational stiffness (N m/rad)", "Damping ratio", "Speed"):
        assert page.get_by_label(label).count() == 1, label
    tab(page, "Plots")
    for title in ("Subtask torques", "Addends of eq. (21)", "Base velocity", "TCP position error"):
        page.get_by_text(title).first.wait_for(timeout=30_000)
    tab(page, "Drive")
    deadline = time.monotonic() + 90.0
    while True:  # the meshes arrive and software WebGL draws them: wait for the robot's blue
        shot = iio.imread(page.screenshot(), extension=".png")[..., :3].astype(int)
        view = shot[:, : int(0.6 * shot.shape[1])]  # left of the control panel
        blue = np.abs(view - ROBOT_BLUE).max(axis=2) < 45
        if view.std() > 10.0 and blue.sum() > 200 or time.monotonic() > deadline:
            break
        time.sleep(2.0)
    assert view.std() > 10.0, "the 3-D view is blank"
    assert blue.sum() > 200, f"the robot's blue covers only {blue.sum()} pixels"
    aluminium = np.abs(view - np.array([179, 184, 191])).max(axis=2) < 40
    assert aluminium.sum() > 500, "no aluminium-coloured links in view"


def test_push_button_deflects_right_tcp_and_it_recovers(page: Page, wire: WireClient):
    tab(page, "Push & obstacles", shows="Force (N)")
    for label, value in (("Force (N)", "60"), ("Duration (s)", "2")):
        page.get_by_label(label).fill(value, force=True)
        page.keyboard.press("Enter")
    t0, before = last_status(wire)
    since = len(wire.messages)
    page.get_by_role("button", name="Push", exact=True).click(force=True)
    # The TCP's error as the server reports it: a page drawing in software may skip the seconds of the push.
    (t, error), peak, settled, deadline = (t0, before), before, math.inf, time.monotonic() + 120.0
    while time.monotonic() < deadline:
        readings = wire.statuses(since)
        if readings:
            peak = max(peak, max(error for _, _, error in readings))
            t, error = readings[-1][1:]
            if peak > before + 15.0 and error < before + 5.0:
                settled = error
                break
        time.sleep(0.2)
    assert peak > before + 15.0, f"60 N on the right TCP moved it only {peak - before:.1f} mm"
    assert settled < before + 5.0, f"the right TCP did not come back (error {error:.1f} mm, before {before:.1f} mm)"
    assert t > t0


def last_status(wire: WireClient, timeout_s: float = 30.0) -> tuple[float, float]:
    """Simulated time (s) and right TCP error (mm) of the newest status line the server sent."""
    deadline = time.monotonic() + timeout_s
    while not wire.statuses():
        assert time.monotonic() < deadline, "the server sent no status line"
        time.sleep(0.1)
    return wire.statuses()[-1][1:]


def test_out_of_range_browser_input_is_refused_and_loop_runs(page: Page):
    tab(page, "Push & obstacles", shows="Force (N)")
    force = page.get_by_label("Force (N)")
    force.fill("5000", force=True)
    page.keyboard.press("Enter")
    page.get_by_role("button", name="Push", exact=True).click(force=True)
    page.get_by_text("force 5000 N exceeds 1000 N").first.wait_for(timeout=30_000)
    force.fill("40", force=True)
    page.keyboard.press("Enter")
    page.get_by_label("Duration (s)").fill("0.5", force=True)
    page.keyboard.press("Enter")
    tab(page, "Drive", shows="Translational stiffness (N/m)")
    stiffness = page.get_by_label("Translational stiffness (N/m)")
    stiffness.fill("-5", force=True)
    page.keyboard.press("Enter")
    stiffness.blur()  # a focused field keeps what was typed
    page.get_by_text("must be within [10, 5000], got -5").first.wait_for(timeout=30_000)
    deadline = time.monotonic() + 30.0
    while stiffness.input_value() != "500" and time.monotonic() < deadline:
        time.sleep(0.2)
    assert stiffness.input_value() == "500", "a refused stiffness must spring back to the one in force"
    t0, _ = read_status(page)
    time.sleep(2.0)
    assert read_status(page)[0] > t0, "the loop stopped after refusing input"


class WireClient:
    """A bare viser client on the websocket (what a browser sends, without the page's input checks)."""

    def __init__(self, port: int):
        self.ws = connect(f"ws://127.0.0.1:{port}", subprotocols=[f"viser-v{viser.__version__}"], max_size=None)
        self.messages: list[dict] = []
        self.arrived: list[float] = []  # time.monotonic() when each message came, in step with ``messages``
        self._zstd = zstandard.ZstdDecompressor()
        threading.Thread(target=self._receive, daemon=True).start()
        self.send(
            _messages.ViewerCameraMessage(
                (1.0, 0.0, 0.0, 0.0), (3.0, 0.0, 1.5), 1.0, 0.01, 100.0, 480, 640, (0.0, 0.0, 1.0), (0.0, 0.0, 1.0)
            )
        )

    def _receive(self) -> None:
        try:
            for raw in self.ws:
                size, compressed = int.from_bytes(raw[:8], "little"), int.from_bytes(raw[8:16], "little")
                window = msgspec.msgpack.decode(self._zstd.decompress(raw[16 : 16 + compressed], max_output_size=size))
                self.arrived.extend([time.monotonic()] * len(window["messages"]))
                self.messages.extend(window["messages"])
        except Exception:  # the connection closed
            return

    def send(self, message: _messages.Message) -> None:
        self.ws.send(msgspec.msgpack.encode(message.as_serializable_dict()))

    def statuses(self, since: int = 0) -> list[tuple[float, float, float]]:
        """(arrival, simulated time, right TCP error in mm) of every status line the server sent from the
        ``since``-th message on: what the page is told, when it is told, however late a busy page draws it."""
        out = []
        for arrived, m in zip(self.arrived[since:], self.messages[since:]):
            if m["type"] == "GuiUpdateMessage" and isinstance(m["updates"].get("_markdown"), str):
                match = STATUS.search(m["updates"]["_markdown"])
                if match:
                    out.append((arrived, float(match.group(1)), float(match.group(2))))
        return out

    def wait_for(self, predicate, timeout_s: float = 30.0, since: int = 0) -> dict:
        """The first message (from the ``since``-th on) that ``predicate`` accepts."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            for m in self.messages[since:]:
                if predicate(m):
                    return m
            time.sleep(0.05)
        raise AssertionError("no such message arrived")


def test_non_finite_browser_input_is_refused_and_loop_runs(served, page: Page):
    wire = WireClient(served[2])
    try:
        number = wire.wait_for(
            lambda m: m["type"] == "GuiNumberMessage" and m["props"]["label"] == "Translational stiffness (N/m)"
        )
        wire.send(_messages.GuiUpdateMessage(number["uuid"], {"value": math.nan}))
        note = wire.wait_for(lambda m: m["type"] == "NotificationShowMessage" and "finite" in m["props"]["body"])
        assert "translational_stiffness_n_per_m must be finite" in note["props"]["body"]
    finally:
        wire.ws.close()
    t0, _ = read_status(page)
    time.sleep(2.0)
    assert read_status(page)[0] > t0, "the loop stopped after a non-finite input"


def latest(wire: WireClient, kind: str, name: str) -> np.ndarray:
    """The newest position or orientation the server sent for a scene node."""
    found = [m for m in list(wire.messages) if m["type"] == kind and m["name"] == name]
    assert found, f"no {kind} for {name}"
    return np.array(found[-1]["position" if kind == "SetPositionMessage" else "wxyz"], dtype=float)


@pytest.fixture
def wire(served, page: Page):
    """A bare websocket client on the app, the simulation at home."""
    from_home(page)
    client = WireClient(served[2])
    yield client
    client.ws.close()


def gizmo_pose(wire: WireClient, name: str) -> tuple[np.ndarray, np.ndarray]:
    """The newest pose the server sent for the gizmo ``name`` (waiting for the first)."""
    wire.wait_for(lambda m: m["type"] == "SetPositionMessage" and m["name"] == name)
    return latest(wire, "SetPositionMessage", name), latest(wire, "SetOrientationMessage", name)


def drag(wire: WireClient, name: str, wxyz: np.ndarray, positions: list[np.ndarray]) -> None:
    """What a browser sends while a gizmo is dragged through ``positions``."""
    wire.send(_messages.TransformControlsDragStartMessage(name))
    for position in positions:
        wire.send(_messages.TransformControlsUpdateMessage(name, tuple(wxyz), tuple(position)))
        time.sleep(0.05)
    wire.send(_messages.TransformControlsDragEndMessage(name))


def test_dragging_the_right_gizmo_moves_the_tcp(page: Page, wire: WireClient):
    name = "/targets/right"
    start, wxyz = gizmo_pose(wire, name)
    target = start + np.array([0.0, 0.0, 0.1])
    drag(wire, name, wxyz, [start + f * (target - start) for f in np.linspace(0.1, 1.0, 10)])
    after_drag = len(wire.messages)
    # The status line and the scene are separate streams: a status from before the desired frame had moved
    # must not count, so only one at least 2 simulated seconds after the drag does.
    settled_from = read_status(page)[0] + 2.0
    deadline, desired = time.monotonic() + 90.0, start
    while time.monotonic() < deadline:
        desired = latest(wire, "SetPositionMessage", "/desired/right")
        t, error = read_status(page)
        if np.linalg.norm(desired - target) < 1e-3 and t >= settled_from and error < 5.0:
            break
        time.sleep(0.2)
    assert np.linalg.norm(desired - target) < 1e-3, f"the desired frame stopped {desired - target} from the target"
    assert read_status(page)[1] < 5.0, (
        "the right TCP did not follow its desired frame; status: " + page.get_by_text("right TCP error").inner_text()
    )
    moved_back = [
        m["position"]
        for m in wire.messages[after_drag:]  # the dragging client is sent no echo
        if m["type"] == "SetPositionMessage" and m["name"] == name and not np.allclose(m["position"], target, atol=1e-3)
    ]
    assert not moved_back, f"the server moved the gizmo off the target: {moved_back}"


def choose(page: Page, label: str, option: str) -> None:
    """Pick ``option`` in the dropdown ``label``."""
    page.get_by_label(label).click(force=True)
    page.get_by_role("option", name=option, exact=True).click(force=True)


def test_at_speed_one_quarter_simulated_time_runs_at_a_quarter_of_wall_time(page: Page, wire: WireClient):
    tab(page, "Drive", shows="Speed")
    choose(page, "Speed", "1/4")
    try:
        deadline = time.monotonic() + 30.0
        while "speed 0.25" not in page.get_by_text("right TCP error").inner_text() and time.monotonic() < deadline:
            time.sleep(0.2)
        assert "speed 0.25" in page.get_by_text("right TCP error").inner_text(), "the page does not show speed 1/4"
        # The slope of simulated time against the wall-clock time at which the server sent each status line, over
        # 10 s: a page drawing in software shows them later the busier it gets, which would bend the slope.
        since = len(wire.messages)
        time.sleep(10.0)
        readings = wire.statuses(since)
        assert len(readings) >= 10, f"the server sent {len(readings)} status lines in 10 s"
        wall, simulated, _ = zip(*readings)
        rate = statistics.linear_regression(wall, simulated).slope
        assert abs(rate - 0.25) <= 0.05, f"at speed 1/4 simulated time ran at {rate:.3f} of wall time"
    finally:
        choose(page, "Speed", "1")


def wait_for_time_change(page: Page, before: float, timeout_s: float = 30.0) -> float:
    """The simulated time the status line shows once it differs from ``before``."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        now = read_status(page)[0]
        if now != before:
            return now
        time.sleep(0.2)
    raise AssertionError(f"simulated time stayed at {before} s")


def test_single_steps_while_paused_advance_simulated_time_by_exactly_the_step(page: Page):
    tab(page, "Drive")
    page.get_by_role("button", name="Pause", exact=True).click(force=True, timeout=120_000)
    try:
        deadline = time.monotonic() + 30.0
        while not page.get_by_text("right TCP error").inner_text().startswith("paused") and time.monotonic() < deadline:
            time.sleep(0.2)
        time.sleep(1.0)  # the last status line of the running loop is gone
        t0 = read_status(page)[0]
        page.get_by_role("button", name="Step 10 ms", exact=True).click(force=True)
        t1 = wait_for_time_change(page, t0)
        assert t1 == pytest.approx(t0 + 0.010, abs=1e-9), f"a 10 ms step went from {t0} s to {t1} s"
        page.get_by_role("button", name="Step 1 ms", exact=True).click(force=True)
        t2 = wait_for_time_change(page, t1)
        assert t2 == pytest.approx(t1 + 0.001, abs=1e-9), f"a 1 ms step went from {t1} s to {t2} s"
        time.sleep(2.0)
        assert read_status(page)[0] == t2, "paused, the simulation must not move on by itself"
    finally:
        page.get_by_role("button", name="Resume", exact=True).click(force=True)


def test_one_click_on_plots_shows_the_subtask_and_base_charts_in_view(page: Page):
    page.set_viewport_size({"width": 1400, "height": 850})
    try:
        tab(page, "Drive")
        tab(page, "Plots")
        time.sleep(1.0)  # the tab's panel laid out
        for title in ("Subtask torques", "Base velocity commanded"):
            chart = page.locator(".uplot", has_text=title).first
            chart.wait_for(timeout=60_000)
            box = chart.bounding_box()
            assert box is not None, f"the chart {title!r} is not drawn"
            right, bottom = box["x"] + box["width"], box["y"] + box["height"]
            inside = box["x"] >= 0 and box["y"] >= 0 and right <= 1400 and bottom <= 850
            assert inside, f"the chart {title!r} at {box} is not inside the 1400 x 850 viewport"
        readout = page.get_by_text("eq. (21), 1e-3").first.bounding_box()
        assert readout is not None and readout["y"] + readout["height"] <= 850, "the readout is not in view"
        energy = page.locator(".uplot", has_text="Energy since the reset").first
        energy.scroll_into_view_if_needed(timeout=60_000)  # below the others: one scroll away
        box = energy.bounding_box()
        assert box is not None and box["height"] > 50, "the energy chart is not drawn"
        for term in ("storage", "injected_external", "dissipated", "null_space", "residual"):
            assert energy.get_by_text(term).count() > 0, f"the energy chart's legend lacks {term!r}"
    finally:
        page.set_viewport_size(VIEWPORT)
        tab(page, "Drive")


def gui_input(wire: WireClient, kind: str, label: str) -> dict:
    """The server's message that created the input ``label`` of type ``kind`` (e.g. GuiButtonMessage)."""
    return wire.wait_for(lambda m: m["type"] == kind and m["props"]["label"] == label)


def test_a_box_in_the_hands_way_shows_its_contacts(page: Page, wire: WireClient):
    try:
        # A box standing just in front of the right hand, taller than it: what the Obstacles panel places.
        name = "/targets/right"
        position, wxyz = gizmo_pose(wire, name)
        wire.send(
            _messages.GuiUpdateMessage(
                gui_input(wire, "GuiVector3Message", "Box size (m)")["uuid"], {"value": (0.3, 0.3, 1.3)}
            )
        )
        floor = (float(position[0]) + 0.28, float(position[1]))
        wire.send(
            _messages.GuiUpdateMessage(
                gui_input(wire, "GuiVector2Message", "Floor position (m)")["uuid"], {"value": floor}
            )
        )
        time.sleep(1.0)
        wire.send(
            _messages.GuiUpdateMessage(gui_input(wire, "GuiButtonMessage", "Add obstacle")["uuid"], {"value": True})
        )
        drag(wire, name, wxyz, [position + np.array([0.4, 0.0, 0.0])])  # into the box
        shown = wire.wait_for(
            lambda m: m["type"] == "SetSceneNodeVisibilityMessage" and m["name"] == "/contacts/points" and m["visible"],
            timeout_s=90.0,
        )
        assert shown
        deadline = time.monotonic() + 30.0
        while "touching an obstacle" not in page.get_by_text("right TCP error").inner_text():
            assert time.monotonic() < deadline, "the status line does not say the robot touches the box"
            time.sleep(0.2)
    finally:  # the next test finds no box (obstacles stay through a reset)
        wire.send(
            _messages.GuiUpdateMessage(gui_input(wire, "GuiDropdownMessage", "Placed")["uuid"], {"value": "box1"})
        )
        wire.send(
            _messages.GuiUpdateMessage(gui_input(wire, "GuiButtonMessage", "Remove obstacle")["uuid"], {"value": True})
        )
        time.sleep(1.0)
        from_home(page)


def test_switching_an_overlay_on_adds_it_to_the_scene(page: Page, wire: WireClient):
    label, name = "Manipulability (eq. 11)", "/overlays/manipulability/right"

    def shown(visible: bool, since: int) -> dict:
        return wire.wait_for(
            lambda m: m["type"] == "SetSceneNodeVisibilityMessage" and m["name"] == name and m["visible"] == visible,
            since=since,
        )

    tab(page, "Subtasks", shows=label)
    switch = page.get_by_label(label)
    before = len(wire.messages)
    switch.click(force=True)
    assert shown(True, before), "switched on, the manipulability labels were not added to the scene"
    switch.click(force=True)
    assert shown(False, before), "switched off again, the labels stayed"
