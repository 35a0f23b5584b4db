"""Continuous running: the vehicle runs on over the periodic section, passage after passage.

A passage of the fixed engine starts the wheels from static equilibrium at rest and needs a
run-in of several metres (:mod:`.settle`) before the section. A :class:`ContinuousRun`
starts once, runs the settled run-in once, and then keeps the dynamic state: each call of
:meth:`ContinuousRun.advance` moves every wheel on by exactly one section length ``L``
(``m`` path steps of ``dl = L / m``), so that, the roughness being periodic with period
``L``, every wheel passes every rail cell exactly once per call: one passage.

The section must be a whole number of sleeper spans, so that every passage meets the
sleepers where the last one did (with ``L`` and ``s`` incommensurate, successive passages
would see the section at other sleeper phases and average the sleeper-passing wear that a
rail fixed on its sleepers accumulates in place).

The model window follows the vehicle: before a call would take wheel 1 closer than
``timedomain.end_clearance`` to the model's front, the window moves forward by whole
sleeper spans and the state moves with it (:mod:`.shift`). The track coordinate ``X``
(sleepers at ``j s``) of wheel i after ``k`` steps is ``X_i = -o_i + k dl`` (``o_i`` its
offset behind wheel 1), whatever the window.

The profile changes between passages (the wear of the last one). Seen from a wheel, its
roughness would then step at the point where one passage ends and the next begins, by the
change of the profile there: a jump in the Hertz spring's compression, a force transient
that a real rail, worn a little by every wheel, does not have. Two measures keep the
roughness each wheel sees continuous:

* the roughness is taken relative to its section mean (the engine's sampler): the uniform
  part of the wear (its largest part) lowers the whole rail and has no dynamic effect;
* the step that remains, ``c_i = r_i(end of last passage) - r_i(start of this one)``, is
  faded out linearly over the first :data:`SEAM_RAMP` of the passage:
  ``r_i = r(X_i) + c_i max(0, 1 - u / SEAM_RAMP)``, ``u`` the distance run in the passage.

Only the dynamics see the ramp (the wear kernel takes the profile as it is); it touches the
first ``SEAM_RAMP / L`` of each wheel's path and only by the last passage's wear there.

The state after each passage (:meth:`ContinuousRun.state`) is all a resumed run needs to
continue bit-identically (:meth:`ContinuousRun.load_state`).
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from ..case import Case
from ..errors import InputError
from . import checks
from .model import TrackModel
from .passage import WheelState, integrate_steps, static_state
from .shift import window_shift

#: m, length over which the step in a wheel's roughness between passages is faded out
SEAM_RAMP = 0.1

#: m, wheels start this far inside the clearance zone's edge (placement round-off)
_MARGIN = 0.05

#: ``sample(X)``: roughness (m) under each wheel at track positions ``X`` (m), both ``(nw, n)``
Sampler = Callable[[np.ndarray], np.ndarray]


class ContinuousRun:
    """One vehicle running on over a periodic section (module docstring).

    Parameters
    ----------
    case : Case
        The case, its ``timedomain.time_step`` the step to use (``L / (V m)`` exactly).
    model : TrackModel
    speed : float
        m/s.
    section_length : float
        ``L`` (m).
    steps : int
        ``m``: path steps per section (``L = m V dt``).
    run_in : float
        Settled run-in (m): the first :meth:`advance` runs ``ceil(run_in / L)`` sections
        before the one it returns.
    """

    def __init__(self, case: Case, model: TrackModel, speed: float, section_length: float,
                 steps: int, run_in: float):
        self.case, self.model = case, model
        self.speed = float(speed)
        self.dt = case.timedomain.time_step
        self.steps = int(steps)
        self.section_length = float(section_length)
        self.path_step = self.section_length / self.steps
        p = np.asarray(case.vehicle.wheel_positions, dtype=float)
        self.offsets = p - p[0]
        self.n_wheels = p.size
        s = case.supports.spacing
        spans = self.section_length / s
        if abs(spans - round(spans)) > 1e-9 * max(spans, 1.0) or round(spans) < 1:
            # otherwise each passage would meet the sleepers at another phase of the section
            raise InputError(f"evolution.section_length: {self.section_length:g} m is not a "
                             f"whole number of sleeper spans ({s:g} m), which continuous "
                             "running needs (or set timedomain.running = \"restart\")")
        self.run_in_sections = max(1, int(math.ceil(run_in / self.section_length - 1e-9)))
        td = case.timedomain
        wheelbase = float(self.offsets[-1])
        # window placement: wheel 1's home position leaves the last wheel inside the clearance
        home = td.end_clearance + wheelbase + _MARGIN
        origin0 = -home                                    # track X of local 0, then rounded
        self._origin0 = (np.floor((origin0 + 0.5 * s) / s) - 0.5) * s
        self.home = -self._origin0                         # local x of wheel 1 at X = 0
        front = model.length - td.end_clearance            # wheel 1 may reach it (local)
        self.shift_spans = int(np.floor((front - self.section_length - self.home) / s + 1e-9))
        if self.shift_spans < 1:
            need = 2 * td.end_clearance + wheelbase + self.section_length + s + 2 * _MARGIN
            raise checks.NumericsError(
                f"timedomain.model_length: {model.length:g} m too short for continuous "
                f"running over a {self.section_length:g} m section (min {need:.4g} m)")
        self.step = -1             # steps run; -1: not started
        self.origin = self._origin0
        self.state: WheelState | None = None
        self.last_roughness = np.zeros(self.n_wheels)
        self._rail = None          # rail displacement at the wheels, last step (m; output only)
        self.shifts = 0

    # -- positions -------------------------------------------------------------------------
    def positions(self, k0: int, n: int) -> np.ndarray:
        """Track positions ``X_i`` (m) of the wheels at steps ``k0 .. k0 + n - 1``: ``(nw, n)``."""
        k = k0 + np.arange(n)
        return -self.offsets[:, None] + self.path_step * k[None, :]

    # -- running ---------------------------------------------------------------------------
    def _start(self, sample: Sampler) -> None:
        X = self.positions(0, 1)[:, 0]
        r0 = sample(X[:, None])[:, 0]
        x_local = X - self.origin
        checks.check_wheel_coupling(self.model, x_local)
        self.state, self._rail = static_state(self.case, self.model, x_local, self.dt, r0)
        self.last_roughness = np.asarray(r0, dtype=float).copy()
        self.step = 0

    def _follow(self) -> None:
        """Move the window forward if the next section would take wheel 1 past its front."""
        x1 = self.step * self.path_step - self.origin
        front = self.model.length - self.case.timedomain.end_clearance
        if x1 + self.section_length <= front + 1e-9:
            return
        self.move_window(self.shift_spans)

    def move_window(self, n_spans: int) -> None:
        """Move the model window forward by *n_spans* sleeper spans, the state with it."""
        window_shift(self.model, n_spans).apply(self.state.eta_re, self.state.eta_im)
        self.origin += n_spans * self.case.supports.spacing
        self.shifts += 1

    def _section(self, sample: Sampler) -> dict:
        self._follow()
        m, dl = self.steps, self.path_step
        X = self.positions(self.step, m + 1)
        r = sample(X)
        seam = self.last_roughness - r[:, 0]
        u = dl * np.arange(m + 1)
        r = r + seam[:, None] * np.maximum(0.0, 1.0 - u / SEAM_RAMP)[None, :]
        x_local = X[:, 0] - self.origin
        checks.check_span(self.model, float(x_local.min()),
                          float(x_local.max() + self.section_length),
                          "timedomain.model_length", "continuous running")
        out = integrate_steps(self.case, self.model, self.state, x_local, self.speed,
                              self.dt, r, rail0=self._rail)
        self._rail = out["rail_displacement"][:, -1].copy()
        self.last_roughness = r[:, -1].copy()
        self.step += m
        out["position"] = X
        out["roughness"] = r
        return out

    def advance(self, sample: Sampler) -> dict:
        """Run the wheels on by one section over the roughness ``sample(X)`` (m at track
        positions X, m) and return its histories ``(nw, m + 1)``: ``position`` (m), ``force``
        (N), ``wheel_displacement``, ``rail_displacement``, ``compression``, ``roughness`` (m,
        as the dynamics saw it), and the counts ``loss_steps``, ``newton_failures``. Column 0
        is the state the section starts from; columns ``1..m`` are one passage of every wheel
        over every cell. The first call starts the vehicle and runs the run-in first."""
        if self.step < 0:
            self._start(sample)
            for _ in range(self.run_in_sections):
                self._section(sample)
        return self._section(sample)

    # -- checkpoints -----------------------------------------------------------------------
    def state_arrays(self) -> dict[str, np.ndarray]:
        """The run's state as fixed-shape arrays (zeros and ``step = [-1]`` before the start;
        HDF5 stores no checksummed scalars, so the counters are arrays of one)."""
        nw, nm = self.n_wheels, self.model.n_modes
        st = self.state
        z = np.zeros(nw)
        return {
            "step": np.array([self.step], dtype=np.int64),
            "origin": np.array([self.origin], dtype=float),
            "shifts": np.array([self.shifts], dtype=np.int64),
            "eta_re": st.eta_re.copy() if st else np.zeros(nm),
            "eta_im": st.eta_im.copy() if st else np.zeros(nm),
            "wheel_displacement": st.u_w.copy() if st else z.copy(),
            "wheel_velocity": st.v_w.copy() if st else z.copy(),
            "force": st.force.copy() if st else z.copy(),
            "compression": st.compression.copy() if st else z.copy(),
            "last_roughness": self.last_roughness.copy(),
        }

    def load_state(self, arrays: dict[str, np.ndarray]) -> None:
        """Continue from :meth:`state_arrays` (shapes checked; ValueError if they differ)."""
        nw, nm = self.n_wheels, self.model.n_modes
        want = {"step": 1, "origin": 1, "shifts": 1, "eta_re": nm, "eta_im": nm, "wheel_displacement": nw, "wheel_velocity": nw,
                "force": nw, "compression": nw, "last_roughness": nw}
        for k, n in want.items():
            if k not in arrays or np.shape(arrays[k]) != (n,):
                raise ValueError(f"continuous state: {k} missing or not of length {n}")
        self.step = int(arrays["step"][0])
        self.origin = float(arrays["origin"][0])
        self.shifts = int(arrays["shifts"][0])
        self.last_roughness = np.array(arrays["last_roughness"], dtype=float)
        if self.step < 0:
            self.state = None
            return
        self.state = WheelState(*(np.array(arrays[k], dtype=float) for k in
                                  ("eta_re", "eta_im", "wheel_displacement", "wheel_velocity",
                                   "force", "compression")))
