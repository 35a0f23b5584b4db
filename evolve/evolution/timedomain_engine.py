"""The ``timedomain`` passage engine: the vehicle-track passage, then the wear kernel per wheel.

Each passage runs all wheels of the case over the section ``[0, L)`` with
:func:`evolve.timedomain.simulate_passage` on a :class:`~evolve.timedomain.model.TrackModel`
built once per run (sleepers at ``X = j * supports.spacing``, the section starting at a
sleeper). The rail the wheels run on is the periodic section repeated along the track, so
every wheel, over its whole simulated path (run-in, section and the wheelbase beyond it),
sees the same corrugation as the section itself (a periodic
:class:`~evolve.timedomain.passage.Profile`): the leading wheels never run off the
profile while the trailing ones cross the section. With ``timedomain.contact_filter =
"halfspace"`` that Profile holds the periodic half-space equivalent roughness of the
section at the static wheel load, computed once per passage.

Wear: the contact points of each wheel inside ``[0, L)`` and their forces go to
:func:`evolve.wear.passage_wear` on the section extended by a margin on both sides (the
profile, after the curvature filter of :mod:`.engine`, wrapped periodically into the
margin), and the deposit is folded back modulo ``L``:
every rail cell is passed exactly once per wheel and no wear is lost at the ends. To make
the path cover exactly one period, the time step is reduced to ``dt' = L / (V m)`` with
``m = ceil(L / (V dt))`` steps (never above ``timedomain.time_step``).

With ``contact.model = "halfspace"`` the kernel does not step with the dynamics: ``V dt``
(0.67 mm at 120 km/h and 20 us) is several cells, and a path step above the cell size
leaves a deposit ripple at ``lambda = V dt`` and images of the force spectrum at
``1/(V dt) -+ f`` in the grid-scale bands. It integrates the path of the quasi-static
engine instead (about 0.62 cells per step, :func:`evolve.wear.halfspace.path_steps`), the
force interpolated linearly between the time steps
(:func:`evolve.wear.halfspace.wear_path`). The ``hertz`` kernel keeps the time-domain path.
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING

import numpy as np

from ..case import Case
from .engine import PassageEngine, PassageSummary
from .initial import Grid
from .traffic import TrafficCondition

if TYPE_CHECKING:
    from ..timedomain.settle import RunIn

MARGIN = 0.05  #: m of extended grid on each side for patches reaching past the section ends


class TimeDomainEngine(PassageEngine):
    """Four-wheel time-domain passage + micro-slip wear (module docstring)."""

    name = "timedomain"

    def __init__(self, case: Case, grid: Grid | None = None):
        super().__init__(case, grid)
        from ..timedomain.passage import track_model

        self.model = track_model(case)
        self.margin_cells = int(math.ceil(MARGIN / self.grid.cell_size))
        n, mc = self.grid.n_cells, self.margin_cells
        self._ext_index = np.arange(-mc, n + mc) % n   # extended cell -> section cell
        self._cases: dict[float, tuple[Case, int, RunIn]] = {}
        #: contact points (m) and forces (N) of each wheel in the section, last passage
        self.last_paths: list[tuple[np.ndarray, np.ndarray]] = []
        #: the whole time-domain result of the last passage
        self.last_result = None
        #: the half-space kernel runs on a sub-cell path (module notes)
        self.halfspace = getattr(case.contact, "model", "hertz") == "halfspace"

    def describe(self) -> dict:
        """Settings recorded in the run file, with the settled run-in of each traffic speed
        (after :meth:`validate`)."""
        td = self.case.timedomain
        run_in = {f"{speed * 3.6:.6g} km/h": got[2].describe()
                  for speed, got in sorted(self._cases.items())}
        return {"name": self.name, "damping_law": "viscous", "time_step_max": td.time_step,
                "model_length": self.model.length, "contact_filter": td.contact_filter,
                "curvature_filter": self.curvature_profiles.mode,
                "run_in": run_in,
                "wear": "evolve.wear.passage_wear, path folded onto the periodic section"
                        + (", sub-cell path (evolve.wear.halfspace.wear_path)"
                           if self.halfspace else "")}

    def _case_for(self, speed: float) -> tuple[Case, int, RunIn]:
        """The case with the reduced time step and the settled run-in for *speed*, the steps
        per section and the run-in (:func:`evolve.timedomain.settle.settled_run_in`)."""
        from ..timedomain.settle import settled_run_in

        got = self._cases.get(speed)
        if got is None:
            L = self.grid.length
            m = int(math.ceil(L / (speed * self.case.timedomain.time_step) - 1e-9))
            td = dataclasses.replace(self.case.timedomain, time_step=L / (speed * m))
            case = dataclasses.replace(self.case, timedomain=td)
            run_in = settled_run_in(case, x_start=0.0, x_end=L, speed=speed, model=self.model)
            td = dataclasses.replace(td, settle_length=run_in.settle_length)
            got = (dataclasses.replace(self.case, timedomain=td), m, run_in)
            self._cases[speed] = got
        return got

    def _roughness(self, profile: np.ndarray):
        """The section's profile repeated along the whole track (cell centres at ``(j + 1/2) dx``).

        With ``timedomain.contact_filter = "halfspace"``: the periodic equivalent roughness
        of the profile at the wheels' static load (equal for all wheels, else InputError;
        :func:`evolve.timedomain.passage.halfspace_roughness`), once per passage.
        """
        from ..timedomain.passage import Profile, halfspace_roughness

        rough = Profile(x0=0.5 * self.grid.cell_size, dx=self.grid.cell_size,
                        heights=np.asarray(profile, dtype=float), period=self.grid.length)
        if self.case.timedomain.contact_filter == "halfspace":
            rough = halfspace_roughness(self.case, rough)
        return rough

    def validate(self) -> None:
        """The settled run-in and the time-step checks of every traffic speed
        (:mod:`evolve.timedomain.settle`, :mod:`evolve.timedomain.checks`)."""
        from ..timedomain import checks
        from ..timedomain.passage import patch_half_lengths
        from .traffic import resolve_traffic

        for condition in resolve_traffic(self.case):
            case, _, _ = self._case_for(condition.speed)
            rough = self._roughness(np.zeros(self.grid.n_cells))
            checks.check_step(case, condition.speed, case.timedomain.time_step, rough,
                              patch_half_lengths(case))

    def passage(self, profile, condition: TrafficCondition):
        from ..timedomain.passage import simulate_passage
        from ..wear import passage_wear
        from ..wear.halfspace import wear_path

        case, m, run_in = self._case_for(condition.speed)
        L, dx = self.grid.length, self.grid.cell_size
        rough = self._roughness(profile)
        res = simulate_passage(case, rough, x_start=0.0, x_end=L, speed=condition.speed,
                               model=self.model, origin=run_in.origin)
        self.last_result = res
        dl = res.path_step
        n, mc = self.grid.n_cells, self.margin_cells
        seen = self.curvature_profiles(profile)
        total = np.zeros(n)
        nw = self.n_wheels
        peak, mean_f, mean_w = np.zeros(nw), np.zeros(nw), np.zeros(nw)
        loss, slide, nonh = (np.zeros(nw, dtype=np.int64) for _ in range(3))
        self.last_paths = []
        for i in range(nw):
            X, F = res.position[i], res.force[i]
            sel = (X >= -0.5 * dl) & (X < L - 0.5 * dl)  # m points, one per path step
            xw, fw = X[sel], F[sel]
            self.last_paths.append((xw, fw))
            if xw.size != m:
                raise RuntimeError(f"timedomain engine: wheel {i + 1} has {xw.size} path "
                                   f"points in the section, expected {m}")
            ext = np.ascontiguousarray(seen[i][self._ext_index])
            xk, fk = wear_path(xw, fw, L, n) if self.halfspace else (xw, fw)  # module notes
            w = passage_wear(case.contact, case.vehicle.wheel_radius, ext, -mc * dx,
                             dx, xk, fk, traction=condition.traction, periodic=False)
            folded = np.bincount(self._ext_index, weights=w.wear, minlength=n)
            total += folded
            peak[i], mean_f[i], mean_w[i] = fw.max(), fw.mean(), folded.mean()
            c = w.counts
            loss[i], slide[i] = c.contact_loss, c.full_sliding
            nonh[i] = c.negative_curvature + c.long_patch
        return total, PassageSummary(peak, mean_f, mean_w, loss, slide, nonh,
                                     res.newton_failures)
