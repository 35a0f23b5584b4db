"""Programmatic evolution runs (used by sweeps): run a case into a run file, summarise it."""

from __future__ import annotations

import numpy as np

from ..case import Case


def start_run(case: Case, path, *, passes: int | None = None, force: bool = False):
    """Build the engine and the initial profile of *case*, check the numerics, and write
    the run file *path* at passage 0. Call it under :func:`~.runfile.run_lock`.

    Returns ``(engine, profile, target_passes)``. Nothing is written when a setting is bad.
    """
    from .engine import build_engine
    from .initial import evolution_grid, initial_profile
    from .runfile import check_run_size, create_run_file

    n = passes or case.evolution.passes
    grid = evolution_grid(case)
    check_run_size(case, grid.n_cells, n)
    profile = initial_profile(case, grid)
    engine = build_engine(case, grid)
    engine.validate()  # before the run file is (re)written
    create_run_file(path, case, profile, engine_attrs=engine.describe(), target_passes=n,
                    force=force)
    return engine, profile, n


def run_evolution(case: Case, path, *, passes: int | None = None, force: bool = True):
    """Run ``passes`` (default ``evolution.passes``) passages of *case* into run file *path*.

    No signal handling and no progress output: a caller (a sweep worker) owns those.
    Returns the loop result.
    """
    from .loop import run_passages
    from .runfile import run_lock

    with run_lock(path):
        engine, profile, n = start_run(case, path, passes=passes, force=force)
        return run_passages(path, engine, profile, passages_done=0, target=n)


def evolution_summary(path) -> dict:
    """Dominant band of a run: the largest growth among the bands the 2D contact resolves.

    Bands shorter than the contact patch (``2a`` at the largest static load) or than four
    cells are left out (outside the wear kernel's range of validity, or grid scale). Growth
    is given in dB per *real* passage (per simulated passage / ``wear_scale``).
    """
    import h5py

    from ..contact2d import static_half_lengths
    from .runfile import open_run

    state = open_run(path, verify=False, check_version=False)
    case = state.case
    c = case.contact
    patch = 2 * float(static_half_lengths(case).max())
    with h5py.File(state.path, "r") as f:
        centre = f["snapshots/band_centre"][...]
        rate = f["growth/rate"][...]
    wear_scale = float(state.attrs.get("wear_scale", case.evolution.wear_scale))
    ok = np.isfinite(rate) & (centre >= patch) & (centre >= 4 * case.evolution.cell_size)
    out = {"case": case.name, "variant": c.variant, "passages_done": state.passages_done,
           "wear_scale": wear_scale, "growth_units": "dB per real passage (1/3-octave band)"}
    if not ok.any():
        return out | {"dominant_wavelength_m": None, "dominant_frequency_hz": None, "growth": None}
    j = int(np.argmax(np.where(ok, rate, -np.inf)))
    return out | {"dominant_wavelength_m": float(centre[j]),
                  "dominant_frequency_hz": float(case.operation.speed / centre[j]),
                  "growth": float(rate[j] / wear_scale)}


def run_evolution_point(case: Case, path, *, passes: int | None = None) -> dict:
    """Run *case* into *path* and return :func:`evolution_summary` (a sweep point)."""
    run_evolution(case, path, passes=passes)
    return evolution_summary(path)
