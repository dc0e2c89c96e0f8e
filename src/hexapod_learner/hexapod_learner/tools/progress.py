"""A tiny progress bar on stderr for the tools (no third-party dependency)."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class ProgressBar:
    """``label [#####.....] 42/100 suffix``, redrawn in place at most ten times a second."""

    def __init__(self, total: int, *, label: str = '', width: int = 30,
                 stream: TextIO | None = None, enabled: bool = True) -> None:
        """Prepare a bar for ``total`` items."""
        self.total = max(int(total), 1)
        self.label = label
        self.width = width
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.done = 0
        self._last = 0.0

    def update(self, done: int, suffix: str = '') -> None:
        """Show ``done`` items finished (always drawn at the end)."""
        self.done = done
        now = time.monotonic()
        if not self.enabled or (done < self.total and now - self._last < 0.1):
            return
        self._last = now
        filled = int(self.width * min(done, self.total) / self.total)
        bar = '#' * filled + '.' * (self.width - filled)
        self.stream.write(f'\r{self.label} [{bar}] {done}/{self.total} {suffix}'.rstrip() + ' ')
        self.stream.flush()

    def close(self) -> None:
        """End the bar's line."""
        if self.enabled:
            self.update(self.done)
            self.stream.write('\n')
            self.stream.flush()
