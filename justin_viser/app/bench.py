"""Benchmark of the browser app: ``python -m justin_viser.app.bench [--seconds S] [--scenario NAME]``.

First the loop alone (no viewer), then the simulation in its own process and in a thread beside
the viewer, with 0, 1 and 4 headless Chromium pages connected, while a scenario (default: the
trajectory, which moves every link) runs: the real-time factor and the share of late cycles of
the 1 kHz loop, the scene update rate one websocket client receives (how often the most often
moved link moves), the frames the first page's 3-D view drew, the loop's mean cycle time (a slower
cycle, not lost CPU time, when a busy neighbour shares the core), and the CPU shares of the viewer (the
server, its frame loop and websockets) and of the Chromium processes.
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import queue
import time

from ..bench import speed_probe
from ..robot import load
from .pacer import REALTIME_SWITCH, single_threaded_blas
from .probes import (
    CHROMIUM_ARGS,
    COUNT_FRAMES,
    FRAMES_DRAWN,
    SETTLE_S,
    VIEW_DRAWN,
    VIEWPORT,
    chromium_cpu_s,
    count_scene_frames,
    find_chromium,
    free_port,
)
from .scenarios import SCENARIOS
from .snapshot import status
from .viewer import App
from .worker import SimulationHost


def _loop_figures(s0: dict[str, float], s1: dict[str, float], dt: float, wall: float) -> dict[str, float]:
    """Real-time factor, late share and mean cycle time of the loop between two status reads."""
    cycles = s1["cycles"] - s0["cycles"]
    return {
        "real_time_factor": cycles * dt / wall,
        "late_share": (s1["late_cycles"] - s0["late_cycles"]) / max(cycles, 1.0),
        "cycle_us": 1e6 * (s1["busy_s"] - s0["busy_s"]) / max(cycles, 1.0),
    }


def measure_headless(n_bodies: int, seconds: float, scenario: str) -> dict[str, float]:
    """The same loop and scenario with no viewer at all: what the simulation manages on its own."""
    host = SimulationHost(n_bodies, "process")
    try:
        info = host.wait_ready()
        if scenario != "rest":
            host.send("scenario", scenario)
        time.sleep(SETTLE_S)
        s0, t0 = status(host.read(("status",))), time.perf_counter()
        time.sleep(seconds)
        s1, t1 = status(host.read(("status",))), time.perf_counter()
    finally:
        host.close()
    return {
        **_loop_figures(s0, s1, info["dt"], t1 - t0),
        "scene_hz": 0.0,
        "drawn_fps": 0.0,
        "viewer_cpu_share": 0.0,
        "browser_cpu_share": 0.0,
        "scheduling": info["scheduling"],
    }


def measure(mode: str, browsers: int, seconds: float, scenario: str) -> dict[str, float]:
    """One run: the app with ``browsers`` pages open, measured over ``seconds`` of ``scenario`` (or at rest)."""
    from playwright.sync_api import sync_playwright

    ctx = multiprocessing.get_context("spawn")
    orders: multiprocessing.Queue = ctx.Queue()
    rate: multiprocessing.Queue = ctx.Queue()
    counter = ctx.Process(target=count_scene_frames, args=(orders, rate), daemon=True)  # never outlives a failed run
    counter.start()
    if rate.get(timeout=300) != "ready":
        raise RuntimeError("the websocket counter did not start")
    app = App("127.0.0.1", free_port(), mode)
    app.start()
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=find_chromium(), args=CHROMIUM_ARGS)
            pages = [browser.new_page(viewport=VIEWPORT) for _ in range(browsers)]
            for page in pages:  # one after the other: loading pages do not compete
                page.add_init_script(COUNT_FRAMES)
                page.goto(app.address, timeout=120_000)
                page.wait_for_function(VIEW_DRAWN, timeout=120_000)
            if scenario != "rest":
                app.worker.send("scenario", scenario)
            start = time.time() + SETTLE_S
            orders.put((app.server.get_port(), start, start + seconds))
            time.sleep(max(0.0, start - time.time()))
            drawn0 = pages[0].evaluate(FRAMES_DRAWN) if pages else 0
            s0, t0, cpu0, web0 = status(app.worker.read(("status",))), time.perf_counter(), os.times(), chromium_cpu_s()
            time.sleep(seconds)
            s1, t1, cpu1, web1 = status(app.worker.read(("status",))), time.perf_counter(), os.times(), chromium_cpu_s()
            drawn1 = pages[0].evaluate(FRAMES_DRAWN) if pages else 0
            counter.join(seconds + 30)
            browser.close()
    finally:
        app.close()
    wall = t1 - t0
    cpu = (cpu1.user - cpu0.user) + (cpu1.system - cpu0.system)
    if mode == "thread":  # the loop's own thread is not the viewer's
        cpu -= s1["loop_cpu_s"] - s0["loop_cpu_s"]
    return {
        **_loop_figures(s0, s1, app.info["dt"], wall),
        "scene_hz": rate.get(timeout=30),
        "drawn_fps": (drawn1 - drawn0) / wall,
        "viewer_cpu_share": cpu / wall,
        "browser_cpu_share": (web1 - web0) / wall,
        "scheduling": app.info["scheduling"],
    }


def _run(mode: str, browsers: int, seconds: float, scenario: str, out: multiprocessing.Queue) -> None:
    """One measurement in a fresh process (one BLAS thread, like the simulation worker's)."""
    n_bodies = load().mj_model.nbody
    out.put(
        measure_headless(n_bodies, seconds, scenario)
        if mode == "headless"
        else measure(mode, browsers, seconds, scenario)
    )


def _result(
    run: multiprocessing.process.BaseProcess, results: multiprocessing.Queue, timeout_s: float = 600.0
) -> dict[str, float] | None:
    """The run's measurement, or None once it has ended (or overrun) without one."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            r = results.get(timeout=2.0)
        except queue.Empty:
            if not run.is_alive():
                break
            continue
        run.join(60)
        return r
    run.terminate()
    run.join(10)
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=5.0, help="measured seconds per run (default 5)")
    parser.add_argument("--modes", nargs="+", default=["process", "thread"], choices=("process", "thread"))
    parser.add_argument("--browsers", nargs="+", type=int, default=[0, 1, 4])
    parser.add_argument(
        "--repeat",
        type=int,
        default=1,
        help="measure each configuration this many times, one after the other (the host's speed drifts)",
    )
    parser.add_argument(
        "--no-realtime",
        action="store_true",
        help=f"keep the simulation loop off SCHED_FIFO (sets {REALTIME_SWITCH}=0 for the runs)",
    )
    parser.add_argument(
        "--scenario",
        default="trajectory",
        choices=(*SCENARIOS, "rest"),
        help="what the robot does meanwhile (default: the trajectory, which moves every link)",
    )
    args = parser.parse_args()
    if args.no_realtime:
        os.environ[REALTIME_SWITCH] = "0"  # the spawned runs inherit it
    load1, load5, _ = os.getloadavg()  # other jobs on the machine take their share too: say how busy it was
    print(
        f"justin-viser app benchmark: {os.cpu_count()} CPUs (load average {load1:.1f}, {load5:.1f}), "
        f"{args.seconds:g} s per run, scenario: {args.scenario}; speed probe {speed_probe():.3f} s "
        f"(pure-Python loop, lower is faster)"
    )
    print(
        f"{'simulation':<11}{'browsers':>9}{'real-time factor':>18}{'late cycles':>13}{'cycle (us)':>12}"
        f"{'scene (Hz)':>12}{'drawn (fps)':>13}{'viewer CPU':>12}{'browser CPU':>13}{'probe (s)':>11}  loop scheduling"
    )
    runs = ([("headless", 0)] + [(mode, n) for mode in args.modes for n in args.browsers]) * max(1, args.repeat)
    ctx = multiprocessing.get_context("spawn")
    for mode, n in runs:
        results: multiprocessing.Queue = ctx.Queue()
        with single_threaded_blas():  # a thread-mode loop shares its process's BLAS: make it the worker's
            run = ctx.Process(target=_run, args=(mode, n, args.seconds, args.scenario, results))
            run.start()
        r = _result(run, results)
        if r is None:
            print(f"{mode:<11}{n:>9}  failed: the run ended without a result (its error is above)", flush=True)
            continue
        print(
            f"{mode:<11}{n:>9}{r['real_time_factor']:>18.3f}{100 * r['late_share']:>12.1f}%{r['cycle_us']:>12.0f}"
            f"{r['scene_hz']:>12.1f}{r['drawn_fps']:>13.1f}"
            f"{100 * r['viewer_cpu_share']:>11.1f}%{100 * r['browser_cpu_share']:>12.1f}%"
            f"{speed_probe():>11.3f}  {r['scheduling']}",
            flush=True,
        )  # the probe right after the run


if __name__ == "__main__":
    main()
