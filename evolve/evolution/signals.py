"""Graceful stop on SIGINT / SIGTERM.

Inside :class:`StopOnSignal` the first SIGINT or SIGTERM only records the signal: the
controller finishes the current passage, writes a checkpoint and exits with
``128 + signal`` (130 for SIGINT, 143 for SIGTERM). A second signal abandons the current
passage at once (KeyboardInterrupt, exit 130): the run file keeps its last checkpoint,
since checkpoints replace the file atomically.
"""

from __future__ import annotations

import signal
import threading


class StopOnSignal:
    """Context manager recording the first SIGINT/SIGTERM in :attr:`signum`."""

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self):
        self.signum: int | None = None
        self._old = {}

    @property
    def requested(self) -> bool:
        return self.signum is not None

    @property
    def exit_status(self) -> int:
        """``128 + signum`` (shell convention), 0 without a signal."""
        return 0 if self.signum is None else 128 + int(self.signum)

    def _handle(self, signum, frame):
        if self.signum is None:
            self.signum = signum
        else:  # asked twice: abandon the passage now
            self._restore()
            raise KeyboardInterrupt

    def _restore(self):
        for s, h in self._old.items():
            signal.signal(s, h)
        self._old = {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for s in self.SIGNALS:
                self._old[s] = signal.signal(s, self._handle)
        return self

    def __exit__(self, *exc):
        self._restore()
        return False
