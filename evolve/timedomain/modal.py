"""Modes of a simply supported Timoshenko rail of finite length (the rail alone).

The rail of length ``L`` (m) is simply supported at ``x = 0`` and ``x = L``. With deflection
``w`` (m, down positive) and cross-section rotation ``psi`` (rad) the modes are

    w = sin(k_n x),  psi ~ cos(k_n x),  k_n = n pi / L,

and for each ``n`` the two coordinates give a 2x2 eigenproblem (per unit length the energies
``rho A w_t^2 + rho I psi_t^2`` and ``E I psi_x^2 + kappa G A (w_x - psi)^2``):

    M_n = L/2 diag(rho A, rho I),
    K_n = L/2 [[kappa G A k^2, -kappa G A k], [-kappa G A k, E I k^2 + kappa G A]].

Its lower root is the bending branch, the upper one the shear (rotation) branch, which cuts
on at ``sqrt(kappa G A / (rho I))``. Each rail mode ``r`` is mass-normalised: its
deflection shape is ``A_r sin(k_r x)`` per unit modal coordinate.

Truncation: modes below the cut-off frequency are kept; the static flexibility of all the
others (the residual, large at the load point because the shear flexibility converges as
``1/n^2``) is added back exactly as ``G(x, y) - sum_kept A_r^2 sin sin / omega_r^2`` with the
closed-form static Green's function ``G`` of the simply supported Timoshenko beam.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..case import Rail

TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class RailModes:
    """Kept modes of the simply supported rail.

    Attributes
    ----------
    length : float
        Rail length ``L`` (m).
    order : ndarray of int
        ``n`` of each mode (half-waves over ``L``).
    wavenumber : ndarray
        ``k_n = n pi / L`` (rad/m).
    branch : ndarray of int
        0 bending, 1 shear branch.
    omega : ndarray
        Undamped circular frequency (rad/s).
    amplitude : ndarray
        ``A_r``: deflection amplitude (m per unit modal coordinate, modal mass 1 kg).
    cutoff_frequency : float
        Modes with ``omega <= 2 pi cutoff_frequency`` are kept (Hz).
    """

    length: float
    order: np.ndarray
    wavenumber: np.ndarray
    branch: np.ndarray
    omega: np.ndarray
    amplitude: np.ndarray
    cutoff_frequency: float

    @property
    def n_modes(self) -> int:
        return int(self.order.size)

    def shapes(self, x) -> np.ndarray:
        """Deflection shapes ``A_r sin(k_r x)`` at positions *x* (m): shape ``(len(x), n_modes)``."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        return self.amplitude * np.sin(np.outer(x, self.wavenumber))


def section_matrices(rail: Rail, length: float, wavenumber: float) -> tuple[np.ndarray, np.ndarray]:
    """Mass and stiffness matrices ``(M_n, K_n)`` of sine mode *wavenumber* (rad/m), coordinates (w, psi)."""
    k = wavenumber
    kga = rail.shear_coefficient * rail.shear_modulus * rail.area
    ei = rail.youngs_modulus * rail.second_moment
    half = 0.5 * length
    m = half * np.diag([rail.density * rail.area, rail.density * rail.second_moment])
    kk = half * np.array([[kga * k * k, -kga * k], [-kga * k, ei * k * k + kga]])
    return m, kk


def section_modes(rail: Rail, length: float, order) -> tuple[np.ndarray, np.ndarray]:
    """Both branches of the sine modes *order* (int array): ``(omega, amplitude)``, shape ``(n, 2)``.

    Closed-form roots of ``det(K_n - omega^2 M_n) = 0`` (bending branch first), each mode
    mass-normalised; ``amplitude`` is its deflection component (m per unit coordinate, >= 0).
    """
    n = np.atleast_1d(np.asarray(order, dtype=float))
    k = n * np.pi / length
    kga = rail.shear_coefficient * rail.shear_modulus * rail.area
    ei = rail.youngs_modulus * rail.second_moment
    m1, m2 = rail.density * rail.area, rail.density * rail.second_moment
    a, b, c = kga * k * k, -kga * k, ei * k * k + kga
    # m1 m2 lam^2 - (a m2 + c m1) lam + (a c - b^2) = 0; small root without cancellation
    p = a * m2 + c * m1
    q = a * c - b * b
    hi = (p + np.sqrt(p * p - 4 * m1 * m2 * q)) / (2 * m1 * m2)
    lo = q / (m1 * m2 * hi)
    omega = np.sqrt(np.stack([lo, hi], axis=1))
    lam = omega ** 2
    # eigenvector (b, lam m1 - a), normalised with M_n = L/2 diag(m1, m2)
    v0 = np.broadcast_to(b[:, None], lam.shape)
    v1 = lam * m1 - a[:, None]
    norm = np.sqrt(0.5 * length * (m1 * v0 * v0 + m2 * v1 * v1))
    return omega, np.abs(v0) / norm


