"""2D (plane strain) rolling contact: Hertz patch, Carter creep, elastic-foundation slip.

Small pure functions (plain numpy, scalars or arrays) for the contact mechanics of memo
section 3 (Wu & Thompson (2002), ISVR TM 887). They are the readable reference of the
physics; the numba wear kernel (:mod:`evolve.wear.kernel`) evaluates the same formulas in
its hot loop and the tests check one against the other.

Conventions (package conventions, see :mod:`evolve`)
----------------------------------------------------
* Patch coordinate ``x = X - X_w`` (m), leading edge at ``x = +a``, trailing edge at
  ``x = -a``; the wheel travels towards +X at speed ``V > 0``.
* ``curvature`` is ``1/R = 1/R_w + 1/R_r`` (1/m, eq. 9) with ``1/R_r = d2r/dX2`` and ``r``
  positive downwards.
* ``w = mu p / beta >= 0`` (m) is the magnitude of the elastic-foundation tangential
  displacement of the slip zone, ``w = -u`` of memo eqs. 12 and 14. Eqs. 14-16 are the
  exact derivatives of eq. 12 with eq. 13, so they are used in the equivalent form
  ``w = c0 F sqrt(1 - x^2/a^2)``, ``c0 = 8 mu/(pi^2 b E')``.
* Slip speed in the slip zone (m/s), with ``d/dl`` the change at fixed ``x`` as the wheel
  advances, through ``F(l)`` and ``1/R(l)``:

  - ``kinematic``: ``s = V (xi + dw/dx - dw/dl)``;
  - ``memo``: ``s = V (xi + dw/dx + dw/dl)`` (memo eq. 10, transient term as printed).

  With ``w >= 0`` the steady part ``xi + dw/dx`` is the Carter/foundation slip: it vanishes
  for the stick traction ``beta xi (a - x)`` and is ``> 0`` over the trailing half.
  Memo eq. 10 written with ``u = -w`` and the memo's ``V < 0`` (patch axis reversed) gives
  the same steady part; only the sign of the transient term differs between the variants.
"""

from __future__ import annotations

import numpy as np

#: Slip-boundary variants, in the order of the kernel's integer codes.
SLIP_BOUNDARIES = ("memo", "carter", "foundation")
#: Transient-slip variants, in the order of the kernel's integer codes.
TRANSIENT_SLIPS = ("memo", "kinematic")


def half_length(force, curvature, half_width, plane_strain_modulus):
    """Hertz half-length ``a = sqrt(4 F R / (pi b E'))`` (m), memo eq. 7.

    Parameters
    ----------
    force : float or array
        Normal force F (N), > 0.
    curvature : float or array
        Equivalent curvature 1/R (1/m), > 0.
    half_width : float
        Contact half width b (m).
    plane_strain_modulus : float
        E' = E / (1 - nu^2) (Pa), eq. 8.
    """
    return np.sqrt(4.0 * np.asarray(force) / (np.pi * half_width * plane_strain_modulus
                                              * np.asarray(curvature)))


def static_half_lengths(case) -> np.ndarray:
    """Hertz half-length ``a`` (m) of each wheel of *case* at its static load on a smooth
    rail (curvature ``1 / wheel_radius``)."""
    c = case.contact
    return np.asarray(half_length(np.asarray(case.vehicle.static_load, dtype=float),
                                  1.0 / case.vehicle.wheel_radius, c.half_width,
                                  c.plane_strain_modulus), dtype=float)


def pressure(x, force, a, half_width):
    """Hertz pressure ``p = F/(pi a b) sqrt(1 - (x/a)^2)`` (Pa), eq. 6; 0 outside |x| < a."""
    x = np.asarray(x, dtype=float)
    t = np.clip(1.0 - (x / a) ** 2, 0.0, None)
    return force / (np.pi * a * half_width) * np.sqrt(t)


def stick_half_width(force, traction, friction):
    """Carter stick half-width ratio ``a'/a = sqrt(1 - Q/(mu F))`` (1), 0 at full sliding.

    Returns the ratio (multiply by ``a`` for ``a'`` in m). ``Q >= mu F`` gives 0.
    """
    return np.sqrt(np.clip(1.0 - traction / (friction * np.asarray(force, dtype=float)), 0.0, None))


def creep(force, curvature, traction, friction, half_width, plane_strain_modulus):
    """Carter creep ``xi = (mu a / R)(1 - a'/a)`` (1), memo eq. 11 (sign of Q)."""
    a = half_length(force, curvature, half_width, plane_strain_modulus)
    ratio = stick_half_width(force, traction, friction)
    return friction * a * np.asarray(curvature) * (1.0 - ratio)


def tangential_stiffness(a, plane_strain_modulus):
    """Elastic-foundation stiffness ``beta = pi E' / (8 a)`` (N/m^3), memo eq. 13 rewritten
    with eq. 7 (``beta = (1/16) sqrt(b (pi E')^3 / (F R))``)."""
    return np.pi * plane_strain_modulus / (8.0 * np.asarray(a))


def tangential_stiffness_memo(force, curvature, half_width, plane_strain_modulus):
    """Memo eq. 13 as printed, ``beta = (1/16) sqrt(b (pi E')^3 / (F R))`` (N/m^3)."""
    return np.sqrt(half_width * (np.pi * plane_strain_modulus) ** 3
                   * np.asarray(curvature) / np.asarray(force)) / 16.0


