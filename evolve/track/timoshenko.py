"""Timoshenko beam in the frequency domain: field (transfer) matrix and closed forms.

State vector and sign conventions
---------------------------------
The state at a section ``x`` is ``[w, psi, M, S]``:

``w``    transverse displacement (m), positive **downwards**;
``psi``  rotation of the cross-section (rad), ``psi = dw/dx`` in the Euler-Bernoulli limit;
``M``    bending moment ``M = EI dpsi/dx`` (N m);
``S``    shear force ``S = kappa G A (dw/dx - psi)`` (N).

With ``exp(+i omega t)`` and a distributed load ``q`` (N/m, downwards) the equations are::

    dw/dx   = psi + S / (kappa G A)
    dpsi/dx = M / EI
    dM/dx   = -S - rho I omega^2 psi
    dS/dx   = -rho A omega^2 w - q

so a point force ``P`` (down) makes ``S`` jump by ``-P`` and a support spring ``k_s`` (which
pushes up with ``k_s w``) makes ``S`` jump by ``+k_s w``. The field matrix ``T(x)`` maps the
state at ``0`` to the state at ``x`` along an unloaded beam: ``y(x) = T(x) y(0)``.

Numerics
--------
The matrices are formed in scaled variables (reference length ``L0``, real ``EI0``)::

    w_hat = w,  psi_hat = L0 psi,  M_hat = M L0^2 / EI0,  S_hat = S L0^3 / EI0,  xi = x / L0

in which every entry of the state matrix is of order one at the frequencies of interest, and
``exp(A xi)`` is evaluated in closed form by Cayley-Hamilton from the two roots ``z1, z2`` of
the dispersion relation ``z^2 - P z + Q = 0`` (``z = lambda^2``, waves ``exp(lambda x)``)::

    exp(A xi) = c0 I + c1 A + c2 A^2 + c3 A^3
    c2 = g0[z1, z2],  c3 = g1[z1, z2],  c0 = g0(z2) - z2 c2,  c1 = g1(z2) - z2 c3

with ``g0(z) = cosh(xi sqrt z)``, ``g1(z) = sinh(xi sqrt z) / sqrt z`` (entire functions of
``z``) and ``g[z1, z2]`` their divided differences, taken from the power series when
``|z| xi^2`` is small (low frequency, where ``z1 -> z2 -> 0``) and directly otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..case import Rail, Supports
from .supports import rail_complex_moduli

_SERIES_LIMIT = 4.0   #: use power series for the divided differences when |z| xi^2 < this
_SERIES_TERMS = 30    #: enough for |z| xi^2 < 4: 4^30 / 60! ~ 1e-64


@dataclass(frozen=True)
class BeamSection:
    """Timoshenko beam properties at a set of circular frequencies.

    Attributes
    ----------
    omega : ndarray
        Circular frequencies (rad/s), shape ``(n,)``.
    bending_stiffness : ndarray
        Complex ``E* I`` (N m^2), shape ``(n,)``.
    shear_stiffness : ndarray
        Complex ``kappa G* A`` (N), shape ``(n,)``.
    mass_per_length : float
        ``rho A`` (kg/m).
    rotary_inertia : float
        ``rho I`` (kg m); 0 removes rotary inertia (Euler-Bernoulli with a large shear
        stiffness).
    reference_length : float
        ``L0`` (m) of the scaled variables.
    reference_bending_stiffness : float
        ``EI0`` (N m^2, real) of the scaled variables.
    """

    omega: np.ndarray
    bending_stiffness: np.ndarray
    shear_stiffness: np.ndarray
    mass_per_length: float
    rotary_inertia: float
    reference_length: float
    reference_bending_stiffness: float

    @classmethod
    def from_rail(cls, rail: Rail, supports: Supports, omega, *, reference_length=None,
                  rotary_inertia: bool = True) -> "BeamSection":
        """Section of *rail* at *omega* (rad/s) with the damping law of *supports*.

        ``reference_length`` defaults to the support spacing (m).
        """
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        e_star, g_star = rail_complex_moduli(rail, supports, omega)
        return cls(
            omega=omega,
            bending_stiffness=e_star * rail.second_moment,
            shear_stiffness=rail.shear_coefficient * g_star * rail.area,
            mass_per_length=rail.mass_per_length,
            rotary_inertia=rail.density * rail.second_moment if rotary_inertia else 0.0,
            reference_length=float(reference_length or supports.spacing),
            reference_bending_stiffness=rail.youngs_modulus * rail.second_moment,
        )

    # -- scaled state-matrix entries ---------------------------------------------------
    def scaled_entries(self, foundation=0.0):
        """Entries ``(c, e, r, s)`` of the scaled state matrix (dimensionless).

        ``A_hat = [[0, 1, 0, c], [0, 0, e, 0], [0, r, 0, -1], [s, 0, 0, 0]]`` with
        ``c = EI0/(kGA L0^2)``, ``e = EI0/EI``, ``r = -rho I w^2 L0^2/EI0`` and
        ``s = (k_f - rho A w^2) L0^4/EI0``, ``k_f`` a continuous foundation (N/m^2).
        """
        L0, EI0, w2 = self.reference_length, self.reference_bending_stiffness, self.omega ** 2
        c = EI0 / (self.shear_stiffness * L0 ** 2)
        e = EI0 / self.bending_stiffness
        r = -self.rotary_inertia * w2 * L0 ** 2 / EI0 + 0j
        s = (np.asarray(foundation) - self.mass_per_length * w2) * L0 ** 4 / EI0 + 0j
        return c, e, r, s

    def scaled_state_matrix(self, foundation=0.0) -> np.ndarray:
        """``A_hat`` (shape ``(n, 4, 4)``): ``d y_hat / d xi = A_hat y_hat``."""
        c, e, r, s = self.scaled_entries(foundation)
        a = np.zeros(self.omega.shape + (4, 4), dtype=complex)
        a[..., 0, 1] = 1.0
        a[..., 0, 3] = c
        a[..., 1, 2] = e
        a[..., 2, 1] = r
        a[..., 2, 3] = -1.0
        a[..., 3, 0] = s
        return a

    def scaling(self) -> np.ndarray:
        """``D`` with ``y = D y_hat``: ``diag(1, 1/L0, EI0/L0^2, EI0/L0^3)``."""
        L0, EI0 = self.reference_length, self.reference_bending_stiffness
        return np.array([1.0, 1.0 / L0, EI0 / L0 ** 2, EI0 / L0 ** 3])


def dispersion_roots(section: BeamSection, foundation=0.0) -> tuple[np.ndarray, np.ndarray]:
    """Roots ``z1, z2`` of ``z^2 - P z + Q = 0`` in the scaled variables.

    Waves vary as ``exp(lambda xi)`` with ``lambda^2 = z`` (``xi = x/L0``);
    ``P = r e + s c`` and ``Q = s e (1 + c r)`` (entries of :meth:`BeamSection.scaled_entries`).
    """
    c, e, r, s = section.scaled_entries(foundation)
    p = r * e + s * c
    q = s * e * (1.0 + c * r)
    root = np.sqrt(p * p / 4.0 - q)
    # the larger-magnitude root first and the other from Q / z1 (no cancellation)
    z1 = p / 2.0 + np.where(np.real(np.conj(p) * root) >= 0, root, -root)
    z2 = np.where(z1 != 0, q / np.where(z1 != 0, z1, 1.0), 0.0)
    return z1, z2


def _cayley_hamilton_coefficients(z1, z2, xi):
    """``c0..c3`` of ``exp(A xi)`` (arrays broadcast from *z1*, *z2*, *xi*)."""
    z1, z2, xi = np.broadcast_arrays(np.asarray(z1, complex), np.asarray(z2, complex),
                                     np.asarray(xi, float))
    out = [np.empty(z1.shape, complex) for _ in range(4)]
    small = np.maximum(np.abs(z1), np.abs(z2)) * xi ** 2 < _SERIES_LIMIT
    if np.any(small):
        a, b, x = z1[small], z2[small], xi[small]
        # divided differences of z^n: h_{n-1}(a, b) = sum_k a^k b^(n-1-k)
        g0b = np.ones_like(a)          # cosh(x sqrt b)
        g1b = x.astype(complex)        # sinh(x sqrt b)/sqrt b
        d0 = np.zeros_like(a)          # g0[a, b]
        d1 = np.zeros_like(a)          # g1[a, b]
        h = np.ones_like(a)            # h_{n-1}
        bn = np.ones_like(a)           # b^n
        f_even, f_odd = 1.0, 1.0       # (2n)!, (2n+1)!
        xp = np.ones_like(x)           # x^(2n)
        for n in range(1, _SERIES_TERMS):
            f_even *= (2 * n - 1) * (2 * n)
            f_odd *= (2 * n) * (2 * n + 1)
            xp = xp * x * x
            bn = bn * b
            d0 = d0 + h * (xp / f_even)
            d1 = d1 + h * (xp * x / f_odd)
            g0b = g0b + bn * (xp / f_even)
            g1b = g1b + bn * (xp * x / f_odd)
            h = a * h + bn
        out[0][small] = g0b - b * d0
        out[1][small] = g1b - b * d1
        out[2][small] = d0
        out[3][small] = d1
    big = ~small
    if np.any(big):
        a, b, x = z1[big], z2[big], xi[big]
        sa, sb = np.sqrt(a), np.sqrt(b)
        ch_a, ch_b = np.cosh(x * sa), np.cosh(x * sb)
        sh_a = np.where(sa != 0, np.sinh(x * sa) / np.where(sa != 0, sa, 1), x)
        sh_b = np.where(sb != 0, np.sinh(x * sb) / np.where(sb != 0, sb, 1), x)
        d0 = (ch_a - ch_b) / (a - b)
        d1 = (sh_a - sh_b) / (a - b)
        out[0][big] = ch_b - b * d0
        out[1][big] = sh_b - b * d1
        out[2][big] = d0
        out[3][big] = d1
    return out


def scaled_field_matrix(section: BeamSection, xi) -> np.ndarray:
    """``T_hat(xi) = exp(A_hat xi)`` in the scaled variables.

    Parameters
    ----------
    section : BeamSection
        ``n`` frequencies.
    xi : float or ndarray
        Length(s) ``x / L0`` (may be negative: ``T_hat(-xi) = T_hat(xi)^-1``); an array of
        shape ``(n, ...)`` gives one matrix per frequency and length.

    Returns
    -------
    ndarray, shape ``broadcast(omega, xi) + (4, 4)``
    """
    a = section.scaled_state_matrix()
    z1, z2 = dispersion_roots(section)
    xi = np.asarray(xi, dtype=float)
    extra = (1,) * max(xi.ndim - 1, 0)
    shape = z1.shape + extra
    c0, c1, c2, c3 = _cayley_hamilton_coefficients(z1.reshape(shape), z2.reshape(shape), xi)
    a = a.reshape(shape + (4, 4))
    a2 = a @ a
    a3 = a2 @ a
    eye = np.eye(4)
    return (c0[..., None, None] * eye + c1[..., None, None] * a
            + c2[..., None, None] * a2 + c3[..., None, None] * a3)


def field_matrix(section: BeamSection, length) -> np.ndarray:
    """Physical field matrix ``T(x)`` over *length* (m): ``[w, psi, M, S](x) = T [..](0)``.

    Shape ``(n, 4, 4)`` for a scalar *length*. The entries have mixed units (see the module
    docstring); use :func:`scaled_field_matrix` for numerical work.
    """
    t_hat = scaled_field_matrix(section, np.asarray(length, float) / section.reference_length)
    d = section.scaling()
    return d[:, None] * t_hat / d[None, :]


# -- closed forms ------------------------------------------------------------------------
def simply_supported_frequency(rail: Rail, length: float, mode: int = 1,
                               theory: str = "timoshenko") -> float:
    """Natural frequency (Hz) of an undamped simply supported span.

    Parameters
    ----------
    rail : Rail
        Real moduli are used (no damping).
    length : float
        Span (m); the pinned-pinned mode of a track is ``mode=1`` with the sleeper spacing.
    mode : int
        Number of half waves ``n`` (wavenumber ``k = n pi / length``).
    theory : {"timoshenko", "rayleigh", "euler-bernoulli"}
        Timoshenko: shear and rotary inertia (lower root of
        ``rhoI rhoA W^2 - [rhoA (EI k^2 + kGA) + rhoI kGA k^2] W + EI kGA k^4 = 0``, ``W =
        omega^2``); Rayleigh: rotary inertia only, ``W = EI k^4 / (rhoA + rhoI k^2)``;
        Euler-Bernoulli: ``W = EI k^4 / rhoA``.
    """
    k = mode * np.pi / length
    ei = rail.youngs_modulus * rail.second_moment
    kga = rail.shear_coefficient * rail.shear_modulus * rail.area
    rho_a = rail.mass_per_length
    rho_i = rail.density * rail.second_moment
    if theory == "euler-bernoulli":
        w2 = ei * k ** 4 / rho_a
    elif theory == "rayleigh":
        w2 = ei * k ** 4 / (rho_a + rho_i * k ** 2)
    elif theory == "timoshenko":
        a = rho_i * rho_a
        b = rho_a * (ei * k ** 2 + kga) + rho_i * kga * k ** 2
        c = ei * kga * k ** 4
        w2 = 2 * c / (b + np.sqrt(b * b - 4 * a * c))   # lower root, cancellation-free
    else:
        raise ValueError(f"theory: unknown {theory!r}")
    return float(np.sqrt(w2) / (2 * np.pi))


def continuous_foundation_receptance(section: BeamSection, foundation, distance=0.0) -> np.ndarray:
    """Receptance (m/N) of an infinite Timoshenko beam on a continuous foundation.

    A unit force (down) at ``x = 0``; the displacement (down) at ``x = distance``. The
    foundation pushes back with ``k_f w`` per unit length (``k_f`` complex, N/m^2, one value or
    one per frequency). Closed form from the two decaying waves ``exp(-|x| sqrt(z_j))`` of the
    dispersion relation; by symmetry ``psi(0) = 0`` and ``S(0+) = -1/2``.

    Returns
    -------
    ndarray, shape ``(n,)`` complex.
    """
    z1, z2 = dispersion_roots(section, foundation)
    c, e, r, s = section.scaled_entries(foundation)
    xi = abs(float(distance)) / section.reference_length
    lam = [-np.sqrt(z1), -np.sqrt(z2)]            # Re <= 0: decaying towards +x
    # wave j with w = 1: S_hat = s / lambda, psi_hat = -S_hat e / (lambda^2 - r e)
    s_hat = [s / lj for lj in lam]
    psi_hat = [-sh * e / (lj * lj - r * e) for sh, lj in zip(s_hat, lam)]
    # amplitudes: psi_hat(0) = 0, S_hat(0+) = -L0^3/(2 EI0)
    load = -section.reference_length ** 3 / (2.0 * section.reference_bending_stiffness)
    det = psi_hat[0] * s_hat[1] - psi_hat[1] * s_hat[0]
    a1 = -psi_hat[1] * load / det
    a2 = psi_hat[0] * load / det
    return a1 * np.exp(lam[0] * xi) + a2 * np.exp(lam[1] * xi)
