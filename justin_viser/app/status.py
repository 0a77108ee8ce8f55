"""The lines above the tabs, in view from every tab: the loop's state and speed, a compact readout, the address."""

from __future__ import annotations

import numpy as np
import viser

from .network import loopback
from .pacer import KEEPING_UP


def state_text(status: dict[str, float]) -> tuple[str, str]:
    """Paused, or running at which share of real time; and on a line of its own whether that keeps up with the speed
    asked for, and contacts (two lines always, so that the panel below does not jump as the state changes)."""
    rtf, speed = status["real_time_factor"], status["speed"]
    touching = f"touching an obstacle at {status['contacts']:.0f} points" if status["contacts"] else ""
    if status["paused"]:
        state, detail = "paused", "step 1 ms or 10 ms in the Drive tab"
    elif rtf == 0.0:
        state, detail = "starting", ""
    elif rtf < KEEPING_UP * speed:
        state, detail = f"running at {rtf:.2f}x real time", "(the computer cannot keep up)"
    else:
        state, detail = f"running at {rtf:.2f}x real time", "keeping up" if speed == 1.0 else f"(speed {speed:g})"
    return state, "; ".join(part for part in (detail, touching) if part) or " "


def status_text(
    status: dict[str, float], errors_mm: tuple[float, float], states: tuple[str, str], view_hz: float
) -> str:
    """The status lines: state and speed; simulated time, cycle time, late cycles, view rate; per TCP its error and
    state (justin_viser.feedback), one line each."""
    (right, left), (right_state, left_state) = errors_mm, states
    state, detail = state_text(status)
    return (
        f"**{state}**  \n{detail}  \n"
        f"t = {status['time']:.3f} s · cycle {status['cycle_us']:.0f} µs · late {100 * status['late_share']:.1f} % · "
        f"view {view_hz:.0f} Hz  \n"
        f"right TCP error: {right:.1f} mm, {right_state}  \n"
        f"left TCP error: {left:.1f} mm, {left_state}"
    )


def readout_text(readout: np.ndarray) -> str:
    """Eq. (21)'s three addends (footnote-4 norms) and the commanded base speed, from the snapshot's readout."""
    cart, top, null, vx, vy, w = readout.tolist()
    return (
        f"eq. (21), 1e-3 τᵀτ: cart {cart:.2f} · top {top:.2f} · null {null:.2f}  \n"
        f"base: {np.hypot(vx, vy):.2f} m/s, {w:+.2f} rad/s"
    )


def served_text(address: str) -> str:
    """Where the page is served, and who can reach it."""
    host = address.split("//", 1)[-1].rsplit(":", 1)[0]
    if loopback(host):
        return f"Served at {address}: this machine only."
    return f"Served at {address}: **anyone who can reach this address can drive the robot.**"


class StatusLine:
    """The status line, the readout and the address."""

    def __init__(self, server: viser.ViserServer, address: str, tcp_states: list[str]):
        gui = server.gui
        self.tcp_states = tcp_states  # the names of the snapshot's state indices
        self.status = gui.add_markdown("starting")
        self.readout = gui.add_markdown("")
        gui.add_markdown(served_text(address))

    def show(self, snap: dict[str, np.ndarray], status: dict[str, float], view_hz: float) -> None:
        """Refresh from a snapshot: its status, TCP errors and states, readout."""
        errors = tuple(1e3 * float(np.linalg.norm(snap["tcp_error"][k, :3])) for k in (0, 1))
        states = tuple(self.tcp_states[int(k)] for k in snap["tcp_state"])
        self.status.content = status_text(status, errors, states, view_hz)
        readout = snap["readout"]
        self.readout.content = readout_text(readout)
