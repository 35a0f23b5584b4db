"""Memory budget: refuse a computation that would not fit before allocating it.

Every large allocation of the engine (the time-domain track model, the time histories of a
passage, the quasi-static wheel path, a resampled roughness profile) is estimated from the
case first, and :func:`check_memory` raises an :class:`~evolve.errors.InputError` naming the
key that sets its size and the estimate when it exceeds :data:`MEMORY_FRACTION` of the
memory available to this process: ``MemAvailable`` of ``/proc/meminfo`` (or the physical
memory from ``os.sysconf``), lowered to the address-space limit (``RLIMIT_AS``) minus what
the process already maps.
"""

from __future__ import annotations

import os
import resource

from .errors import InputError

MEMORY_FRACTION = 0.5  #: largest share of the available memory one computation may take


def _meminfo(field: str) -> int | None:
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith(field + ":"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def _mapped() -> int:
    """Virtual memory this process maps now (bytes), 0 if unknown."""
    try:
        with open("/proc/self/statm") as fh:
            return int(fh.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return 0


def available_memory() -> int:
    """Bytes this process can still allocate (see module docstring)."""
    avail = _meminfo("MemAvailable")
    if avail is None:
        try:
            avail = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        except (ValueError, OSError):
            avail = 1 << 40
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft != resource.RLIM_INFINITY:
        avail = min(avail, max(0, soft - _mapped()))
    return int(avail)


def fmt_bytes(n: float) -> str:
    """``"1.2 GiB"``."""
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if abs(n) < 1024 or unit == "PiB":
            return f"{n:.3g} {unit}" if unit != "B" else f"{n:.0f} B"
        n /= 1024.0
    return f"{n:.3g} EiB"  # pragma: no cover


def fmt_seconds(t: float) -> str:
    """``"3.2 h"``."""
    if t < 120:
        return f"{t:.2g} s"
    if t < 7200:
        return f"{t / 60:.3g} min"
    if t < 2 * 86400:
        return f"{t / 3600:.3g} h"
    return f"{t / 86400:.3g} days"


def check_memory(estimate: float, key: str, what: str, *, seconds: float | None = None) -> None:
    """InputError when *estimate* bytes exceed :data:`MEMORY_FRACTION` of the available memory.

    *key* names the setting that sets the size, *what* the allocation; *seconds*, when
    given, an estimate of the computing time, quoted in the message.
    """
    avail = available_memory()
    if estimate > MEMORY_FRACTION * avail:
        when = f", about {fmt_seconds(seconds)} of computing" if seconds is not None else ""
        raise InputError(f"{key}: {what} needs about {fmt_bytes(estimate)} of memory{when}, "
                         f"more than half of the {fmt_bytes(avail)} available")
