"""A settled start: the run-in a passage needs, chosen by a convergence check.

A passage starts with the wheels in static equilibrium on the track at rest
(:func:`evolve.timedomain.passage.simulate_passage`). Once the wheels move, the
sleeper-passing excitation and the moving-load deflection set in abruptly and start a
free vibration of the wheels on the track (on the soft pad mostly its ~50 Hz wheel-on-track
mode) that decays over several metres of travel. The section forces are only those of the
steady passage once it has decayed.

:func:`settled_run_in` doubles the run-in ``S`` (from ``timedomain.settle_length``) until
the contact forces of every wheel over the section change by less than
``timedomain.settle_tolerance`` when the run-in doubles::

    change(S) = max_i rms_section(F_i(S) - F_i(2 S)) / rms_section(F_i(2 S) - mean F_i(2 S))

and returns the first ``S`` that passes. Both runs use one model placement (``origin``), so
that only the run-in differs. The check runs on a smooth rail: the start-up transient does
not depend on the roughness (measured: the same transient force, within 3 %, with and
without 1 um of roughness at 50 mm), the sleeper-passing forces it is measured against are
the smallest dynamic forces a passage has (so the criterion is the strictest), and the
result depends on the case and speed only, so a resumed run finds the same run-in.
The run-in is a whole number of path steps ``V dt``, so both runs sample the section at
the same points.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..case import Case
from .checks import NumericsError


@dataclass(frozen=True)
class RunIn:
    """The settled run-in of a passage.

    Attributes
    ----------
    settle_length : float
        Run-in of wheel 1 before the section (m).
    change : float
        ``change(settle_length)`` (1, module docstring): the relative change of the section
        forces when the run-in doubles.
    tolerance : float
        ``timedomain.settle_tolerance`` (1).
    origin : float
        Track position of the model's local ``x = 0`` (m) used by the check; passages with
        this run-in use the same placement.
    trials : tuple of (float, float)
        ``(S, change(S))`` of every run-in tried (m, 1).
    """

    settle_length: float
    change: float
    tolerance: float
    origin: float
    trials: tuple[tuple[float, float], ...]

    def describe(self) -> dict:
        return {"settle_length": self.settle_length, "settle_change": self.change,
                "settle_tolerance": self.tolerance, "model_origin": self.origin,
                "settle_trials": [list(t) for t in self.trials]}


_CACHE: dict[tuple, RunIn] = {}


def settled_run_in(case: Case, *, x_start: float, x_end: float, speed: float | None = None,
                   model=None) -> RunIn:
    """The run-in (m) after which the section forces no longer depend on it (module docstring).

    Parameters
    ----------
    case : Case
        ``timedomain.settle_length`` is the shortest run-in tried (m; at least one path
        step), ``timedomain.settle_tolerance`` the criterion.
    x_start, x_end : float
        The section every wheel traverses (m).
    speed : float, optional
        m/s, default ``case.operation.speed``.
    model : TrackModel, optional

    Raises
    ------
    NumericsError
        The criterion is not met by any run-in the model can hold: names
        ``timedomain.model_length`` and the length needed for the next doubling.
    """
    from .passage import _model_key, model_origin, simulate_passage, track_model

    td = case.timedomain
    V = float(case.operation.speed if speed is None else speed)
    model = model or track_model(case)
    p = np.asarray(case.vehicle.wheel_positions, dtype=float)
    wheelbase = float(p[-1] - p[0])
    key = (_model_key(case), td.time_step, td.settle_length, td.settle_tolerance,
           td.contact_filter, V, float(x_start), float(x_end), tuple(p))
    got = _CACHE.get(key)
    if got is not None:
        return got
    dl = V * td.time_step
    s0 = max(1, int(math.ceil(td.settle_length / dl - 1e-9)))   # run-in in path steps
    clearance = td.end_clearance
    usable = model.length - 2 * clearance - (x_end - x_start) - 2 * wheelbase
    steps = [s0]
    while (2 * steps[-1]) * dl <= usable - model.case.supports.spacing:
        steps.append(2 * steps[-1])
    if len(steps) < 2:
        need = 2 * s0 * dl + (x_end - x_start) + 2 * wheelbase + 2 * clearance \
            + model.case.supports.spacing
        raise NumericsError(f"timedomain.model_length: {model.length:g} m too short to check "
                            f"the run-in (min {need:.4g} m for run-ins of {s0 * dl:.3g} and "
                            f"{2 * s0 * dl:.3g} m)")
    longest = steps[-1] * dl
    origin = model_origin(model, x_start - longest - wheelbase, x_end + wheelbase)
    forces: dict[int, list[np.ndarray]] = {}

    def section_forces(n: int) -> list[np.ndarray]:
        if n not in forces:
            c = dataclasses.replace(case, timedomain=dataclasses.replace(td, settle_length=n * dl))
            res = simulate_passage(c, None, x_start=x_start, x_end=x_end, speed=V, model=model,
                                   origin=origin)
            forces[n] = [res.path(i)[1] for i in range(res.n_wheels)]
        return forces[n]

    trials = []
    for a, b in zip(steps[:-1], steps[1:]):
        fa, fb = section_forces(a), section_forces(b)
        change = 0.0
        for i, (x, y) in enumerate(zip(fa, fb)):
            n = min(x.size, y.size)
            scale = float(np.sqrt(np.mean((y[:n] - y[:n].mean()) ** 2)))
            scale = max(scale, 1e-9 * float(np.max(np.abs(y[:n]))))
            change = max(change, float(np.sqrt(np.mean((x[:n] - y[:n]) ** 2))) / scale)
        trials.append((a * dl, change))
        if change < td.settle_tolerance:
            got = RunIn(settle_length=a * dl, change=change, tolerance=td.settle_tolerance,
                        origin=float(origin), trials=tuple(trials))
            if len(_CACHE) >= 32:
                _CACHE.pop(next(iter(_CACHE)))
            _CACHE[key] = got
            return got
    need = 2 * longest + (x_end - x_start) + 2 * wheelbase + 2 * clearance \
        + model.case.supports.spacing
    raise NumericsError(
        f"timedomain.model_length: {model.length:g} m too short for a settled start at "
        f"{V * 3.6:g} km/h (the section forces still change by {100 * trials[-1][1]:.2g} % "
        f"when the run-in doubles from {trials[-1][0]:.3g} m, tolerance "
        f"{100 * td.settle_tolerance:g} %; min {need:.4g} m to try {longest:.3g} m)")
