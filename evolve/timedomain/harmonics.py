"""Harmonic content of a passage over a sinusoid: the time-domain counterpart of ``F = H r``.

For roughness ``r = Delta sin(k X)`` the force of wheel ``j`` over the section is fitted by
least squares as ``F_j(X) = c_0 + c_s sin(k X) + c_c cos(k X)`` (the sleeper-passing
components at ``k +- 2 pi n / s`` are orthogonal to these over a section of whole spans and
whole wavelengths). With the convention of :mod:`evolve.interaction`
(``F = H r``, complex amplitudes ``r -> Delta``, ``sin -> 1``, ``cos -> i``) the section
transfer is ``H_j = (c_s + i c_c) / Delta`` (N/m), and the phase lag of the force peak behind
the roughness trough is ``-arg H_j``. It is the span average of the force a wheel meets,
the quantity the wear of the section integrates.
"""

from __future__ import annotations

import numpy as np


def section_transfer(result, wavelength: float, amplitude: float) -> np.ndarray:
    """``H_j`` (N/m, complex, shape ``(n_wheels,)``) of a passage *result* over
    ``amplitude * sin(2 pi X / wavelength)`` (m, m): module docstring."""
    k = 2.0 * np.pi / wavelength
    out = np.empty(result.n_wheels, dtype=complex)
    for j in range(result.n_wheels):
        X, F = result.path(j)
        basis = np.stack([np.ones_like(X), np.sin(k * X), np.cos(k * X)], axis=1)
        c = np.linalg.lstsq(basis, F, rcond=None)[0]
        out[j] = (c[1] + 1j * c[2]) / amplitude
    return out


def passage_section_transfer(case, wavelength: float, amplitude: float, section: float,
                             model=None, subtract_smooth: bool = False) -> np.ndarray:
    """``H_j`` (N/m) of one settled passage of *case*'s wheels over ``[0, section]`` (m)
    carrying ``amplitude * sin(2 pi X / wavelength)``, the profile periodic with *section*
    (a whole number of wavelengths; sampled at ``max(0.5 mm, V dt)``).

    *subtract_smooth*: take out the forces of the same passage on a smooth rail first (the
    sleeper-passing forces, whose harmonics ``n V / s`` coincide with ``V / wavelength``
    when ``s / wavelength`` is a whole number).
    """
    import dataclasses

    from .passage import Profile, simulate_passage, track_model
    from .settle import settled_run_in

    model = model or track_model(case)
    run_in = settled_run_in(case, x_start=0.0, x_end=section, model=model)
    dl = case.operation.speed * case.timedomain.time_step
    dx = section / np.floor(section / max(dl, 0.5e-3))
    x = (np.arange(int(round(section / dx))) + 0.5) * dx
    prof = Profile(x0=0.5 * dx, dx=dx, heights=amplitude * np.sin(2 * np.pi * x / wavelength),
                   period=section)
    c = dataclasses.replace(case, timedomain=dataclasses.replace(
        case.timedomain, settle_length=run_in.settle_length))
    res = simulate_passage(c, prof, x_start=0.0, x_end=section, model=model,
                           origin=run_in.origin)
    if subtract_smooth:
        smooth = simulate_passage(c, None, x_start=0.0, x_end=section, model=model,
                                  origin=run_in.origin)
        res = dataclasses.replace(res, force=res.force - smooth.force)
    return section_transfer(res, wavelength, amplitude)
