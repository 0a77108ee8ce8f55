"""What the browser may ask of the simulation: one small function per command, applied between two cycles.

Each takes the loop and the command's arguments and goes through ``Simulation``'s public, validated
API: unusable input raises ``ValueError`` before anything changes, and the loop shows the message to
the browser that sent it and runs on.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from .. import validation as check
from ..simulation import IMPEDANCE_LIMITS
from .pacer import SPEEDS
from .scenarios import named

SINGLE_STEPS_S = (0.001, 0.01)  # what the buttons beside "Resume" step by

if TYPE_CHECKING:
    from .runner import SimLoop


def tcp_target(loop: SimLoop, side: str, position: Any, wxyz: Any) -> None:
    loop.sim.set_tcp_target(side, position, wxyz)


def reset_targets(loop: SimLoop) -> None:
    loop.sim.reset_targets()


def push(loop: SimLoop, link: str, direction: Any, magnitude: Any, duration: Any) -> None:
    loop.sim.push(link, check.force(direction, magnitude), duration)


def drag(loop: SimLoop, key: Any, phase: str, link: str, grabbed: Any, pointer: Any) -> None:
    """A link dragged with the mouse: a spring from the grabbed point to the pointer while the drag lasts."""
    if phase == "end":
        loop.sim.release(key)
    elif phase == "start" or not loop.sim.holds(key):
        loop.sim.grab(key, link, grabbed, pointer)
    else:
        loop.sim.pull(key, pointer)


def _announce_obstacles(loop: SimLoop) -> None:
    placed = {n: (o.shape, o.size.tolist(), o.position.tolist()) for n, o in loop.sim.obstacles.items()}
    loop.outbox.put(("obstacles", None, placed))


def add_obstacle(loop: SimLoop, name: str, shape: str, size: Any, position: Any) -> None:
    loop.sim.add_obstacle(name, shape, size, position)
    _announce_obstacles(loop)


def move_obstacle(loop: SimLoop, name: str, position: Any) -> None:
    loop.sim.move_obstacle(name, position)


def remove_obstacle(loop: SimLoop, name: str) -> None:
    loop.sim.remove_obstacle(name)
    _announce_obstacles(loop)


def subtask(loop: SimLoop, name: str, enabled: Any) -> None:
    loop.sim.set_subtask_enabled(name, enabled)


def impedance(loop: SimLoop, field: str, value: Any) -> None:
    """One main-task parameter; accepted or refused, every browser is told what the controller runs with."""
    try:
        if not isinstance(field, str):
            raise ValueError(f"unknown impedance parameter {field!r}")
        loop.sim.set_impedance(**{field: value})
    finally:
        loop.outbox.put(("cartesian", None, impedance_values(loop)))


def impedance_values(loop: SimLoop) -> dict[str, float]:
    """The parameters the browser may change, as the controller has them."""
    params = loop.sim.impedance
    return {f: float(getattr(params, f)) for f in IMPEDANCE_LIMITS}


def torso_target(loop: SimLoop, position: Any, wxyz: Any) -> None:
    loop.sim.set_torso_target(position, wxyz)


def base_target(loop: SimLoop, x: Any, y: Any, theta: Any) -> None:
    loop.sim.set_base_target(x, y, theta)


def clear_base_target(loop: SimLoop) -> None:
    loop.sim.clear_base_target()


def pause(loop: SimLoop, paused: Any) -> None:
    loop.paused = bool(paused)
    loop.outbox.put(("paused", None, loop.paused))


def speed(loop: SimLoop, name: str) -> None:
    """Run at one of SPEEDS (e.g. "1/4": a quarter of real time)."""
    if name not in SPEEDS:
        raise ValueError(f"speed must be one of {list(SPEEDS)}, got {name!r}")
    loop.pacer.set_speed(SPEEDS[name], loop.sim.time)
    loop.outbox.put(("speed", None, name))


def single_step(loop: SimLoop, seconds: Any) -> None:
    """While paused: advance by exactly one of SINGLE_STEPS_S."""
    if not loop.paused:
        raise ValueError("pause the simulation first: single steps are taken while it is paused")
    if seconds not in SINGLE_STEPS_S:
        raise ValueError(f"a single step is one of {SINGLE_STEPS_S} s, got {seconds!r}")
    loop.sim.step(seconds)
    loop.publish(plot=True)


def reset(loop: SimLoop) -> None:
    loop.sim.reset()
    loop.after_reset()


def scenario(loop: SimLoop, name: str) -> None:
    """Play one of the paper's experiments from home."""
    script = named(name)  # an unknown name changes nothing
    reset(loop)
    loop.player.play(loop.sim, script)
    loop.outbox.put(("scenario", None, name))


def quit_loop(loop: SimLoop) -> None:
    loop.quit = True


HANDLERS: dict[str, Callable[..., None]] = {
    "tcp_target": tcp_target,
    "reset_targets": reset_targets,
    "push": push,
    "drag": drag,
    "add_obstacle": add_obstacle,
    "move_obstacle": move_obstacle,
    "remove_obstacle": remove_obstacle,
    "subtask": subtask,
    "cartesian": impedance,
    "torso_target": torso_target,
    "base_target": base_target,
    "clear_base_target": clear_base_target,
    "pause": pause,
    "speed": speed,
    "single_step": single_step,
    "reset": reset,
    "scenario": scenario,
    "quit": quit_loop,
}
