"""File input and output (HDF5 results, checkpoints, CSV)."""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError


def read_text(path, what: str) -> str:
    """The text of *path*; a missing or unreadable file is an InputError naming *what*."""
    p = Path(path)
    try:
        return p.read_text()
    except FileNotFoundError:
        raise InputError(f"{p}: {what} not found") from None
    except (IsADirectoryError, PermissionError, UnicodeDecodeError) as exc:
        raise InputError(f"{p}: cannot read {what} ({exc.__class__.__name__})") from None
