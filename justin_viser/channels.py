"""Every recorded series, declared once: ``Simulation.log``, the app's plot ring and its charts derive from it.

A series is a ``Channel`` (name, width, unit, what it is); one with a ``chart`` is also drawn there, one
line per component.  To plot a logged series, give its channel a chart; to log a new one, add its channel
here and write its value in ``Simulation``'s ``record_row`` (docs/architecture.md, "Channels").
"""

from __future__ import annotations

from dataclasses import dataclass

from .controller.whole_body import ADDENDS
from .energy import ENERGY
from .robot import SIDES

TWIST = ("vx", "vy", "vtheta")
POSE = ("x", "y", "z", "rx", "ry", "rz")


@dataclass(frozen=True)
class Chart:
    """One live chart of the app: its title, its y axis, and the factor from stored to drawn values."""

    title: str
    axis: str
    scale: float = 1.0


CHARTS = {  # in the order the app shows them
    "subtasks": Chart("Subtask torques: 1e-3 τᵀτ in (N m)², footnote 4", "1e-3 τᵀτ"),
    "base": Chart("Base velocity commanded by eq. (2)", "m/s, rad/s"),
    "addends": Chart("Addends of eq. (21): 1e-3 τᵀτ in (N m)²", "1e-3 τᵀτ"),
    "error": Chart("TCP position error |p - p_d|", "mm", 1e3),
    "energy": Chart("Energy since the reset (J): storage S, what the ports put in and took out", "J"),
}
ENERGY_LABELS = {  # what each term of the balance S - S_0 = external + targets + null space - dissipated + residual is
    "storage": "S: kinetic energy in eq. (25)'s M, springs of eq. (4), subtask potentials",
    "injected_external": "work of the pushes and mouse springs on the robot",
    "injected_targets": "put into the springs by the moving desired frames and the user's changes",
    "dissipated": "taken out by the damping of eqs. (6), (2), (9), (17), (20)",
    "null_space": "exchanged through the projection of eq. (24), N(J) tau_null - tau_null",
    "residual": "what the plant did beyond the controller's model (Assumptions 1-3)",
}


@dataclass(frozen=True)
class Channel:
    """One recorded series: ``size`` floats per cycle in ``unit``; drawn in ``chart`` (a key of CHARTS), if any, one
    line per component.  ``components`` names a wide channel's components (x, y, z), or gives a one-wide channel
    its short name in a chart's legend."""

    name: str
    size: int
    unit: str
    label: str
    chart: str | None = None
    components: tuple[str, ...] = ()

    def legend(self) -> tuple[str, ...]:
        """The chart's label of each component."""
        return self.components or self.columns()

    def columns(self) -> tuple[str, ...]:
        """A table's header of each component: the name, or name_x, name_y, ... for a wide channel."""
        if self.size == 1:
            return (self.name,)
        return tuple(f"{self.name}_{c}" for c in (self.components or map(str, range(self.size))))


def channels(subtask_names: list[str]) -> tuple[Channel, ...]:
    """The log's channels for a controller with these subtasks, in the order of the log's columns."""
    out = [
        Channel("time", 1, "s", "simulated time"),
        Channel("base_pose", 3, "m, m, rad", "X_odo: the base's (x, y, theta) in the world", None, ("x", "y", "theta")),
        Channel("base_velocity", 3, "m/s, m/s, rad/s", "v^d of eq. (2), base frame", "base", TWIST),
        Channel("base_velocity_measured", 3, "m/s, m/s, rad/s", "the base's measured twist, base frame", None, TWIST),
    ]
    for side in SIDES:
        out += [
            Channel(f"tcp_position_{side}", 3, "m", f"{side} TCP position, world", None, POSE[:3]),
            Channel(f"tcp_desired_{side}", 3, "m", f"{side} TCP desired position (eq. 4), world", None, POSE[:3]),
            Channel(
                f"tcp_error_{side}", 6, "m, rad", f"{side} TCP x - x_d of eq. (5): position, sin(phi) axis", None, POSE
            ),
            Channel(f"tcp_distance_{side}", 1, "m", f"{side} TCP |p - p_d|", "error", (side,)),
        ]
    out += [
        Channel(f"addend_{k}", 1, "(N m)^2", f"1e-3 tau^T tau of eq. (21)'s addend {k}", "addends", (k,))
        for k in ADDENDS
    ]
    out += [
        Channel(f"subtask_{n}", 1, "(N m)^2", f"1e-3 tau^T tau of the subtask {n}", "subtasks", (n,))
        for n in subtask_names
    ]
    out += [Channel(f"energy_{k}", 1, "J", ENERGY_LABELS[k], "energy", (k,)) for k in ENERGY]
    return tuple(out)


def plotted(table: tuple[Channel, ...]) -> list[tuple[Channel, int]]:
    """Every drawn component: (its channel, its index within the channel), in table order."""
    return [(c, k) for c in table if c.chart is not None for k in range(c.size)]
