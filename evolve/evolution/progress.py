"""Progress output of a run on stderr.

On a terminal (``stderr.isatty()``) one bar line rewritten in place: passages done/total,
rate (passages per minute) and ETA. Otherwise plain log lines, at most one every
``log_every`` seconds plus the last passage. ``quiet`` prints nothing.
"""

from __future__ import annotations

import sys
import time


def _hms(seconds: float) -> str:
    s = int(round(max(seconds, 0.0)))
    return f"{s // 3600:d}:{s // 60 % 60:02d}:{s % 60:02d}"


class Progress:
    """Report passage *done* of *total* with :meth:`update`; :meth:`close` at the end."""

    def __init__(self, start: int, total: int, *, quiet: bool = False, stream=None,
                 log_every: float = 10.0, width: int = 30):
        self.stream = stream or sys.stderr
        self.quiet = quiet
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.start, self.total = start, total
        self.width, self.log_every = width, log_every
        self.t0 = time.perf_counter()
        self._last_log = -float("inf")
        self._open = False

    def line(self, done: int) -> str:
        elapsed = time.perf_counter() - self.t0
        n = done - self.start
        rate = n / elapsed * 60.0 if elapsed > 0 and n > 0 else 0.0
        eta = (self.total - done) / (rate / 60.0) if rate > 0 else float("nan")
        eta_s = _hms(eta) if eta == eta else "?"
        return f"passage {done}/{self.total}, {rate:.3g} passages/min, ETA {eta_s}"

    def update(self, done: int) -> None:
        if self.quiet:
            return
        if self.tty:
            frac = (done / self.total) if self.total else 1.0
            fill = int(round(frac * self.width))
            bar = "#" * fill + "." * (self.width - fill)
            self.stream.write(f"\r[{bar}] {self.line(done)}   ")
            self.stream.flush()
            self._open = True
            return
        now = time.perf_counter()
        if now - self._last_log >= self.log_every or done >= self.total:
            self._last_log = now
            self.stream.write(f"evolve: {self.line(done)}\n")
            self.stream.flush()

    def message(self, text: str) -> None:
        """A log line (not suppressed by the bar; suppressed by quiet)."""
        if self.quiet:
            return
        if self._open:
            self.stream.write("\n")
            self._open = False
        self.stream.write(f"evolve: {text}\n")
        self.stream.flush()

    def close(self) -> None:
        if self._open and not self.quiet:
            self.stream.write("\n")
            self.stream.flush()
        self._open = False


def progress_factory(quiet: bool, path):
    """A *progress* argument for :func:`~.api.run_evolution`: the start line (engine,
    passages, run file *path*) and a :class:`Progress` on stderr."""

    def make(engine, passages_done, target):
        progress = Progress(passages_done, target, quiet=quiet)
        progress.message(f"{engine.case.name}: {engine.name} engine, passages "
                         f"{passages_done + 1}..{target} into {path}")
        return progress

    return make
