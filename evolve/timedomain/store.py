"""A disk cache of assembled track models: the complex eigenbasis is the costly part.

Building a :class:`~.model.TrackModel` solves the ``2 n_dof`` state eigenproblem (about 10 s
for the 1000 degrees of freedom of a 75 m model on one core); every run, resume and sweep
point of the same track repeats it. :func:`load` and :func:`save` keep the model's arrays
(not the tabulated mode shapes, rebuilt from them) in ``$EVOLVE_CACHE_DIR`` (default
``$XDG_CACHE_HOME/evolve`` or ``~/.cache/evolve``; ``EVOLVE_CACHE_DIR=off`` disables it),
one ``.npz`` per model, named by the SHA-256 of the model key (rail, supports, the model's
``timedomain`` settings) and the evolve, numpy and scipy versions. A file is written
atomically (a temporary beside it, then renamed); one that does not load, or whose stored
key differs, is ignored and rebuilt. A loaded model is bit-identical to the one saved, so a
resumed run and its original see the same model whether it was built or loaded.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numpy as np

#: arrays of a TrackModel kept on disk (besides the RailModes fields)
FIELDS = ("support_x", "end_damping", "mass", "damping", "stiffness", "eigenvalues",
          "weights", "vectors", "support_residual", "support_residual_inv")
MODE_FIELDS = ("order", "wavenumber", "branch", "omega", "amplitude")


def cache_dir() -> Path | None:
    """The cache folder, or None when disabled (``EVOLVE_CACHE_DIR=off`` or empty)."""
    env = os.environ.get("EVOLVE_CACHE_DIR")
    if env is not None:
        return None if env.strip().lower() in ("", "off", "none", "0") else Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "evolve"


def _full_key(model_key: str) -> str:
    import scipy

    from .. import __version__

    return f"{model_key}|evolve {__version__}|numpy {np.__version__}|scipy {scipy.__version__}"


def _path(model_key: str) -> Path | None:
    d = cache_dir()
    if d is None:
        return None
    digest = hashlib.sha256(_full_key(model_key).encode()).hexdigest()[:32]
    return d / f"track-{digest}.npz"


def load(case, model_key: str):
    """The cached TrackModel of *case* (key *model_key*), or None (absent, unreadable,
    another key, or the cache disabled)."""
    from .modal import RailModes
    from .model import TrackModel

    path = _path(model_key)
    if path is None or not path.is_file():
        return None
    try:
        with np.load(path, allow_pickle=False) as z:
            if str(z["key"]) != _full_key(model_key):
                return None
            arrays = {k: z[k] for k in FIELDS}
            modes = RailModes(length=float(z["length"]), cutoff_frequency=float(z["cutoff"]),
                              **{k: z[f"mode_{k}"] for k in MODE_FIELDS})
    except Exception:   # a damaged or foreign file: rebuild (and overwrite it)
        return None
    if not all(np.all(np.isfinite(a)) for a in arrays.values()):
        return None
    model = TrackModel(case=case, modes=modes, grid=None, **arrays)
    model.grid = model._build_grid()
    return model


def save(model, model_key: str) -> None:
    """Keep *model* in the cache (silently nothing when the cache is disabled or the folder
    cannot be written: the cache only saves time)."""
    path = _path(model_key)
    if path is None:
        return
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        m = model.modes
        with open(tmp, "wb") as f:
            np.savez(f, key=np.array(_full_key(model_key)), length=m.length,
                     cutoff=m.cutoff_frequency,
                     **{f"mode_{k}": getattr(m, k) for k in MODE_FIELDS},
                     **{k: getattr(model, k) for k in FIELDS})
        os.replace(tmp, path)
    except OSError:
        pass
    finally:
        if tmp.exists():
            try:
                tmp.unlink()
            except OSError:
                pass
