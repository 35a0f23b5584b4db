"""Exact receptance of an infinite rail on periodic discrete supports (Floquet / Mead).

The rail is a Timoshenko beam (:mod:`evolve.track.timoshenko`) on supports at ``X = n L``
(``L`` the spacing, ``n`` any integer), each a dynamic stiffness ``k_s(omega)``
(:func:`evolve.track.supports.support_stiffness`: pad in series with sleeper mass on
ballast). The cell matrix maps the state just right of one support to the state just right of
the next::

    T_cell = J T(L),   J = I + k_s e_S e_w^T   (the support adds k_s w to the shear force)

Its eigenvalues (Floquet multipliers ``mu = exp(gamma)``) come in pairs ``mu, 1/mu``. The
response to a unit force at ``Y`` is the pair of waves with ``|mu| < 1`` right of the force
and the pair with ``|mu| > 1`` left of it, with amplitudes fixed by the force's jump in the
shear force. Receptance = displacement (down) at ``X`` / force (down) at ``Y``, both measured
from a sleeper, ``exp(+i omega t)``.

With damping every wave decays and the split by ``|mu|`` is unique; an undamped track (all
loss factors 0) has ``|mu| = 1`` waves in its pass bands and only
:meth:`PeriodicTrack.propagation_constants` and :meth:`PeriodicTrack.pinned_pinned_frequency`
apply to it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from scipy.optimize import brentq

from ..case import Rail, Supports
from .supports import support_stiffness
from .timoshenko import BeamSection, scaled_field_matrix

TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class FloquetWaves:
    """Floquet waves of the cell at each frequency (scaled state variables).

    Attributes
    ----------
    section : BeamSection
        The rail at these frequencies (``reference_length`` = spacing).
    multipliers : ndarray, shape (n, 4)
        ``mu`` sorted by ``|mu|``: columns 0-1 decay towards +X, 2-3 towards -X.
    vectors : ndarray, shape (n, 4, 4)
        Eigenvectors (columns, same order) at a section just right of a support.
    """

    section: BeamSection
    multipliers: np.ndarray
    vectors: np.ndarray


@dataclass(frozen=True)
class PeriodicTrack:
    """Infinite rail on discrete supports; receptances by the Floquet method.

    Parameters
    ----------
    rail, supports : Rail, Supports
        Case sections (SI). The rail follows ``supports.damping_law``.
    rotary_inertia : bool
        False drops the rail's rotary inertia (with a very large shear modulus this is the
        Euler-Bernoulli beam).
    """

    rail: Rail
    supports: Supports
    rotary_inertia: bool = True

    @property
    def spacing(self) -> float:
        """Support spacing ``L`` (m)."""
        return self.supports.spacing

    def section(self, omega) -> BeamSection:
        """The rail's :class:`BeamSection` at *omega* (rad/s)."""
        return BeamSection.from_rail(self.rail, self.supports, omega,
                                     reference_length=self.spacing,
                                     rotary_inertia=self.rotary_inertia)

    def undamped(self) -> "PeriodicTrack":
        """The same track with all loss factors set to 0."""
        return dataclasses.replace(
            self, rail=dataclasses.replace(self.rail, loss_factor=0.0),
            supports=dataclasses.replace(self.supports, pad_loss_factor=0.0,
                                         ballast_loss_factor=0.0))

    # -- cell and Floquet waves -------------------------------------------------------------
    def _support_jump(self, section: BeamSection) -> np.ndarray:
        """Scaled support stiffness ``k_s L^3 / EI0`` (the jump of S_hat per unit w_hat)."""
        ks = support_stiffness(self.supports, section.omega)
        return ks * section.reference_length ** 3 / section.reference_bending_stiffness

    def scaled_cell_matrix(self, omega) -> np.ndarray:
        """``J T(L)`` in the scaled variables, shape ``(n, 4, 4)``."""
        sec = self.section(omega)
        t = scaled_field_matrix(sec, 1.0)
        t[..., 3, :] += self._support_jump(sec)[:, None] * t[..., 0, :]
        return t

    def propagation_constants(self, omega) -> np.ndarray:
        """Floquet propagation constants ``gamma`` per bay, shape ``(n, 2)``, ``Re gamma <= 0``.

        From the palindromic characteristic polynomial of the cell matrix:
        ``z = mu + 1/mu`` solves ``z^2 - t1 z + t2 - 2 = 0`` (``t1 = tr T``, ``t2`` the sum of the
        principal 2x2 minors) and ``gamma = -arccosh(z/2)``. A propagation constant
        ``gamma = i pi`` (``mu = -1``) marks a band edge with adjacent bays in antiphase, e.g.
        the pinned-pinned mode.
        """
        t = self.scaled_cell_matrix(omega)
        t1 = np.trace(t, axis1=-2, axis2=-1)
        t2 = 0.5 * (t1 ** 2 - np.trace(t @ t, axis1=-2, axis2=-1))
        disc = np.sqrt(t1 ** 2 / 4 - (t2 - 2))
        z = np.stack([t1 / 2 + disc, t1 / 2 - disc], axis=-1)
        gamma = np.arccosh(z / 2 + 0j)
        return np.where(np.real(gamma) > 0, -gamma, gamma)

    def floquet_waves(self, omega) -> FloquetWaves:
        """Eigen-decomposition of the cell matrix at *omega* (rad/s)."""
        sec = self.section(omega)
        t = scaled_field_matrix(sec, 1.0)
        t[..., 3, :] += self._support_jump(sec)[:, None] * t[..., 0, :]
        mu, vec = np.linalg.eig(t)
        order = np.argsort(np.abs(mu), axis=-1)
        mu = np.take_along_axis(mu, order, axis=-1)
        vec = np.take_along_axis(vec, order[:, None, :], axis=-1)
        return FloquetWaves(section=sec, multipliers=mu, vectors=vec)

    def pinned_pinned_frequency(self, fmin: float = 200.0, fmax: float = 3000.0,
                                df: float = 5.0) -> float:
        """Pinned-pinned frequency (Hz) of the undamped track.

        The frequencies in ``[fmin, fmax]`` where the undamped cell has a multiplier
        ``mu = -1`` are the roots of ``det(T_cell + I)``; the pinned-pinned one is the root whose
        Floquet mode has no displacement at the supports (smallest ``|w|/|psi L|`` of the null
        vector).
        """
        track = self.undamped()

        def g(f):
            t = track.scaled_cell_matrix(np.array([TWO_PI * f]))[0]
            return float(np.real(np.linalg.det(t + np.eye(4))))

        grid = np.arange(fmin, fmax + df, df)
        vals = np.array([g(f) for f in grid])
        best, best_ratio = None, np.inf
        for i in np.nonzero(np.sign(vals[:-1]) * np.sign(vals[1:]) < 0)[0]:
            f0 = brentq(g, grid[i], grid[i + 1], xtol=1e-9, rtol=1e-13)
            t = track.scaled_cell_matrix(np.array([TWO_PI * f0]))[0]
            null = np.linalg.svd(t + np.eye(4))[2][-1].conj()
            ratio = abs(null[0]) / max(abs(null[1]), 1e-300)
            if ratio < best_ratio:
                best, best_ratio = f0, ratio
        if best is None:
            raise InputError(f"no Floquet multiplier -1 between {fmin} and {fmax} Hz")
        return best

    # -- receptances ------------------------------------------------------------------------
    def receptance(self, omega, x: float, y: float) -> np.ndarray:
        """Receptance (m/N): displacement at *x* due to a unit force at *y* (m from a sleeper).

        Returns shape ``(n,)`` complex for *omega* (rad/s) of shape ``(n,)``.
        """
        return self._pairs(self.floquet_waves(omega), np.array([x], float),
                           np.array([y], float))[:, 0]

    def receptance_matrix(self, omega, positions) -> np.ndarray:
        """``alpha[f, j, k]`` (m/N): displacement at ``positions[j]`` per force at ``positions[k]``.

        Shape ``(n_omega, n, n)``.
        """
        return self.receptance_matrices(omega, [positions])[0]

    def receptance_matrices(self, omega, position_sets) -> np.ndarray:
        """:meth:`receptance_matrix` for several position sets of equal size, sharing the
        Floquet decomposition. Shape ``(n_sets, n_omega, n, n)``."""
        sets = np.asarray(position_sets, dtype=float)
        if sets.ndim != 2:
            raise ValueError("position_sets: expected a 2-D array (sets, positions)")
        n_sets, n = sets.shape
        x = np.repeat(sets, n, axis=1).ravel()        # response position, j slow
        y = np.tile(sets, (1, n)).ravel()             # force position, k fast
        a = self._pairs(self.floquet_waves(omega), x, y)
        return a.reshape(-1, n_sets, n, n).transpose(1, 0, 2, 3)

    def _pairs(self, waves: FloquetWaves, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Receptance for each pair ``(x[p], y[p])``, shape ``(n_omega, n_pairs)``."""
        sec = waves.section
        L = self.spacing
        # shift each pair so that the force lies in the bay [0, L)
        bay_y = np.floor(y / L)
        eta = y / L - bay_y
        xs = x / L - bay_y
        bay_x = np.floor(xs)
        xi = xs - bay_x
        right = x >= y
        nf, npair = sec.omega.size, x.size
        v_right = waves.vectors[:, :, :2]
        v_left = waves.vectors[:, :, 2:]
        mu = waves.multipliers
        if np.any(np.abs(np.abs(mu) - 1.0) < 1e-10):
            raise InputError("supports/rail loss factors: the periodic receptance needs some "
                             "damping (a wave with |mu| = 1 cannot be assigned to a side)")
        # the force jumps S_hat by -L^3/EI0; at 0+: V_R c_R - V_L c_L = T(-eta) jump
        jump = -L ** 3 / sec.reference_bending_stiffness
        t_back = scaled_field_matrix(sec, np.broadcast_to(-eta, (nf, npair)))
        rhs = t_back[..., :, 3] * jump                                     # (nf, p, 4)
        m = np.concatenate([v_right, -v_left], axis=-1)                    # (nf, 4, 4)
        coef = np.linalg.solve(m[:, None], rhs[..., None])[..., 0]         # (nf, p, 4)
        # multipliers to the response's bay: mu^n (n >= 0 right, n <= 0 left)
        power = np.where(right[None, :, None],
                         np.concatenate([bay_x[:, None] * np.ones((1, 2)),
                                         np.zeros((npair, 2))], axis=1)[None],
                         np.concatenate([np.zeros((npair, 2)),
                                         bay_x[:, None] * np.ones((1, 2))], axis=1)[None])
        use = np.where(right[:, None], [1, 1, 0, 0], [0, 0, 1, 1])         # (p, 4)
        amp = coef * use[None] * mu[:, None, :] ** power                   # (nf, p, 4)
        state0 = np.einsum("fij,fpj->fpi", waves.vectors, amp)            # at (bay_x L)+
        t_row = scaled_field_matrix(sec, np.broadcast_to(xi, (nf, npair)))[..., 0, :]
        return np.einsum("fpi,fpi->fp", t_row, state0)
