"""Moving the model window along the track: the state shifted by whole sleeper spans.

Continuous running (:mod:`.continuous`) keeps the vehicle on one :class:`~.model.TrackModel`
for any distance by moving the model's window forward by ``D = n s`` (``n`` spans of
``s``) whenever the wheels approach its front: the track is invariant under that
translation (every support is the same), so the state of the track around the wheels at
window position ``x + D`` becomes the state at ``x`` of the moved window. The shift is
applied to the displacements ``q`` and velocities ``q'`` of every degree of freedom:

* sleepers and support residual coordinates move by ``n`` supports, ``z'_j = z_{j+n}``
  (those entering at the front start at rest: the track ahead is undisturbed);
* the rail modes ``A_r sin(k_r x)`` (deflection) and ``C_r cos(k_r x)`` (rotation) take
  the mass-orthogonal projection of the shifted rail field onto the kept modes,
  ``q'_r = sum_r' P_rr' q_r'`` with
  ``P_rr' = int_0^{L-D} [rho A A_r A_r' sin(k_r x) sin(k_r'(x + D))
  + rho I C_r C_r' cos(k_r x) cos(k_r'(x + D))] dx`` (closed form), the field beyond the
  old front taken as zero.

It is exact where the track is translation invariant and approximate only where the
window's ends differ from an infinite track: in the damped end zones and at the old front.
Those are kept ``timedomain.end_clearance`` from the wheels, where the waves the wheels
radiate have decayed (the same condition under which the finite model stands for the
infinite track). The residual coordinates are static shapes of the truncated modes, local
to each support (a few centimetres), so moving them by whole supports is exact away from
the ends.

In the complex modal coordinates the time loop carries (``eta~ = w eta``, the state
``y = (q, q') = Re sum_m psi_m eta~_m`` with ``psi_m = (phi_m, lambda_m phi_m)``), the
shifted state is ``z' = R^-1 diag(T, T) R z`` with ``z = (Re eta~, Im eta~ of the complex
modes)`` (:class:`WindowShift`): ``y = R z`` is a square real system (``2 n_dof``
unknowns) and ``T`` the map of the degrees of freedom above.
"""

from __future__ import annotations

import warnings

import numpy as np

from .modal import RailModes

#: largest relative residual ``|R S - diag(T, T) R|`` accepted for the window shift
SHIFT_RESIDUAL = 1e-8


def rail_rotation(modes: RailModes, rail) -> np.ndarray:
    """Rotation amplitude ``C_r`` (rad per unit modal coordinate) of each kept rail mode,
    whose rotation shape is ``C_r cos(k_r x)`` beside the deflection ``A_r sin(k_r x)``.

    From the first row of the section eigenproblem:
    ``C = A (kappa G A k^2 - omega^2 rho A) / (kappa G A k)``.
    """
    kga = rail.shear_coefficient * rail.shear_modulus * rail.area
    k = modes.wavenumber
    return modes.amplitude * (kga * k * k - modes.omega ** 2 * rail.density * rail.area) / (kga * k)


def _window_integral(dn: np.ndarray, length: float, upper: float, theta: np.ndarray) -> np.ndarray:
    """``int_0^upper cos(dn pi x / length + theta) dx`` for integer arrays *dn* (closed form)."""
    g = dn * (np.pi / length)
    safe = np.where(dn == 0, 1.0, g)
    return np.where(dn == 0, upper * np.cos(theta),
                    (np.sin(g * upper + theta) - np.sin(theta)) / safe)


def rail_shift_matrix(modes: RailModes, rail, distance: float) -> np.ndarray:
    """``P`` (module docstring): kept-mode coordinates of the rail field shifted by *distance* (m).

    ``q'_r = sum_r' P[r, r'] q_r'``; the identity for ``distance = 0`` (the modes are
    mass-orthonormal).
    """
    L = modes.length
    X = L - distance
    n = modes.order.astype(np.int64)
    nr, nc = n[:, None], n[None, :]
    kc = modes.wavenumber[None, :]
    theta = kc * distance
    diff = _window_integral(nr - nc, L, X, -theta)
    summ = _window_integral(nr + nc, L, X, theta)
    i_ss = 0.5 * (diff - summ)     # int sin(k_r x) sin(k_r' (x + D))
    i_cc = 0.5 * (diff + summ)     # int cos(k_r x) cos(k_r' (x + D))
    a = modes.amplitude
    c = rail_rotation(modes, rail)
    m1, m2 = rail.density * rail.area, rail.density * rail.second_moment
    return m1 * np.outer(a, a) * i_ss + m2 * np.outer(c, c) * i_cc


