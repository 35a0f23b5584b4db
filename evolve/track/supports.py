"""Dynamic stiffness of the discrete supports and complex rail moduli.

This is the single definition of the track's damping law, used by the frequency-domain
receptances and by the time-domain model.

Damping laws (``Supports.damping_law``)
---------------------------------------
``"hysteretic"``
    ``k* = k (1 + i eta)`` at every frequency (the memo's model). Frequency domain only:
    it has no causal time-domain equivalent.
``"viscous"``
    ``k* = k + i omega c`` with ``c = eta k / (2 pi f_ref)``: the loss factor equals
    ``eta`` at ``f_ref`` (``pad_reference_frequency``, ``ballast_reference_frequency``).
    The rail gets Kelvin-Voigt damping ``E* = E (1 + i eta omega / omega_ref)`` with
    ``omega_ref = 2 pi rail.reference_frequency`` (same factor on the shear modulus), i.e.
    stiffness-proportional modal damping in the time domain.

All stiffnesses are per rail seat (N/m); ``exp(+i omega t)`` convention.
"""

from __future__ import annotations

import numpy as np

from ..case import Rail, Supports

TWO_PI = 2.0 * np.pi


def pad_damping(supports: Supports) -> float:
    """Viscous pad damping coefficient (N s/m) of the ``viscous`` law."""
    return supports.pad_loss_factor * supports.pad_stiffness / (TWO_PI * supports.pad_reference_frequency)


def ballast_damping(supports: Supports) -> float:
    """Viscous ballast damping coefficient (N s/m) of the ``viscous`` law."""
    return (supports.ballast_loss_factor * supports.ballast_stiffness
            / (TWO_PI * supports.ballast_reference_frequency))


def pad_complex_stiffness(supports: Supports, omega) -> np.ndarray:
    """Complex railpad stiffness (N/m) at circular frequencies *omega* (rad/s)."""
    omega = np.asarray(omega, dtype=float)
    if supports.damping_law == "hysteretic":
        return np.full(omega.shape, supports.pad_stiffness * (1 + 1j * supports.pad_loss_factor))
    return supports.pad_stiffness + 1j * omega * pad_damping(supports)


def ballast_complex_stiffness(supports: Supports, omega) -> np.ndarray:
    """Complex ballast stiffness (N/m) at *omega* (rad/s)."""
    omega = np.asarray(omega, dtype=float)
    if supports.damping_law == "hysteretic":
        return np.full(omega.shape,
                       supports.ballast_stiffness * (1 + 1j * supports.ballast_loss_factor))
    return supports.ballast_stiffness + 1j * omega * ballast_damping(supports)


def support_stiffness(supports: Supports, omega) -> np.ndarray:
    """Dynamic stiffness of one support seen by the rail (N/m).

    The pad in series with the sleeper mass on the ballast spring:
    ``k_s = k_p (k_b - m_s w^2) / (k_p + k_b - m_s w^2)``.
    """
    omega = np.asarray(omega, dtype=float)
    kp = pad_complex_stiffness(supports, omega)
    kb = ballast_complex_stiffness(supports, omega)
    zs = kb - supports.sleeper_mass * omega ** 2
    return kp * zs / (kp + zs)


def rail_complex_moduli(rail: Rail, supports: Supports, omega) -> tuple[np.ndarray, np.ndarray]:
    """Complex Young's and shear moduli (Pa) of the rail at *omega* (rad/s).

    The rail follows the same damping law as the supports (``supports.damping_law``).
    """
    omega = np.asarray(omega, dtype=float)
    if supports.damping_law == "hysteretic":
        factor = np.full(omega.shape, 1 + 1j * rail.loss_factor)
    else:
        factor = 1 + 1j * rail.loss_factor * omega / (TWO_PI * rail.reference_frequency)
    return rail.youngs_modulus * factor, rail.shear_modulus * factor
