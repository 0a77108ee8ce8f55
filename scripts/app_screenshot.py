"""Photograph the app: ``python scripts/app_screenshot.py [--out F] [--scenario step] [--tab Plots] [--show TEXT]``.

Starts ``app.py`` on a free port, opens it in the user's Chromium (playwright, as the browser tests
do), plays a scenario so the plots and overlays have something to show, opens a tab (scrolled to the
element showing ``--show``, with the switches ``--switch`` flipped) and saves a screenshot once the robot
has moved.  Needs the test extras (``pip install -e ".[test]"``) and a Chromium.  The figures in docs/:

    --out docs/figures/overlays.png --scenario subtasks --tab Subtasks --seconds 14
    --out docs/figures/overlay_icr.png --scenario subtasks --tab Subtasks --seconds 3
    --out docs/figures/overlay_end_stops.png --scenario trajectory --tab Plots --show "End stops" --seconds 6
    --out docs/figures/energy.png --scenario push --tab Plots --show "Energy since" --seconds 7 --pause 30 --dpr 0.5
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

from playwright.sync_api import Page, sync_playwright
from playwright.sync_api import TimeoutError as PlaywrightTimeout

from justin_viser.app.probes import CHROMIUM_ARGS, find_chromium, free_port

ROOT = Path(__file__).resolve().parents[1]


def choose(page: Page, label: str, option: str, attempts: int = 5) -> None:
    """Pick ``option`` in the dropdown ``label``; a busy page may close the list before the click lands: retry."""
    for _ in range(attempts):
        page.get_by_label(label).click(force=True, timeout=120_000)
        try:
            page.get_by_role("option", name=option, exact=True).click(force=True, timeout=20_000)
        except PlaywrightTimeout:
            continue
        if page.get_by_label(label).input_value(timeout=20_000) == option:
            return
    raise SystemExit(f"could not choose {option!r} in {label!r}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "figures" / "app.png")
    parser.add_argument("--seconds", type=float, default=12.0, help="wall time the scenario plays before the shot")
    parser.add_argument("--scenario", default="step", help="the experiment to play (the Drive tab's list)")
    parser.add_argument("--tab", default="Plots", help="the tab open in the shot")
    parser.add_argument("--show", help="scroll the tab to the element with this text")
    parser.add_argument("--switch", action="append", default=[], help="flip the checkbox with this label (repeat)")
    parser.add_argument(
        "--pause",
        type=float,
        default=0.0,
        help="pause the simulation, then wait this long: a page drawing in software "
        "lags behind the loop, paused it catches up",
    )
    parser.add_argument(
        "--dpr",
        type=float,
        help="draw the 3-D view at this pixel ratio (viser's fixedDpr; 0.5 keeps a page that "
        "draws in software responsive, the view blurred)",
    )
    args = parser.parse_args()
    command = [sys.executable, "app.py", "--port", str(free_port())]
    app = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        for line in app.stdout:
            if line.startswith("Justin is at "):
                address = line.split()[-1]
                break
        else:
            raise SystemExit("app.py ended without printing its address")
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=find_chromium(), args=CHROMIUM_ARGS)
            page = browser.new_page(viewport={"width": 1400, "height": 850})
            page.goto(address if args.dpr is None else f"{address}?fixedDpr={args.dpr}")
            page.get_by_text("right TCP error").wait_for(timeout=120_000)
            if args.scenario != "step":
                choose(page, "Experiment", args.scenario)
                time.sleep(5.0)  # a busy page takes a while to settle after the list closes: the click must land
            page.get_by_role("button", name="Play from home").click(force=True, timeout=120_000)
            time.sleep(args.seconds)
            if args.pause:
                page.get_by_role("button", name="Pause", exact=True).click(force=True, timeout=120_000)
                time.sleep(args.pause)
            page.get_by_role("tab", name=args.tab).click(force=True, timeout=120_000)
            for label in args.switch:
                page.get_by_label(label).click(force=True, timeout=120_000)
            if args.show:
                page.get_by_text(args.show).first.scroll_into_view_if_needed(timeout=120_000)
            time.sleep(3.0)
            for close in page.locator(".mantine-Notification-closeButton").all():  # notices, e.g. software WebGL's
                try:
                    close.click(force=True, timeout=5_000)
                except PlaywrightTimeout:  # it closed by itself
                    pass
            time.sleep(2.0)
            args.out.parent.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=str(args.out))
            browser.close()
        print(f"wrote {args.out}")
    finally:
        app.terminate()
        app.wait(20)


if __name__ == "__main__":
    main()
