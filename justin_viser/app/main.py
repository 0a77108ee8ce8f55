"""``justin-viser [--host HOST] [--port PORT]``: Rollin' Justin in the browser, under whole-body impedance control.

``python app.py`` in a checkout does the same.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading

from .network import loopback, network_warning
from .viewer import App


def main() -> None:
    """Start the simulation and the viser server, print the bound address, serve until interrupted."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0].split(": ", 1)[1])
    parser.add_argument(
        "--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1: this machine only)"
    )
    parser.add_argument(
        "--port", type=int, default=8080, help="port to try first (default 8080; viser takes the next free one)"
    )
    parser.add_argument(
        "--mode",
        choices=("process", "thread"),
        default="process",
        help="run the simulation in its own process (default) or in a thread beside the viewer",
    )
    args = parser.parse_args()
    if not loopback(args.host):
        print(network_warning(args.host), file=sys.stderr, flush=True)
    app = App(args.host, args.port, args.mode)
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    app.start()
    print(f"Simulation loop: {app.info['scheduling']}", flush=True)
    print(f"Justin is at {app.address}", flush=True)
    try:
        stop.wait()
    except KeyboardInterrupt:
        pass
    finally:
        app.close()


if __name__ == "__main__":
    main()
