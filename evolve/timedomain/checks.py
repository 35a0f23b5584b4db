"""Start-up checks of the time-domain settings: refuse unstable or inaccurate runs.

Every refusal is a :class:`evolve.errors.NumericsError` naming the setting and the limit,
e.g. ``timedomain.time_step: 5e-05 s too large (max 2e-05 s for a 5000 Hz band)``.

Limits
------
* Band: the highest frequency that matters, ``f_band = cutoff_frequency / CUTOFF_RATIO``,
  must cover ``analysis.frequency_max`` and, with the patch or half-space filter (``a`` the
  static Hertz half length for both), the frequency ``V / (2a)``
  above which the filter removes the roughness (rail modes kept to 1.5x the band, the usual
  rule for modal track models; see tools/report/convergence_timedomain.md).
* Time step: ``dt <= 1 / (STEPS_PER_PERIOD f_band)`` (contact-force accuracy; the exact
  modal discretisation itself has no stability limit) and the wheel travel per step
  ``V dt`` at most half the filter half length ``a`` (patch, halfspace) or the profile
  spacing (none).
* Model length: every wheel stays ``end_clearance`` from both ends at all times.
* Wheels must be far enough apart that the residual flexibility between them is negligible
  (the time loop neglects it).
"""

from __future__ import annotations

import numpy as np

from ..errors import NumericsError

CUTOFF_RATIO = 1.5         #: rail modes kept up to this multiple of the band
STEPS_PER_PERIOD = 10      #: time steps per period of the highest band frequency
COUPLING_LIMIT = 0.02      #: max |remaining residual(x_i, x_j)| / truncated-mode flexibility at x_i

__all__ = ["NumericsError", "check_step", "check_span", "check_wheel_coupling", "band"]


def band(case) -> float:
    """``f_band`` (Hz): the highest frequency the model resolves (cut-off / 1.5)."""
    return case.timedomain.cutoff_frequency / CUTOFF_RATIO


def check_step(case, speed: float, dt: float, roughness, half_lengths) -> None:
    """Band, time step and path step checks (see module docstring)."""
    td = case.timedomain
    fb = band(case)
    need = case.analysis.frequency_max
    why = f"analysis.frequency_max = {need:g} Hz"
    if td.contact_filter == "halfspace":
        # point sampling of r_eq, smooth at patch scale: the patch filter's rules apply
        from ..contact2d import static_half_lengths

        half_lengths = static_half_lengths(case)
    patched = td.contact_filter in ("patch", "halfspace")
    a_min = float(np.min(half_lengths)) if np.size(half_lengths) else 0.0
    if patched and a_min > 0:
        f_patch = speed / (2 * a_min)
        if f_patch > need:
            need, why = f_patch, f"the patch filter's pass band V/(2a) = {f_patch:.0f} Hz"
    if fb < need * (1 - 1e-9):
        raise NumericsError(
            f"timedomain.cutoff_frequency: {td.cutoff_frequency:g} Hz too low (min "
            f"{CUTOFF_RATIO * need:.0f} Hz = {CUTOFF_RATIO} x {why})")
    dt_max = 1.0 / (STEPS_PER_PERIOD * fb)
    if dt > dt_max * (1 + 1e-9):
        raise NumericsError(f"timedomain.time_step: {dt:g} s too large (max {dt_max:.3g} s "
                            f"for a {fb:.0f} Hz band, {STEPS_PER_PERIOD} steps per period)")
    dl = speed * dt
    from .budget import check_passage

    pos = case.vehicle.wheel_positions
    travel = case.evolution.section_length + td.settle_length + (pos[-1] - pos[0])
    check_passage(travel / dl, len(pos), what="a passage over the evolution section")
    if patched and a_min > 0:
        if dl > 0.5 * a_min * (1 + 1e-9):
            raise NumericsError(f"timedomain.time_step: {dt:g} s too large (max "
                                f"{0.5 * a_min / speed:.3g} s: the wheel moves {dl:.3g} m per "
                                f"step, more than half the patch half length {a_min:.3g} m)")
    else:
        dx = getattr(roughness, "dx", None)
        if dx is not None and dl > dx * (1 + 1e-9):
            raise NumericsError(f"timedomain.time_step: {dt:g} s too large (max "
                                f"{dx / speed:.3g} s: the wheel moves {dl:.3g} m per step, "
                                f"more than the roughness spacing {dx:g} m)")


def check_span(model, x_lo: float, x_hi: float, item: str, what: str) -> None:
    """Wheels stay within ``[end_clearance, L - end_clearance]`` (local coordinates, m)."""
    c = model.case.timedomain.end_clearance
    L = model.length
    if x_lo < c - 1e-9 or x_hi > L - c + 1e-9:
        need = (x_hi - x_lo) + 2 * c
        raise NumericsError(f"{item}: {L:g} m too short for {what} (min {need:.4g} m: wheels "
                            f"must stay {c:g} m from the model ends)")
    g = model.grid
    if x_lo < g.x0 or x_hi > g.x_end:
        raise NumericsError(f"{item}: wheels outside the tabulated zone of the model")


def check_wheel_coupling(model, x_local) -> None:
    """The residual flexibility between wheels, which the time loop neglects, must be small."""
    x = np.asarray(x_local, dtype=float)
    if x.size < 2:
        return
    from .modal import residual_flexibility

    R = model.residual(x[:, None], x[None, :])
    scale = residual_flexibility(model.modes, model.case.rail, x, x)   # truncated modes, point
    off = np.abs(R - np.diag(np.diag(R))).max(axis=1)
    worst = float(np.max(off / scale))
    if worst > COUPLING_LIMIT:
        raise NumericsError(f"vehicle.wheel_positions: wheels too close for the time-domain "
                            f"model (residual coupling {worst:.3g} > {COUPLING_LIMIT}; "
                            "raise timedomain.cutoff_frequency)")