def slip_boundary(a, stick_ratio, variant):
    """Stick/slip boundary ``x_b`` (m); the slip zone is ``[-a, x_b]`` (trailing edge).

    Parameters
    ----------
    a : float or array
        Half-length (m).
    stick_ratio : float or array
        ``a'/a`` from :func:`stick_half_width`.
    variant : {"memo", "carter", "foundation"}
        ``memo``: eq. 17 as printed, ``x_b = -(a - R xi/mu) = -a'``; ``carter``:
        ``x_b = a - 2a'``; ``foundation``: ``x_b = a (c^2-1)/(c^2+1)``,
        ``c = (pi/2)(1 - a'/a)``, where the stick traction ``beta xi (a - x)`` meets ``mu p``.
    """
    a = np.asarray(a, dtype=float)
    s = np.asarray(stick_ratio, dtype=float)
    if variant == "memo":
        return -a * s
    if variant == "carter":
        return a * (1.0 - 2.0 * s)
    if variant == "foundation":
        c2 = (0.5 * np.pi * (1.0 - s)) ** 2
        return a * (c2 - 1.0) / (c2 + 1.0)
    raise ValueError(f"slip boundary variant {variant!r} (known: {', '.join(SLIP_BOUNDARIES)})")


def foundation_displacement(x, force, a, friction, half_width, plane_strain_modulus):
    """``w = mu p / beta = c0 F sqrt(1 - x^2/a^2)`` (m), memo eqs. 12-14 (``w = -u``)."""
    c0 = 8.0 * friction / (np.pi ** 2 * half_width * plane_strain_modulus)
    x = np.asarray(x, dtype=float)
    return c0 * force * np.sqrt(np.clip(1.0 - (x / a) ** 2, 0.0, None))


def slip_velocity(x, speed, force, dforce_dl, curvature, dcurvature_dl, traction, friction,
                  half_width, plane_strain_modulus, transient):
    """Slip speed ``s(x)`` (m/s) inside the patch ``|x| < a`` (memo eqs. 10-16).

    Parameters
    ----------
    x : array
        Patch coordinates (m), ``|x| < a``.
    speed : float
        V (m/s), > 0.
    force, dforce_dl : float
        F (N) and dF/dl (N/m) along the wheel path.
    curvature, dcurvature_dl : float
        1/R (1/m) and d(1/R)/dl (1/m^2).
    transient : {"memo", "kinematic"}
        Sign of the transient term ``dw/dl``: ``+`` (memo eq. 10) or ``-`` (kinematic).

    Notes
    -----
    ``dw/dx = -c0 g F kappa x / D`` and ``dw/dl = c0 (2 F F' - g x^2 (F' kappa
    + F kappa'))/(2 D)`` with ``D = F sqrt(1 - x^2/a^2)``, ``g = pi b E'/4``,
    ``kappa = 1/R`` (memo eqs. 15, 16 with ``w = -u``).
    """
    sign = {"memo": 1.0, "kinematic": -1.0}.get(transient)
    if sign is None:
        raise ValueError(f"transient slip variant {transient!r} "
                         f"(known: {', '.join(TRANSIENT_SLIPS)})")
    x = np.asarray(x, dtype=float)
    c0 = 8.0 * friction / (np.pi ** 2 * half_width * plane_strain_modulus)
    g = 0.25 * np.pi * half_width * plane_strain_modulus
    a = half_length(force, curvature, half_width, plane_strain_modulus)
    xi = creep(force, curvature, traction, friction, half_width, plane_strain_modulus)
    d = force * np.sqrt(1.0 - (x / a) ** 2)
    dw_dx = -c0 * g * force * curvature * x / d
    dw_dl = c0 * (2.0 * force * dforce_dl
                  - g * x ** 2 * (dforce_dl * curvature + force * dcurvature_dl)) / (2.0 * d)
    return speed * (xi + dw_dx + sign * dw_dl)


def wear_density(x, speed, force, dforce_dl, curvature, dcurvature_dl, traction, friction,
                 half_width, plane_strain_modulus, wear_coefficient, rail_density,
                 slip_variant, transient):
    """Wear depth per unit wheel travel at patch point ``x`` (1 = m/m), memo eqs. 18-20.

    ``(K/rho) mu p |s| / V`` in the slip zone ``[-a, x_b]``, 0 elsewhere. Regular contact
    only (``0 < Q < mu F``, ``F > 0``, ``1/R > 0``); the kernel handles the edge regimes.
    """
    x = np.asarray(x, dtype=float)
    a = half_length(force, curvature, half_width, plane_strain_modulus)
    xb = slip_boundary(a, stick_half_width(force, traction, friction), slip_variant)
    inside = (x > -a) & (x < xb)
    xs = np.where(inside, x, 0.0)
    p = pressure(xs, force, a, half_width)
    s = slip_velocity(xs, speed, force, dforce_dl, curvature, dcurvature_dl, traction,
                      friction, half_width, plane_strain_modulus, transient)
    return np.where(inside, wear_coefficient / rail_density * friction * p * np.abs(s) / speed, 0.0)