def dof_shift_matrix(model, n_spans: int) -> np.ndarray:
    """Real ``(n_dof, n_dof)`` map of the degrees of freedom of *model* for a window moved
    forward by *n_spans* sleeper spans (module docstring)."""
    nr, ns = model.modes.n_modes, model.support_x.size
    if not 0 <= n_spans < ns:
        raise ValueError(f"n_spans: {n_spans} not in [0, {ns})")
    T = np.zeros((model.n_dof, model.n_dof))
    D = n_spans * model.case.supports.spacing
    T[:nr, :nr] = rail_shift_matrix(model.modes, model.case.rail, D)
    j = np.arange(ns - n_spans)
    for base in (nr, nr + ns):                      # residual coordinates, sleepers
        T[base + j, base + j + n_spans] = 1.0
    return T


def _state_matrix(model) -> tuple[np.ndarray, np.ndarray]:
    """``R``: the real state ``y = (q, q') = R z`` of the weighted modal coordinates
    ``z = (Re eta~, Im eta~ of the complex modes)`` (square: ``2 n_dof``), and the indices of
    the complex modes."""
    phi, lam, w = model.vectors, model.eigenvalues, model.weights
    pairs = np.flatnonzero(w > 1.5)
    psi = np.vstack([phi, phi * lam[None, :]])
    return np.hstack([psi.real, -psi.imag[:, pairs]]), pairs


class WindowShift:
    """The state map of the window moved forward by *n_spans* spans (module docstring).

    ``z' = R^-1 diag(T, T) R z`` for the weighted modal coordinates ``z = (Re eta~, Im eta~
    of the complex modes)``, ``R`` the real state of the modal coordinates (square,
    ``2 n_dof``) and ``T`` :func:`dof_shift_matrix`. ``R`` is factorised once (LU); each
    shift is two matrix-vector products and a triangular solve, its residual checked.
    """

    def __init__(self, model, n_spans: int):
        import scipy.linalg as sl

        self.n_spans = int(n_spans)
        self.T = dof_shift_matrix(model, n_spans)
        self.R, self.pairs = _state_matrix(model)
        with warnings.catch_warnings():
            # R is ill-conditioned (nearly parallel eigenvectors of the heavily damped,
            # nearly critical sleeper-ballast modes); what matters is that each shifted
            # state is mapped back exactly, checked on its residual in apply()
            warnings.simplefilter("ignore", sl.LinAlgWarning)
            self.lu = sl.lu_factor(self.R, check_finite=False)
        self.n_modes = model.n_modes
        self.n_dof = model.n_dof

    def apply(self, eta_re: np.ndarray, eta_im: np.ndarray) -> None:
        """Replace the weighted modal state ``eta_re + i eta_im`` in place by its shift."""
        import scipy.linalg as sl

        z = np.concatenate([eta_re, eta_im[self.pairs]])
        y = self.R @ z
        n = self.n_dof
        y = np.concatenate([self.T @ y[:n], self.T @ y[n:]])
        new = sl.lu_solve(self.lu, y, check_finite=False)
        err = np.abs(self.R @ new - y).max() / max(np.abs(y).max(), 1e-300)
        if not err < SHIFT_RESIDUAL:
            from .checks import NumericsError
            raise NumericsError(f"timedomain: the window shift of the track model is "
                                f"inaccurate (residual {err:.2g}); change "
                                "timedomain.cutoff_frequency or timedomain.model_length")
        nm = self.n_modes
        eta_re[:] = new[:nm]
        eta_im[:] = 0.0
        eta_im[self.pairs] = new[nm:]


def window_shift(model, n_spans: int) -> WindowShift:
    """The :class:`WindowShift` of *model* by *n_spans* spans, cached on the model."""
    key = ("shift", int(n_spans))
    got = model._cache.get(key)
    if got is None:
        shifts = [k for k in model._cache if k[0] == "shift"]
        if len(shifts) >= 4:
            model._cache.pop(shifts[0])
        got = model._cache[key] = WindowShift(model, n_spans)
    return got

