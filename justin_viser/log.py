"""A fixed-size, rolling record of named time series, cheap to append to at 1 kHz."""

from __future__ import annotations

import numpy as np


class RollingLog:
    """Rows of named channels (each a few floats wide) in one preallocated ring buffer."""

    def __init__(self, channels: dict[str, int], capacity: int):
        self.capacity = capacity
        self.columns: dict[str, slice] = {}
        start = 0
        for name, width in channels.items():
            self.columns[name] = slice(start, start + width)
            start += width
        self._rows = np.full((capacity, start), np.nan)
        self._count = 0

    def __len__(self) -> int:
        return min(self._count, self.capacity)

    def __contains__(self, name: str) -> bool:
        return name in self.columns

    def append(self, row: np.ndarray) -> None:
        """Store one row: every channel's values, in the order the channels were declared."""
        self._rows[self._count % self.capacity] = row
        self._count += 1

    def next_row(self) -> np.ndarray:
        """The row to fill next, counted as stored (a view: write every channel into it, in declaration order)."""
        row = self._rows[self._count % self.capacity]
        self._count += 1
        return row

    def clear(self) -> None:
        """Drop every row."""
        self._count = 0

    def __getitem__(self, name: str) -> np.ndarray:
        """The channel's rows, oldest first (n x width, or n for one-wide channels)."""
        n = len(self)
        start = self._count % self.capacity if self._count > self.capacity else 0
        order = (np.arange(n) + start) % self.capacity
        out = self._rows[order, self.columns[name]]
        return out[:, 0] if out.shape[1] == 1 else out

    def last_row(self) -> np.ndarray:
        """The newest row, every channel (read it with ``columns``)."""
        if not len(self):
            raise IndexError("the log is empty")
        return self._rows[(self._count - 1) % self.capacity].copy()

    def last(self, name: str) -> np.ndarray | float:
        """The newest value of a channel."""
        if not len(self):
            raise IndexError("the log is empty")
        out = self._rows[(self._count - 1) % self.capacity, self.columns[name]]
        return float(out[0]) if out.size == 1 else out.copy()
