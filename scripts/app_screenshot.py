"""Photograph the app for the README: ``python scripts/app_screenshot.py [--out docs/figures/app.png]``.

Starts ``app.py`` on a free port, opens it in Debian's Chromium (playwright, as the browser tests
do), plays the step scenario so the plots have something to show, opens the Plots tab and saves a
screenshot once the robot has moved.  Needs the test extras (``pip install -e ".[test]"``) and ``/usr/bin/chromium``.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

from playwright.sync_api import sync_playwright

from justin_viser.app.probes import CHROMIUM_ARGS, find_chromium, free_port

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "figures" / "app.png")
    parser.add_argument("--seconds", type=float, default=12.0, help="wall time the scenario plays before the shot")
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
            page.goto(address)
            page.get_by_text("right TCP error").wait_for(timeout=120_000)
            page.get_by_role("button", name="Play from home").click(force=True, timeout=120_000)
            time.sleep(args.seconds)
            page.get_by_role("tab", name="Plots").click(force=True, timeout=120_000)
            time.sleep(3.0)
            for close in page.locator(".mantine-Notification-closeButton").all():  # software-WebGL notices
                close.click(force=True)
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