def rail_modes(rail: Rail, length: float, cutoff_frequency: float) -> RailModes:
    """The modes of the simply supported rail of *length* (m) below *cutoff_frequency* (Hz).

    ``n`` runs until the bending branch exceeds the cut-off (the shear branch of the same
    ``n`` is always higher); both branches below the cut-off are kept.
    """
    wc = TWO_PI * cutoff_frequency
    n_try = 64
    while True:
        omega, amp = section_modes(rail, length, np.arange(1, n_try + 1))
        if omega[-1, 0] > wc:
            break
        n_try *= 2
    n = np.arange(1, n_try + 1)
    keep = omega <= wc
    order = np.broadcast_to(n[:, None], omega.shape)[keep]
    branch = np.broadcast_to(np.array([0, 1]), omega.shape)[keep]
    idx = np.lexsort((branch, order))
    order = order[idx]
    return RailModes(length=float(length), order=order, wavenumber=order * np.pi / length,
                     branch=branch[idx], omega=omega[keep][idx], amplitude=amp[keep][idx],
                     cutoff_frequency=float(cutoff_frequency))


def omitted_modes(modes: RailModes, rail: Rail, factor: int = 24) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rail modes *not* kept, up to order ``factor * max kept order``: ``(wavenumber, omega, amplitude)``.

    Used for sums that converge like ``1/omega^4`` (the mass of the residual shapes).
    """
    n_max = int(modes.order.max())
    n = np.arange(1, factor * n_max + 1)
    omega, amp = section_modes(rail, modes.length, n)
    kept = np.zeros(omega.shape, dtype=bool)
    kept[modes.order - 1, modes.branch] = True
    sel = ~kept
    k = np.broadcast_to((n * np.pi / modes.length)[:, None], omega.shape)
    return k[sel], omega[sel], amp[sel]


def static_green(rail: Rail, length: float, x, y) -> np.ndarray:
    """Static deflection (m/N) at *x* of the simply supported Timoshenko beam loaded at *y*.

    Closed form: the Euler-Bernoulli Green's function plus the shear term
    ``x (L - y) / (L kappa G A)`` (for ``x <= y``; symmetric). Equal to the full modal series
    ``(2/L) sum_n [1/(E I k^4) + 1/(kappa G A k^2)] sin(k x) sin(k y)``.
    """
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    lo, hi = np.minimum(x, y), np.maximum(x, y)
    L = length
    kga = rail.shear_coefficient * rail.shear_modulus * rail.area
    ei = rail.youngs_modulus * rail.second_moment
    b = L - hi
    bending = b * lo * (L * L - b * b - lo * lo) / (6.0 * ei * L)
    shear = lo * b / (L * kga)
    return bending + shear


def residual_flexibility(modes: RailModes, rail: Rail, x, y) -> np.ndarray:
    """Static flexibility (m/N) between *x* and *y* of the rail modes not kept.

    ``G(x, y) - sum_kept A_r^2 sin(k_r x) sin(k_r y) / omega_r^2``; *x*, *y* broadcast.
    """
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    shape = x.shape
    xs, ys = x.ravel(), y.ravel()
    kept = np.einsum("ij,ij->i", modes.shapes(xs) / modes.omega ** 2, modes.shapes(ys))
    return (static_green(rail, modes.length, xs, ys) - kept).reshape(shape)


def residual_matrix(modes: RailModes, rail: Rail, x, y) -> np.ndarray:
    """:func:`residual_flexibility` for all pairs: shape ``(len(x), len(y))`` (m/N)."""
    x = np.atleast_1d(np.asarray(x, dtype=float))
    y = np.atleast_1d(np.asarray(y, dtype=float))
    kept = (modes.shapes(x) / modes.omega ** 2) @ modes.shapes(y).T
    return static_green(rail, modes.length, x[:, None], y[None, :]) - kept


def residual_mass(modes: RailModes, rail: Rail, x, y) -> np.ndarray:
    """``sum_omitted A_r^2 sin(k_r x) sin(k_r y) / omega_r^4`` (m^2/N^2 per kg): shape ``(len(x), len(y))``.

    The mass matrix of the residual static shapes ``R(., x_j)`` used as extra coordinates.
    """
    k, w, a = omitted_modes(modes, rail)
    x = np.atleast_1d(np.asarray(x, dtype=float))
    y = np.atleast_1d(np.asarray(y, dtype=float))
    sx = np.sin(np.outer(x, k)) * (a / w ** 2)
    sy = np.sin(np.outer(y, k)) * (a / w ** 2)
    return sx @ sy.T
