"""Progress output: bar on a terminal, log lines otherwise, nothing when quiet."""

import io

import pytest

from evolve.evolution.progress import Progress
from evolve.evolution.signals import StopOnSignal


class Tty(io.StringIO):
    def isatty(self):
        return True


def test_bar_on_a_terminal_and_lines_otherwise():
    tty = Tty()
    p = Progress(0, 10, stream=tty)
    for n in range(1, 11):
        p.update(n)
    p.close()
    out = tty.getvalue()
    assert out.count("\r") == 10 and out.endswith("\n")
    assert "passage 10/10" in out and "passages/min" in out and "ETA" in out
    assert "[" + "#" * 30 + "]" in out

    log = io.StringIO()
    p = Progress(5, 10, stream=log, log_every=3600)
    for n in range(6, 11):
        p.update(n)
    lines = log.getvalue().splitlines()
    assert lines == [lines[0], lines[-1]]  # first passage, then the last (rate-limited)
    assert lines[0].startswith("evolve: passage 6/10") and "\r" not in log.getvalue()
    assert lines[-1].startswith("evolve: passage 10/10")

    quiet = Tty()
    p = Progress(0, 3, stream=quiet, quiet=True)
    p.update(1)
    p.message("x")
    p.close()
    assert quiet.getvalue() == ""


def test_stop_on_signal_records_and_restores():
    import signal

    before = signal.getsignal(signal.SIGTERM)
    with StopOnSignal() as stop:
        assert not stop.requested and stop.exit_status == 0
        signal.raise_signal(signal.SIGTERM)
        assert stop.requested and stop.exit_status == 143
        with pytest.raises(KeyboardInterrupt):  # a second signal abandons at once
            signal.raise_signal(signal.SIGINT)
    assert signal.getsignal(signal.SIGTERM) is before
