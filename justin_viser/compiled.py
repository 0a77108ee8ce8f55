"""The compiler of the per-cycle maths: numba's ``njit``, cached on disk, with a progress line while it compiles.

Every function of a control cycle's arithmetic is decorated with ``@kernel``: it is then that function,
compiled on its first call (and cached in ``__pycache__``, so only the first start of a checkout
compiles); ``f.py_func`` is its pure-Python form.  numba's numpy error model keeps numpy's semantics
(a division by zero gives inf or nan, which the controller's finiteness check catches) instead of
raising, and no fast-math flag reorders the arithmetic, so both forms agree to rounding.
"""

from __future__ import annotations

import sys
import time
from contextlib import contextmanager
from typing import Any, Callable, Iterator, TextIO, TypeVar

import numba
from numba.core import event

F = TypeVar("F", bound=Callable)

KERNELS: list[numba.core.registry.CPUDispatcher] = []


def kernel(function: F) -> F:
    """``function`` compiled by numba (nopython, cached on disk, numpy's error model)."""
    compiled = numba.njit(cache=True, nogil=True, error_model="numpy")(function)
    KERNELS.append(compiled)
    return compiled


class CompileProgress(event.Listener):
    """Prints one overwritten line per kernel numba compiles (nothing when everything comes from the cache)."""

    def __init__(self, stream: TextIO | None = None):
        self.stream = stream if stream is not None else sys.stderr
        self.compiled = 0  # compilations (a kernel called with two kinds of arrays compiles twice)
        self.kernels: set[Any] = set()
        self.start = time.perf_counter()
        self._said = False

    def on_start(self, ev: event.Event) -> None:
        dispatcher = ev.data["dispatcher"]
        if dispatcher not in KERNELS:  # numba's own helpers (np.linalg and the like) compile along with ours
            return
        if not self._said:
            self.stream.write("compiling the control cycle (first start only; cached afterwards)\n")
            self._said = True
        self.compiled += 1
        self.kernels.add(dispatcher)
        self.stream.write(
            f"\r  kernel {len(self.kernels)} of {len(KERNELS)}, {time.perf_counter() - self.start:5.1f} s: "
            f"{dispatcher.py_func.__name__:<32s}"
        )
        self.stream.flush()

    def on_end(self, ev: event.Event) -> None:
        """Nothing to do: the next start, or close, moves the line on."""

    def close(self) -> None:
        """End the progress line, if there was one."""
        if self._said:
            self.stream.write(
                f"\r  {len(self.kernels)} kernels compiled in {time.perf_counter() - self.start:.1f} s{'':40s}\n"
            )
            self.stream.flush()


@contextmanager
def compiling(stream: TextIO | None = None) -> Iterator[CompileProgress]:
    """Report every compilation of a kernel inside the ``with`` block on ``stream`` (default stderr)."""
    listener = CompileProgress(stream)
    with event.install_listener("numba:compile", listener):
        yield listener
    listener.close()
