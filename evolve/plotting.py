"""Matplotlib helpers for the command-line figures (non-interactive backend)."""

from __future__ import annotations

import os


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def save(fig, path: str | os.PathLike) -> None:
    """Save *fig* to *path* (PNG) atomically and close it."""
    from pathlib import Path
    import tempfile

    from .errors import InputError

    p = Path(path)
    if p.suffix.lower() not in (".png", ".pdf", ".svg"):
        pyplot().close(fig)
        raise InputError(f"{p}: a figure file must end in .png, .pdf or .svg")
    fd, tmp = tempfile.mkstemp(dir=p.parent if str(p.parent) else ".", prefix=f".{p.name}.",
                               suffix=p.suffix or ".png")
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=120, bbox_inches="tight")
        os.replace(tmp, p)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
        pyplot().close(fig)
