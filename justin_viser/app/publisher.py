"""The loop's side of the snapshot: one simulation instant, and a plot row, written for the viewers.

The plot ring's columns are time and every charted component of the channel table
(``justin_viser.channels``), in table order; ``plot_series`` tells the viewer which is which.
"""

from __future__ import annotations

import time

import numpy as np

from ..channels import plotted
from ..controller.subtasks.base import Level
from ..feedback import state_names
from ..robot import SIDES
from ..simulation import Simulation
from .pacer import Pacer
from .snapshot import MAX_ARROWS, MAX_CONTACTS, MAX_JOINTS, MAX_PAIRS, MAX_PLOT_CHANNELS, MAX_RAYS, STATUS, Snapshot

ARROW_M_PER_N = 0.005  # drawn force arrows: 40 N is 0.2 m long
CONTACT_M_PER_N = 0.01  # contact forces: 10 N is 0.1 m long
_FIELD = {name: k for k, name in enumerate(STATUS)}


def plot_series(sim: Simulation) -> list[tuple[str, str]]:
    """(chart key, legend label) of every plot column after time."""
    return [(c.chart, c.legend()[k]) for c, k in plotted(sim.channels)]


class Publisher:
    """Writes the snapshot from ``Simulation``'s public state."""

    def __init__(self, snapshot: Snapshot, sim: Simulation):
        self.snapshot = snapshot
        columns = sim.log.columns
        self.columns = [columns["time"].start] + [columns[c.name].start + k for c, k in plotted(sim.channels)]
        if len(self.columns) > MAX_PLOT_CHANNELS:
            raise ValueError(f"{len(self.columns)} plot columns exceed the snapshot's {MAX_PLOT_CHANNELS}")
        self.rows = 0
        self.states = {name: k for k, name in enumerate(state_names(sim.subtask_names))}

    def publish(self, sim: Simulation, pacer: Pacer, paused: bool, plot: bool) -> None:
        """Write the present instant; with ``plot``, also the newest log row's plotted columns."""
        xpos, xquat = sim.body_poses
        arrows = [(at - ARROW_M_PER_N * f, at) for at, f in sim.pushes]  # a push ends at its point
        arrows += [(at, at + ARROW_M_PER_N * f) for at, f in sim.springs.values()]  # a spring starts at it
        rays, points = sim.camera_rays[:MAX_RAYS], sim.obstacle_points[:MAX_RAYS]
        contacts = [(at, at + CONTACT_M_PER_N * f) for at, f in sim.contacts[:MAX_CONTACTS]]
        row = sim.log.last_row()[self.columns] if plot and len(sim.log) else None
        pairs, icr = sim.collision_pairs[:MAX_PAIRS], sim.icr
        joints = [(j.position, j.lower, j.upper) for j in sim.joint_ranges[:MAX_JOINTS]]
        manipulability = list(sim.manipulability.values())
        with self.snapshot.writing() as v:
            st = v["status"]
            st[_FIELD["time"]] = sim.time
            for name, value in (pacer.stats | pacer.totals).items():
                st[_FIELD[name]] = value
            st[_FIELD["paused"]] = float(paused)
            st[_FIELD["speed"]] = pacer.speed
            st[_FIELD["loop_cpu_s"]] = time.thread_time()
            v["xpos"][:], v["xquat"][:] = xpos, xquat
            for k, side in enumerate(SIDES):
                for j, frames in enumerate((sim.tcp_pose, sim.tcp_target, sim.tcp_desired)):
                    v["tcp"][k, j, :3], v["tcp"][k, j, 3:] = frames[side]
                v["tcp_error"][k] = sim.tcp_error[side]
                v["tcp_state"][k] = self.states[sim.tcp_state(side)]
            v["base_pose"][:] = sim.base_pose
            if sim.last_command is not None:
                v["readout"][:3], v["readout"][3:] = sim.last_command.addends, sim.base_velocity
            arrows = arrows[:MAX_ARROWS]
            v["arrows"][: len(arrows)] = np.array(arrows).reshape(-1, 2, 3)
            st[_FIELD["arrows"]] = len(arrows)
            v["contacts"][: len(contacts)] = np.array(contacts).reshape(-1, 2, 3)
            st[_FIELD["contacts"]] = len(contacts)
            v["rays"][: len(rays)] = rays
            v["points"][: len(points)] = points
            st[_FIELD["rays"]], st[_FIELD["points"]] = len(rays), len(points)
            for k, pair in enumerate(pairs):
                v["pairs"][k], v["pair_force"][k] = pair.points, (pair.force_n, float(pair.level is Level.TOP))
            st[_FIELD["pairs"]] = len(pairs)
            v["icr"][:] = (0.0, 0.0, 0.0) if icr is None else (icr[0], icr[1], 1.0)
            v["steering"][:] = sim.steering_axes
            v["joints"][: len(joints)] = joints
            v["manipulability"][:] = manipulability
            ring = v["plot"]
            if row is not None:
                ring[self.rows % len(ring), : len(row)] = row
                self.rows += 1
            st[_FIELD["plot_rows"]] = min(self.rows, len(ring))
            st[_FIELD["plot_head"]] = self.rows % len(ring)
            st[_FIELD["writes"]] += 1.0
