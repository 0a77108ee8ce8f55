"""What the app's benchmark and browser tests measure outside the loop: Chromium, and the scene on the wire."""

from __future__ import annotations

import multiprocessing
import os
import shutil
import socket
import time
from collections import Counter

import msgspec
import viser
import zstandard
from websockets.sync.client import connect

from .pacer import prioritize
from .viewer import VIEWER_NICE

CHROMIUM_VARIABLE = "JUSTIN_VISER_CHROMIUM"  # names the browser executable, if set
CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome")  # looked for on the PATH, in this order


def find_chromium() -> str:
    """The Chromium to drive: the executable $JUSTIN_VISER_CHROMIUM names, else the first of CHROMIUM_NAMES on
    the PATH; LookupError says what was looked for."""
    named = os.environ.get(CHROMIUM_VARIABLE)
    if named:
        found = shutil.which(named)
        if found is None:
            raise LookupError(f"${CHROMIUM_VARIABLE} names {named!r}, which is not an executable")
        return found
    for name in CHROMIUM_NAMES:
        found = shutil.which(name)
        if found is not None:
            return found
    raise LookupError(
        f"no Chromium: none of {', '.join(CHROMIUM_NAMES)} is on the PATH and ${CHROMIUM_VARIABLE} is not set "
        "(Debian/Ubuntu: apt-get install chromium)"
    )


CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
VIEWPORT = {"width": 960, "height": 600}
SETTLE_S = 4.0  # pages load the meshes, the scenario starts
# The page has several canvases (the plots' too, some still 0 x 0): wait for one the size of a 3-D view.
VIEW_DRAWN = "() => [...document.querySelectorAll('canvas')].some(c => c.width >= 200 && c.height >= 200)"
# What the scene rate does not tell: how many frames the page's 3-D view actually draws.  three.js clears the
# WebGL canvas once per frame it renders (the view is the page's only WebGL canvas); a browser without a GPU
# draws far fewer frames than it is sent.
COUNT_FRAMES = """(() => {
  window.__viewFrames = 0;
  for (const P of [WebGLRenderingContext.prototype, WebGL2RenderingContext.prototype]) {
    const clear = P.clear;
    P.clear = function (...args) { window.__viewFrames++; return clear.apply(this, args); };
  }
})()"""
FRAMES_DRAWN = "() => window.__viewFrames"


POSE_MESSAGES = ("SetPositionMessage", "SetOrientationMessage")  # a link that moves gets one or both per frame


def free_port() -> int:
    """A TCP port nobody listens on now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def count_scene_frames(orders: multiprocessing.Queue, out: multiprocessing.Queue) -> None:
    """A websocket client in a process of its own: how often per second the most often moved link moves
    (or turns).

    Started before the app (its imports take seconds), it says when it is ready on ``out``; ``orders`` then
    brings (port, start, stop) in wall-clock time.
    """
    prioritize(VIEWER_NICE)  # measure what is sent, not how this process is scheduled
    out.put("ready")
    port, start, stop = orders.get()
    zstd = zstandard.ZstdDecompressor()
    moves: Counter[str] = Counter()
    with connect(
        f"ws://127.0.0.1:{port}", subprotocols=[f"viser-v{viser.__version__}"], max_size=None, open_timeout=30
    ) as ws:
        while time.time() < stop:
            try:
                raw = ws.recv(timeout=max(0.01, stop - time.time()))
            except TimeoutError:
                break
            if time.time() < start or not isinstance(raw, bytes):
                continue
            size = int.from_bytes(raw[:8], "little")
            compressed = int.from_bytes(raw[8:16], "little")
            window = msgspec.msgpack.decode(zstd.decompress(raw[16 : 16 + compressed], max_output_size=size))
            moves.update(
                (m["type"], m["name"])
                for m in window["messages"]
                if m.get("type") in POSE_MESSAGES and str(m.get("name", "")).startswith("/robot/")
            )
    frames = max(moves.values(), default=0)
    out.put(frames / (stop - start))


def chromium_cpu_s() -> float:
    """CPU seconds used so far by every running Chromium process (user + system, from /proc)."""
    total, tick = 0.0, os.sysconf("SC_CLK_TCK")
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/stat") as f:
                stat = f.read()
        except OSError:  # ended meanwhile
            continue
        name, fields = stat[stat.index("(") + 1 : stat.rindex(")")], stat[stat.rindex(")") + 2 :].split()
        if name.startswith("chrom"):
            total += (int(fields[11]) + int(fields[12])) / tick  # utime, stime
    return total
